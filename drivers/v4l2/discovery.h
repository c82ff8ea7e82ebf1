#pragma once

// Finds video nodes by stable identity through sysfs. /dev/videoN numbers change when a device
// re-enumerates, so a camera is named by its USB vendor:product id plus its port path ("2-1.3",
// the sysfs name of the USB device, the same string libusb's port numbers give: bus-port.port)
// or its serial number, and optionally the interface number. The sysfs root is a parameter so
// tests can build a fake tree in a temporary folder.
//
// sysfs layout used: <root>/class/video4linux/videoN/device -> the USB interface directory
// (".../2-1.3/2-1.3:1.0", holding bInterfaceNumber), whose parent is the USB device directory
// (idVendor, idProduct, serial).

#include <cstdint>
#include <string>
#include <vector>

#include "shared/core/status.h"

namespace longmap::drivers::v4l2 {

struct CameraIdentity {
  // Used as is when usb_vendor_id is 0 (a non-USB camera); otherwise ignored.
  std::string device_path;
  uint16_t usb_vendor_id = 0;
  uint16_t usb_product_id = 0;
  std::string usb_port_path;  // "" = any port
  std::string usb_serial;     // "" = any serial
  int usb_interface = -1;     // bInterfaceNumber; -1 = any

  // "8086:0ad0 port 2-1.3 serial X interface 0" or the device path.
  std::string ToString() const;
};

struct UsbVideoNode {
  std::string name;         // "video2"
  std::string device_path;  // "<dev_root>/video2"
  uint16_t vendor_id = 0;
  uint16_t product_id = 0;
  std::string port_path;  // "2-1.3"
  std::string serial;     // "" if the device has none
  int interface_number = -1;
  int index = 0;  // sysfs "index": 0 for the first node of an interface (capture)
};

// Every USB video node under <sysfs_root>/class/video4linux, sorted by node number. Non-USB nodes
// and unreadable entries are skipped; a missing class folder gives an empty list.
std::vector<UsbVideoNode> ListUsbVideoNodes(const std::string& sysfs_root,
                                            const std::string& dev_root);

bool Matches(const CameraIdentity& identity, const UsbVideoNode& node);

}  // namespace longmap::drivers::v4l2

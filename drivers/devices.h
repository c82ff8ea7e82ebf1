#pragma once

// The sensors longmap can open natively on this machine (`longmap devices`): V4L2 capture nodes,
// found through sysfs by stable USB identity (v4l2/discovery.h) and probed for their formats, and
// the USB IMUs there is a driver for (the ZR300 motion module, 8086:0ad0) that libusb sees. Like
// the source factory it sits at drivers/ itself, so a caller names no backend. No device is not an
// error, and neither is a machine without USB access (a container without /dev/bus/usb).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace longmap::drivers {

struct DeviceDiscoveryOptions {
  std::string sysfs_root = "/sys";  // where sysfs is mounted (tests use a fake tree)
  std::string dev_root = "/dev";    // where the device nodes are
};

struct CameraFormat {
  std::string fourcc;  // "YUYV"
  std::string description;
  std::vector<std::pair<int, int>> sizes;  // discrete sizes, px (empty for stepwise drivers)
  bool supported = false;                  // a pixel format the V4L2 driver converts
};

struct FoundCamera {
  std::string node;         // "video2"
  std::string device_path;  // "<dev_root>/video2"
  uint16_t vendor_id = 0;
  uint16_t product_id = 0;
  std::string port_path;  // "2-1.3"
  std::string serial;     // "" if the device has none
  int interface_number = -1;
  std::string probe_error;  // why the node could not be probed; the fields below are then empty
  std::string driver;
  std::string card;
  std::string bus_info;
  std::vector<CameraFormat> formats;
};

struct FoundImu {
  std::string type;  // "ZR300 motion module"
  uint16_t vendor_id = 0;
  uint16_t product_id = 0;
  int bus = 0;
  std::string port_path;
};

struct DeviceList {
  std::vector<FoundCamera> cameras;  // capture nodes only (uvcvideo's metadata nodes are left out)
  std::vector<FoundImu> imus;
  std::string usb_error;  // set when libusb could not be opened: no IMU could be listed
};

DeviceList ListDevices(const DeviceDiscoveryOptions& options = {});

// "8086:0ad0".
std::string UsbIdText(uint16_t vendor_id, uint16_t product_id);

}  // namespace longmap::drivers

#include "drivers/devices.h"

#include <cstdio>
#include <memory>

#include "drivers/usb_imu/libusb_backend.h"
#include "drivers/v4l2/discovery.h"
#include "drivers/v4l2/pixel_format.h"
#include "drivers/v4l2/syscalls.h"
#include "drivers/v4l2/v4l2_camera.h"

namespace longmap::drivers {
namespace {

// The USB IMUs we have a driver for.
struct SupportedImu {
  uint16_t vendor_id;
  uint16_t product_id;
  const char* name;
};
constexpr SupportedImu kSupportedImus[] = {{0x8086, 0x0ad0, "ZR300 motion module"}};

}  // namespace

std::string UsbIdText(uint16_t vendor_id, uint16_t product_id) {
  char text[16];
  std::snprintf(text, sizeof(text), "%04x:%04x", vendor_id, product_id);
  return text;
}

DeviceList ListDevices(const DeviceDiscoveryOptions& options) {
  DeviceList list;
  v4l2::LinuxV4l2Syscalls syscalls;
  for (const v4l2::UsbVideoNode& node :
       v4l2::ListUsbVideoNodes(options.sysfs_root, options.dev_root)) {
    FoundCamera camera;
    camera.node = node.name;
    camera.device_path = node.device_path;
    camera.vendor_id = node.vendor_id;
    camera.product_id = node.product_id;
    camera.port_path = node.port_path;
    camera.serial = node.serial;
    camera.interface_number = node.interface_number;
    const core::Expected<v4l2::V4l2NodeInfo> info =
        v4l2::ProbeVideoNode(syscalls, node.device_path);
    if (!info.ok()) {
      camera.probe_error = info.status().ToString();
    } else {
      if (!info->is_capture) continue;  // uvcvideo's metadata nodes
      camera.driver = info->driver;
      camera.card = info->card;
      camera.bus_info = info->bus_info;
      for (const v4l2::V4l2FormatInfo& format : info->formats) {
        camera.formats.push_back({v4l2::FourCcToString(format.fourcc), format.description,
                                  format.sizes, v4l2::FormatPreference(format.fourcc) >= 0});
      }
    }
    list.cameras.push_back(std::move(camera));
  }

  core::Expected<std::unique_ptr<usb_imu::LibusbBackend>> usb = usb_imu::LibusbBackend::Create();
  if (!usb.ok()) {
    list.usb_error = usb.status().ToString();
    return list;
  }
  for (const SupportedImu& supported : kSupportedImus) {
    for (const usb_imu::UsbDeviceId& id :
         (*usb)->ListDevices(supported.vendor_id, supported.product_id)) {
      list.imus.push_back({supported.name, id.vendor_id, id.product_id, id.bus, id.port_path});
    }
  }
  return list;
}

}  // namespace longmap::drivers

// longmap devices: the sensors longmap can open natively on this machine. V4L2 cameras are found
// through sysfs by stable USB identity (drivers/v4l2/discovery.h) and probed for their formats;
// USB IMUs are the ZR300 motion modules libusb sees (8086:0ad0). No device is not an error.

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "drivers/usb_imu/libusb_backend.h"
#include "drivers/v4l2/discovery.h"
#include "drivers/v4l2/pixel_format.h"
#include "drivers/v4l2/syscalls.h"
#include "drivers/v4l2/v4l2_camera.h"
#include "mapper/cli/command.h"

namespace longmap::cli {
namespace {

std::string UsbId(uint16_t vendor_id, uint16_t product_id) {
  char text[16];
  std::snprintf(text, sizeof(text), "%04x:%04x", vendor_id, product_id);
  return text;
}

// The USB IMUs we have a driver for.
struct SupportedImu {
  uint16_t vendor_id;
  uint16_t product_id;
  const char* name;
};
constexpr SupportedImu kSupportedImus[] = {{0x8086, 0x0ad0, "ZR300 motion module"}};

}  // namespace

int RunDevices(int argc, char** argv) {
  CLI::App app{"Lists the V4L2 cameras (USB, by stable identity, with their formats) and the "
               "supported USB IMUs (ZR300 motion module) present on this machine. An empty list "
               "is not an error.",
               "longmap devices"};
  bool json = false;
  std::string sysfs_root = "/sys";
  std::string dev_root = "/dev";
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  app.add_option("--sysfs-root", sysfs_root, "where sysfs is mounted (tests use a fake tree)")
      ->capture_default_str();
  app.add_option("--dev-root", dev_root, "where the device nodes are")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  nlohmann::json cameras = nlohmann::json::array();
  drivers::v4l2::LinuxV4l2Syscalls syscalls;
  for (const drivers::v4l2::UsbVideoNode& node :
       drivers::v4l2::ListUsbVideoNodes(sysfs_root, dev_root)) {
    nlohmann::json camera = {{"node", node.name},
                             {"device_path", node.device_path},
                             {"usb_id", UsbId(node.vendor_id, node.product_id)},
                             {"port_path", node.port_path},
                             {"serial", node.serial},
                             {"interface", node.interface_number}};
    const core::Expected<drivers::v4l2::V4l2NodeInfo> info =
        drivers::v4l2::ProbeVideoNode(syscalls, node.device_path);
    std::string line = node.name + "  " + node.device_path + "  " +
                       UsbId(node.vendor_id, node.product_id) + " port " + node.port_path +
                       (node.serial.empty() ? "" : " serial " + node.serial) + " interface " +
                       std::to_string(node.interface_number);
    if (!info.ok()) {
      camera["error"] = info.status().ToString();
      line += "  (cannot probe: " + info.status().ToString() + ")";
    } else {
      if (!info->is_capture) continue;  // uvcvideo's metadata nodes
      camera["driver"] = info->driver;
      camera["card"] = info->card;
      camera["bus_info"] = info->bus_info;
      nlohmann::json formats = nlohmann::json::array();
      line += "  '" + info->card + "' (" + info->driver + ")";
      for (const drivers::v4l2::V4l2FormatInfo& format : info->formats) {
        const std::string fourcc = drivers::v4l2::FourCcToString(format.fourcc);
        nlohmann::json sizes = nlohmann::json::array();
        std::string size_text;
        for (const auto& [w, h] : format.sizes) {
          sizes.push_back({w, h});
          size_text += " " + std::to_string(w) + "x" + std::to_string(h);
        }
        const bool accepted = drivers::v4l2::FormatPreference(format.fourcc) >= 0;
        formats.push_back({{"fourcc", fourcc},
                           {"description", format.description},
                           {"sizes", sizes},
                           {"supported", accepted}});
        line += "\n      " + fourcc + (accepted ? "" : " (not supported)") + size_text;
      }
      camera["formats"] = formats;
    }
    cameras.push_back(camera);
    std::printf("camera %s\n", line.c_str());
  }

  nlohmann::json imus = nlohmann::json::array();
  nlohmann::json summary = {{"command", "devices"}};
  core::Expected<std::unique_ptr<drivers::usb_imu::LibusbBackend>> usb =
      drivers::usb_imu::LibusbBackend::Create();
  if (!usb.ok()) {
    // No USB access (a container without /dev/bus/usb): nothing to list, and no failure either.
    summary["usb_error"] = usb.status().ToString();
    std::fprintf(stderr, "longmap devices: USB not available: %s\n",
                 usb.status().ToString().c_str());
  } else {
    for (const SupportedImu& supported : kSupportedImus) {
      for (const drivers::usb_imu::UsbDeviceId& id :
           (*usb)->ListDevices(supported.vendor_id, supported.product_id)) {
        imus.push_back({{"type", supported.name},
                        {"usb_id", UsbId(id.vendor_id, id.product_id)},
                        {"bus", id.bus},
                        {"port_path", id.port_path}});
        std::printf("imu    %s  %s port %s\n", supported.name,
                    UsbId(id.vendor_id, id.product_id).c_str(), id.port_path.c_str());
      }
    }
  }
  if (cameras.empty() && imus.empty()) std::printf("no supported cameras or IMUs found\n");
  if (json) {
    summary["cameras"] = cameras;
    summary["imus"] = imus;
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli

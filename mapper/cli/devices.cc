// longmap devices: the sensors longmap can open natively on this machine (drivers/devices.h),
// printed, and with --json as one object.

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "drivers/devices.h"
#include "mapper/cli/command.h"

namespace longmap::cli {

int RunDevices(int argc, char** argv) {
  CLI::App app{
      "Lists the V4L2 cameras (USB, by stable identity, with their formats) and the "
      "supported USB IMUs (ZR300 motion module) present on this machine. An empty list "
      "is not an error.",
      "longmap devices"};
  bool json = false;
  drivers::DeviceDiscoveryOptions options;
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  app.add_option("--sysfs-root", options.sysfs_root,
                 "where sysfs is mounted (tests use a fake tree)")
      ->capture_default_str();
  app.add_option("--dev-root", options.dev_root, "where the device nodes are")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  const drivers::DeviceList devices = drivers::ListDevices(options);
  nlohmann::json cameras = nlohmann::json::array();
  for (const drivers::FoundCamera& c : devices.cameras) {
    const std::string usb_id = drivers::UsbIdText(c.vendor_id, c.product_id);
    nlohmann::json camera = {{"node", c.node},     {"device_path", c.device_path},
                             {"usb_id", usb_id},   {"port_path", c.port_path},
                             {"serial", c.serial}, {"interface", c.interface_number}};
    std::string line = c.node + "  " + c.device_path + "  " + usb_id + " port " + c.port_path +
                       (c.serial.empty() ? "" : " serial " + c.serial) + " interface " +
                       std::to_string(c.interface_number);
    if (!c.probe_error.empty()) {
      camera["error"] = c.probe_error;
      line += "  (cannot probe: " + c.probe_error + ")";
    } else {
      camera["driver"] = c.driver;
      camera["card"] = c.card;
      camera["bus_info"] = c.bus_info;
      nlohmann::json formats = nlohmann::json::array();
      line += "  '" + c.card + "' (" + c.driver + ")";
      for (const drivers::CameraFormat& format : c.formats) {
        nlohmann::json sizes = nlohmann::json::array();
        std::string size_text;
        for (const auto& [w, h] : format.sizes) {
          sizes.push_back({w, h});
          size_text += " " + std::to_string(w) + "x" + std::to_string(h);
        }
        formats.push_back({{"fourcc", format.fourcc},
                           {"description", format.description},
                           {"sizes", sizes},
                           {"supported", format.supported}});
        line +=
            "\n      " + format.fourcc + (format.supported ? "" : " (not supported)") + size_text;
      }
      camera["formats"] = formats;
    }
    cameras.push_back(camera);
    std::printf("camera %s\n", line.c_str());
  }

  nlohmann::json imus = nlohmann::json::array();
  nlohmann::json summary = {{"command", "devices"}};
  if (!devices.usb_error.empty()) {
    summary["usb_error"] = devices.usb_error;
    std::fprintf(stderr, "longmap devices: USB not available: %s\n", devices.usb_error.c_str());
  }
  for (const drivers::FoundImu& imu : devices.imus) {
    const std::string usb_id = drivers::UsbIdText(imu.vendor_id, imu.product_id);
    imus.push_back(
        {{"type", imu.type}, {"usb_id", usb_id}, {"bus", imu.bus}, {"port_path", imu.port_path}});
    std::printf("imu    %s  %s port %s\n", imu.type.c_str(), usb_id.c_str(), imu.port_path.c_str());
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

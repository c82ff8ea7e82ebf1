#include "drivers/v4l2/discovery.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <system_error>

#include "shared/core/text.h"

namespace longmap::drivers::v4l2 {
namespace fs = std::filesystem;

namespace {

std::optional<std::string> ReadAttribute(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::string line;
  std::getline(in, line);
  return std::string(core::Trim(line));
}

std::optional<uint16_t> ReadHex16(const fs::path& path) {
  const auto text = ReadAttribute(path);
  if (!text || text->empty() || text->size() > 4) return std::nullopt;
  uint32_t value = 0;
  for (char c : *text) {
    int digit;
    if (c >= '0' && c <= '9')
      digit = c - '0';
    else if (c >= 'a' && c <= 'f')
      digit = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F')
      digit = c - 'A' + 10;
    else
      return std::nullopt;
    value = value * 16 + digit;
  }
  return static_cast<uint16_t>(value);
}

std::optional<int> ReadInt(const fs::path& path, int base) {
  const auto text = ReadAttribute(path);
  if (!text || text->empty()) return std::nullopt;
  try {
    size_t used = 0;
    const int value = std::stoi(*text, &used, base);
    if (used != text->size()) return std::nullopt;
    return value;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

int NodeNumber(const std::string& name) {
  return std::stoi(name.substr(5));  // "video12" -> 12; callers checked the digits
}

}  // namespace

std::string CameraIdentity::ToString() const {
  if (usb_vendor_id == 0) return device_path;
  char ids[16];
  std::snprintf(ids, sizeof(ids), "%04x:%04x", usb_vendor_id, usb_product_id);
  std::string s = ids;
  if (!usb_port_path.empty()) s += " port " + usb_port_path;
  if (!usb_serial.empty()) s += " serial " + usb_serial;
  if (usb_interface >= 0) s += " interface " + std::to_string(usb_interface);
  return s;
}

std::vector<UsbVideoNode> ListUsbVideoNodes(const std::string& sysfs_root,
                                            const std::string& dev_root) {
  std::vector<UsbVideoNode> nodes;
  std::error_code ec;
  const fs::path class_dir = fs::path(sysfs_root) / "class" / "video4linux";
  for (fs::directory_iterator it(class_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= 5 || name.compare(0, 5, "video") != 0 ||
        !std::all_of(name.begin() + 5, name.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    std::error_code link_ec;
    const fs::path interface_dir = fs::canonical(it->path() / "device", link_ec);
    if (link_ec) continue;
    const fs::path usb_dir = interface_dir.parent_path();
    const auto vendor = ReadHex16(usb_dir / "idVendor");
    const auto product = ReadHex16(usb_dir / "idProduct");
    const auto interface_number = ReadInt(interface_dir / "bInterfaceNumber", 16);
    if (!vendor || !product || !interface_number) continue;  // not a USB video node
    UsbVideoNode node;
    node.name = name;
    node.device_path = (fs::path(dev_root) / name).string();
    node.vendor_id = *vendor;
    node.product_id = *product;
    node.port_path = usb_dir.filename().string();
    node.serial = ReadAttribute(usb_dir / "serial").value_or("");
    node.interface_number = *interface_number;
    node.index = ReadInt(it->path() / "index", 10).value_or(0);
    nodes.push_back(std::move(node));
  }
  std::sort(nodes.begin(), nodes.end(), [](const UsbVideoNode& a, const UsbVideoNode& b) {
    return NodeNumber(a.name) < NodeNumber(b.name);
  });
  return nodes;
}

bool Matches(const CameraIdentity& identity, const UsbVideoNode& node) {
  return identity.usb_vendor_id == node.vendor_id && identity.usb_product_id == node.product_id &&
         (identity.usb_port_path.empty() || identity.usb_port_path == node.port_path) &&
         (identity.usb_serial.empty() || identity.usb_serial == node.serial) &&
         (identity.usb_interface < 0 || identity.usb_interface == node.interface_number);
}

}  // namespace longmap::drivers::v4l2

#include "drivers/usb_imu/hw_monitor.h"

#include <cstdio>
#include <string>

namespace longmap::drivers::usb_imu {
namespace {

void PutU16(std::vector<uint8_t>* out, uint16_t v) {
  out->push_back(static_cast<uint8_t>(v & 0xff));
  out->push_back(static_cast<uint8_t>(v >> 8));
}
void PutU32(std::vector<uint8_t>* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>((v >> (8 * i)) & 0xff));
}
std::string OpcodeName(Zr300Opcode opcode) {
  char s[16];
  std::snprintf(s, sizeof(s), "0x%02x", static_cast<unsigned>(opcode));
  return std::string("HW monitor command ") + s;
}

constexpr int kReplyBytes = 1024;

}  // namespace

std::vector<uint8_t> EncodeHwMonitorRequest(uint32_t opcode, const std::array<uint32_t, 4>& params,
                                            const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out;
  const size_t total = 4 + 4 + 16 + payload.size();
  out.reserve(total);
  PutU16(&out, static_cast<uint16_t>(total - 4));
  PutU16(&out, kHwMonitorMagic);
  PutU32(&out, opcode);
  for (uint32_t p : params) PutU32(&out, p);
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

core::Expected<std::vector<uint8_t>> SendHwMonitorCommand(UsbDeviceHandle& handle,
                                                          const HwMonitorOptions& options,
                                                          const SleepFn& sleep, Zr300Opcode opcode,
                                                          const std::array<uint32_t, 4>& params,
                                                          const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> request =
      EncodeHwMonitorRequest(static_cast<uint32_t>(opcode), params, payload);
  int written = 0;
  int r = handle.BulkTransfer(options.out_endpoint, request.data(),
                              static_cast<int>(request.size()), &written, options.usb_timeout_ms);
  if (r != LIBUSB_SUCCESS || written != static_cast<int>(request.size())) {
    return core::IoError(OpcodeName(opcode) + ": request: " +
                         (r != LIBUSB_SUCCESS ? libusb_error_name(r) : "short write"));
  }
  if (sleep) sleep(options.reply_delay_ns);
  std::vector<uint8_t> reply(kReplyBytes);
  int read = 0;
  r = handle.BulkTransfer(options.in_endpoint, reply.data(), kReplyBytes, &read,
                          options.usb_timeout_ms);
  if (r != LIBUSB_SUCCESS) {
    return core::IoError(OpcodeName(opcode) + ": reply: " + libusb_error_name(r));
  }
  if (read < 4) {
    return core::Corrupt(OpcodeName(opcode) + ": reply of " + std::to_string(read) +
                         " bytes, expected at least 4");
  }
  const uint32_t echo = static_cast<uint32_t>(reply[0]) | (static_cast<uint32_t>(reply[1]) << 8) |
                        (static_cast<uint32_t>(reply[2]) << 16) |
                        (static_cast<uint32_t>(reply[3]) << 24);
  if (echo != static_cast<uint32_t>(opcode)) {
    return core::Corrupt(OpcodeName(opcode) + ": reply echoes opcode " + std::to_string(echo));
  }
  return std::vector<uint8_t>(reply.begin() + 4, reply.begin() + read);
}

}  // namespace longmap::drivers::usb_imu

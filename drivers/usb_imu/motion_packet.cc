#include "drivers/usb_imu/motion_packet.h"

#include <string>

namespace longmap::drivers::usb_imu {
namespace {

uint16_t U16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t U32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
int16_t I16(const uint8_t* p) { return static_cast<int16_t>(U16(p)); }

constexpr int kImuOffset = 8;
constexpr int kImuEntryBytes = 12;
constexpr int kEventOffset = 56;
constexpr int kEventEntryBytes = 6;

}  // namespace

core::Expected<MotionPacket> ParseMotionPacket(const uint8_t* data) {
  MotionPacket packet;
  packet.error_state = U16(data);
  packet.status = U16(data + 2);
  const int imu_count = U16(data + 4);
  const int event_count = U16(data + 6);
  if (imu_count > kMaxImuEntries || event_count > kMaxEventEntries) {
    return core::ParseError("motion packet: imu_entries_num " + std::to_string(imu_count) +
                            ", non_imu_entries_num " + std::to_string(event_count) +
                            ": expected at most 4 and 8");
  }
  packet.imu_count = imu_count;
  packet.event_count = event_count;
  for (int i = 0; i < imu_count; ++i) {
    const uint8_t* e = data + kImuOffset + i * kImuEntryBytes;
    const uint16_t head = U16(e);
    ImuEntry& entry = packet.imu[i];
    entry.source = static_cast<uint8_t>(head & 0x7);
    entry.counter = static_cast<uint16_t>((head >> 3) & 0xfff);
    entry.valid = (head & 0x8000) != 0;
    entry.ticks = U32(e + 2);
    entry.raw = {I16(e + 6), I16(e + 8), I16(e + 10)};
  }
  for (int i = 0; i < event_count; ++i) {
    const uint8_t* e = data + kEventOffset + i * kEventEntryBytes;
    const uint16_t head = U16(e);
    EventEntry& entry = packet.events[i];
    entry.source = static_cast<uint8_t>(head & 0x7);
    entry.frame_number = static_cast<uint16_t>((head >> 3) & 0xfff);
    entry.ticks = U32(e + 2);
  }
  return packet;
}

const char* ErrorBitName(int bit) {
  static constexpr const char* kNames[kNumErrorBits] = {
      "imu_not_responding",    "illegal_configuration", "ts_fifo_overflow",
      "imu_fifo_overflow",     "watchdog_reset",        "crc_error",
      "missing_data_from_imu", "bootloader_failure",    "eeprom_error",
      "bist_check_failed",     "uctrl_not_responding",  "cx3_fifo_overflow",
      "general_cx3_failure",   "cx3_usb_failure"};
  return bit >= 0 && bit < kNumErrorBits ? kNames[bit] : "unknown";
}

Eigen::Vector3d AccelToMps2(const std::array<int16_t, 3>& raw) {
  // Arithmetic shift (defined for negative values since C++20) keeps the sign of the 12 bits.
  return Eigen::Vector3d(raw[0] >> 4, raw[1] >> 4, raw[2] >> 4) * kAccelMps2PerLsb;
}

Eigen::Vector3d GyroToRadps(const std::array<int16_t, 3>& raw) {
  return Eigen::Vector3d(raw[0], raw[1], raw[2]) * kGyroRadpsPerLsb;
}

}  // namespace longmap::drivers::usb_imu

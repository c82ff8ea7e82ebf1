#pragma once

// The ZR300 motion module's interrupt payload (EP 0x84), per shared/reference/zr300.md §2 (LRS
// motion-module.cpp, "IMU SaS spec 3.3.2"). A transfer holds floor(length / 104) packets of
// 104 bytes, little-endian:
//   0  uint16 error_state   bits 0..13, see ErrorBitName
//   2  uint16 status        bit 1 pwr_mode_change_done, bits 2..5 CX3 packet counter
//   4  uint16 imu_entries_num       <= 4
//   6  uint16 non_imu_entries_num   <= 8
//   8  4 x 12-byte IMU entries: uint16 {bits 0-2 source+1, 3-14 counter, 15 valid},
//      uint32 ticks, int16 x, y, z
//  56  8 x 6-byte timestamp events: uint16 {bits 0-2 source+1, 3-14 frame number}, uint32 ticks
// Ticks are 31.25 ns (a 32 MHz counter, 32 bits: wraps every 134.2 s).
// Scaling (fixed presets, not read from the device):
//   accel: the 12 MSBs of the int16 hold the data: (raw >> 4) * 9.80665 * 4 / 2048 m/s^2 (+-4 g)
//   gyro:  raw * 1000 pi / (180 * 32767) rad/s (+-1000 deg/s)
// Axes: x right, y down, z forward. Factory intrinsics (scale, bias) are not applied here.

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers::usb_imu {

constexpr int kMotionPacketBytes = 104;
constexpr int kMaxImuEntries = 4;
constexpr int kMaxEventEntries = 8;
constexpr int kNumErrorBits = 14;

// The raw source field (source + 1 in LRS terms).
enum class MotionSource : uint8_t {
  kAccel = 1,
  kGyro = 2,
  kDepthCamera = 3,
  kFisheyeCamera = 4,  // LRS "MOTION_CAM"
  kGpio0 = 5,
  kGpio1 = 6,
  kGpio2 = 7,
};
constexpr int kNumMotionSources = 8;  // indexable by the 3-bit field

struct ImuEntry {
  uint8_t source = 0;    // MotionSource value; 1 or 2 when well-formed
  uint16_t counter = 0;  // 12-bit per-source sample counter
  bool valid = false;
  uint32_t ticks = 0;
  std::array<int16_t, 3> raw{};
};

struct EventEntry {
  uint8_t source = 0;         // 3..7 when well-formed
  uint16_t frame_number = 0;  // 12-bit per-source counter
  uint32_t ticks = 0;
};

struct MotionPacket {
  uint16_t error_state = 0;
  uint16_t status = 0;
  int imu_count = 0;
  int event_count = 0;
  std::array<ImuEntry, kMaxImuEntries> imu{};
  std::array<EventEntry, kMaxEventEntries> events{};

  uint8_t cx3_counter() const { return static_cast<uint8_t>((status >> 2) & 0xf); }
};

// Parses one packet of exactly kMotionPacketBytes. ParseError when an entry count exceeds its
// limit. A non-zero error_state is returned as parsed: the caller decides (and counts).
core::Expected<MotionPacket> ParseMotionPacket(const uint8_t* data);

// "imu_not_responding", ... for bits 0..13.
const char* ErrorBitName(int bit);

constexpr double kAccelMps2PerLsb = 9.80665 * 4.0 / 2048.0;
constexpr double kGyroRadpsPerLsb = 1000.0 * 3.14159265358979323846 / (180.0 * 32767.0);

Eigen::Vector3d AccelToMps2(const std::array<int16_t, 3>& raw);
Eigen::Vector3d GyroToRadps(const std::array<int16_t, 3>& raw);

// 31.25 ns per tick, exactly: ns = ticks * 125 / 4 (rounded down to whole ns).
constexpr core::TimeNs TicksToNs(int64_t ticks) { return ticks * 125 / 4; }

}  // namespace longmap::drivers::usb_imu

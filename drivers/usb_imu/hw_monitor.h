#pragma once

// The ZR300 adapter board's command channel ("HW monitor", zr300.md §2) on 0ad0 interface 2:
// a request on bulk OUT 0x01, a pause, the reply from bulk IN 0x81. Request, little-endian:
//   uint16 length (total bytes - 4), uint16 magic 0xCDAB, uint32 opcode, uint32 param1..4, payload
// Reply: uint32 opcode echo, then data.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "drivers/usb_imu/usb_backend.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers::usb_imu {

enum class Zr300Opcode : uint32_t {
  kGetVersion = 0x03,            // GVD: adapter FW version at offset 0, motion module's at 4
  kMotionModulePower = 0x0A,     // MMPWR: param1 1 on / 0 off; also powers the fisheye
  kMotionModuleActivate = 0x0E,  // MM_ACTIVATE: param1 1 starts / 0 stops the motion events
  kSerialNumber = 0x10,          // MM_SNB
  kCalibrationTables = 0x11,     // MM_TRB
};

constexpr uint16_t kHwMonitorMagic = 0xCDAB;

struct HwMonitorOptions {
  uint8_t out_endpoint = 0x01;
  uint8_t in_endpoint = 0x81;
  unsigned usb_timeout_ms = 1000;                              // per bulk transfer (LRS)
  core::TimeNs reply_delay_ns = 20 * core::kNsPerMillisecond;  // between request and reply (LRS)
};

using SleepFn = std::function<void(core::TimeNs)>;

std::vector<uint8_t> EncodeHwMonitorRequest(uint32_t opcode, const std::array<uint32_t, 4>& params,
                                            const std::vector<uint8_t>& payload = {});

// Sends one command; returns the reply data after the opcode echo. Errors name the opcode and the
// libusb error; a wrong echo is kCorrupt.
core::Expected<std::vector<uint8_t>> SendHwMonitorCommand(UsbDeviceHandle& handle,
                                                          const HwMonitorOptions& options,
                                                          const SleepFn& sleep, Zr300Opcode opcode,
                                                          const std::array<uint32_t, 4>& params,
                                                          const std::vector<uint8_t>& payload = {});

}  // namespace longmap::drivers::usb_imu

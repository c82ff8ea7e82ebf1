#pragma once

// The ZR300 motion module (8086:0ad0, interface 2) as a synchronous state machine driven by one
// event thread (Zr300ImuSource provides it): RunOnce() connects when due, otherwise lets libusb
// run transfer callbacks for up to event_timeout_ms. Everything that touches the device - the
// command channel, transfers, close - happens on that one thread, so no lock guards the handle.
//
// Connect: open, auto-detach, claim interface 2 (never the UVC interfaces: that would remove the
// fisheye's /dev/video node), MM_ACTIVATE(0), MMPWR(0), MMPWR(1), wait 300 ms, MM_ACTIVATE(1),
// then num_transfers interrupt transfers on EP 0x84, each resubmitted from its callback.
//
// Per transfer (host time taken at callback entry): packets are parsed one by one; a packet with
// error bits or bad entry counts is dropped alone and counted (LRS abandoned the rest of the
// transfer). Ticks are unwrapped per source (32 bit; new sources seeded from the device's latest
// time so all share one epoch), counters per source (12 bit; a jump counts the missed samples).
// The newest device time of the transfer and the arrival time feed the ClockMapper; every sample
// and timestamp event is then mapped to host time and handed to the sink.
//
// Unplug: libusb completes transfers with LIBUSB_TRANSFER_NO_DEVICE; once none is in flight the
// transfers are freed and the handle closed (no release: the device is gone), and the device is
// looked up again every reconnect_interval_ns. The unwrappers and the clock fit restart: the
// module's clock restarts with its power.
//
// Shutdown: cancel every transfer, run events until all callbacks have reported (bounded), then
// MM_ACTIVATE(0), MMPWR(0), release and close.

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "drivers/clock_mapping.h"
#include "drivers/sensor_source.h"
#include "drivers/usb_imu/hw_monitor.h"
#include "drivers/usb_imu/motion_packet.h"
#include "drivers/usb_imu/usb_backend.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers::usb_imu {

struct MotionModuleOptions {
  uint16_t vendor_id = 0x8086;
  uint16_t product_id = 0x0ad0;
  std::string port_path;  // "2-1.3"; "" takes the first 0ad0 found
  int interface_number = 2;
  uint8_t imu_endpoint = 0x84;
  int num_transfers = 4;  // in flight at once
  // A multiple of wMaxPacketSize, so the last packet never overflows the buffer (libusb io.c).
  int transfer_bytes = 1024;
  int event_timeout_ms = 100;  // one RunOnce waits at most this long
  core::TimeNs power_settle_ns = 300 * core::kNsPerMillisecond;  // MMPWR(1) -> MM_ACTIVATE(1)
  // Payloads this soon after activation are stale (buffered before it) and dropped.
  core::TimeNs discard_after_activation_ns = 50 * core::kNsPerMillisecond;
  core::TimeNs reconnect_interval_ns = 500 * core::kNsPerMillisecond;
  core::TimeNs cancel_timeout_ns = 1 * core::kNsPerSecond;  // bound on waiting for cancellations
  int max_consecutive_transfer_errors = 10;                 // then the device is treated as lost
  // Health stays kDegraded this long after a bad packet or a counter gap.
  core::TimeNs degraded_hold_ns = 1 * core::kNsPerSecond;
  core::TimeNs stall_timeout_ns = 100 * core::kNsPerMillisecond;  // no sample: degraded
  HwMonitorOptions hw_monitor;
  ClockMapperOptions clock;

  core::Status Validate() const;
};

struct MotionModuleStats {
  uint64_t transfers = 0;          // completed with data
  uint64_t packets = 0;            // parsed and used
  uint64_t bad_packets = 0;        // error_state != 0, dropped
  uint64_t malformed_packets = 0;  // entry counts beyond 4 / 8, dropped
  uint64_t partial_transfers = 0;  // length not a multiple of 104 (the tail is ignored)
  uint64_t invalid_entries = 0;    // valid bit clear or unknown source
  uint64_t out_of_order = 0;       // a source's time did not increase
  uint64_t stale_packets = 0;      // right after activation
  uint64_t transfer_errors = 0;    // ERROR / STALL / OVERFLOW / failed resubmit
  uint64_t accel_samples = 0;
  uint64_t gyro_samples = 0;
  uint64_t events = 0;
  uint64_t accel_gaps = 0;    // jumps of the accel counter
  uint64_t accel_missed = 0;  // samples missing in them
  uint64_t gyro_gaps = 0;
  uint64_t gyro_missed = 0;
  uint64_t clock_resets = 0;  // the fit restarted on a jump of the device clock
  uint64_t unplugs = 0;
  uint64_t reconnects = 0;
  uint64_t connect_failures = 0;
  std::array<uint64_t, kNumErrorBits> error_bits{};  // per bit of error_state
};

// What the reader needs from the system; all must outlive it.
struct MotionModuleEnvironment {
  UsbBackend* usb = nullptr;
  const core::Clock* clock = nullptr;
  SleepFn sleep;  // blocking wait (std::this_thread::sleep_for in production)
};

class MotionModuleReader {
 public:
  // `sink` receives accel and gyro measurements (one part set each) and timestamp events on the
  // thread that calls RunOnce. Fails on invalid options; the environment's pointers and the sink
  // must be set and outlive the reader (LONGMAP_CHECK: a programming error).
  static core::Expected<std::unique_ptr<MotionModuleReader>> Create(
      MotionModuleOptions options, MotionModuleEnvironment environment, SensorSink* sink);
  ~MotionModuleReader();
  MotionModuleReader(const MotionModuleReader&) = delete;
  MotionModuleReader& operator=(const MotionModuleReader&) = delete;

  // Returns how long the caller may wait before the next call is useful (> 0 while waiting to
  // reconnect), else 0.
  core::TimeNs RunOnce();
  // Stops streaming and releases the device; the next RunOnce reconnects at once.
  void Shutdown();

  bool streaming() const { return state_ == State::kStreaming; }
  int transfers_in_flight() const { return in_flight_; }
  // Thread-safe snapshots.
  MotionModuleStats stats() const;
  std::vector<StreamStatus> Status() const;  // "accel", "gyro"
  std::string firmware_version() const;

 private:
  MotionModuleReader(MotionModuleOptions options, MotionModuleEnvironment environment,
                     SensorSink* sink, ClockMapper clock);

  enum class State { kClosed, kStreaming, kLost };
  struct Slot {
    std::unique_ptr<UsbTransfer> transfer;
    bool in_flight = false;
  };

  core::Status Connect();
  core::Status Command(Zr300Opcode opcode, uint32_t param1);
  void OnTransfer(int slot, libusb_transfer_status status, const uint8_t* data, int length);
  void ParseTransfer(core::TimeNs host_ns, const uint8_t* data, int length);
  void Resubmit(int slot);
  void MarkGone(const std::string& why);
  void CancelAll();
  void Release(bool device_alive);
  void ResetStreams();
  void NoteProblem();  // requires mutex_
  void SetState(State state);

  MotionModuleOptions options_;
  MotionModuleEnvironment env_;
  SensorSink* sink_;
  State state_ = State::kClosed;
  std::unique_ptr<UsbDeviceHandle> handle_;
  std::vector<Slot> slots_;
  int in_flight_ = 0;
  bool device_gone_ = false;
  bool stopping_ = false;
  bool ever_connected_ = false;
  int consecutive_errors_ = 0;
  core::TimeNs next_attempt_ns_ = 0;
  core::TimeNs activation_ns_ = 0;

  // Per raw source field (0..7): 32-bit tick and 12-bit counter unwrapping.
  std::vector<WrapUnwrapper> ticks_;
  std::vector<WrapUnwrapper> counters_;
  std::array<int64_t, kNumMotionSources> last_ticks_{};
  bool have_device_time_ = false;
  int64_t latest_ticks_ = 0;
  ClockMapper clock_;

  mutable std::mutex mutex_;  // guards everything below (read by Status from other threads)
  MotionModuleStats stats_;
  std::string last_error_;
  std::string firmware_version_;
  core::TimeNs last_problem_ns_ = 0;
  bool had_problem_ = false;
  core::TimeNs last_accel_ns_ = 0;  // host time of the last delivered sample, per stream
  core::TimeNs last_gyro_ns_ = 0;
  State public_state_ = State::kClosed;  // state_ as seen from other threads
};

}  // namespace longmap::drivers::usb_imu

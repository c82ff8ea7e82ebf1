#pragma once

// Gives ZR300 fisheye frames the motion module's time. The module sends a MOTION_CAM timestamp
// event (12-bit frame number, 32 MHz time) per fisheye frame; the frame itself carries only a
// 4-bit counter in pixel LSBs. Intel's legacy library compared a counter it rebuilt from those 4
// bits with the 12-bit number, which breaks after 15 lost frames. Here (zr300.md §2): match the
// low 4 bits, keep a window of recent events, and resolve the 1-in-16 ambiguity by the event
// nearest the V4L2 buffer time minus the learned V4L2 latency (V4L2 stamps the first USB packet
// of the frame, later than the event by readout and transfer).

#include <cstdint>
#include <deque>
#include <optional>

#include "drivers/sensor_source.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers::usb_imu {

// Where the 4-bit counter sits; adapter-board firmware decides (zr300.md §1).
enum class FisheyeCounterLayout {
  kLsbOfPixels0To3,  // FW >= 1.27.2.90: bit 0 of pixels 0..3, pixel 0 = bit 0
  kLowNibblePixel0,  // older firmware: the low nibble of pixel 0
};
uint8_t ReadFisheyeCounter(const CameraFrame& frame, FisheyeCounterLayout layout);
// Exposure embedded by FW >= 1.27.2.90: bit 0 of pixels 4..11, units of 0.2 ms; in microseconds.
int ReadFisheyeExposureUs(const CameraFrame& frame);

struct FisheyeMatcherOptions {
  int max_events = 64;  // events kept (~2 s at 30 Hz)
  // |v4l2 time - (event time + latency)| beyond this is no match (half a 30 Hz frame period).
  core::TimeNs max_residual_ns = 15 * core::kNsPerMillisecond;
  double latency_gain = 0.1;  // weight of a new match in the latency average
  // Before any match, an event may precede the V4L2 time by at most this.
  core::TimeNs max_initial_latency_ns = 100 * core::kNsPerMillisecond;

  core::Status Validate() const;
};

class FisheyeEventMatcher {
 public:
  // Fails on invalid options (the message names the field and its value).
  static core::Expected<FisheyeEventMatcher> Create(FisheyeMatcherOptions options = {});

  void AddEvent(const TimestampEvent& event);  // keeps kFisheyeCamera events only
  // The event's host time for a frame with embedded counter `counter4` and V4L2 time
  // `v4l2_t_ns`, or nullopt. A matched event and every older one leave the window.
  std::optional<core::TimeNs> Match(uint8_t counter4, core::TimeNs v4l2_t_ns);

  std::optional<double> latency_ns() const { return latency_ns_; }
  uint64_t matched() const { return matched_; }
  uint64_t unmatched() const { return unmatched_; }

 private:
  explicit FisheyeEventMatcher(FisheyeMatcherOptions options) : options_(options) {}

  FisheyeMatcherOptions options_;
  std::deque<TimestampEvent> events_;
  std::optional<double> latency_ns_;
  uint64_t matched_ = 0;
  uint64_t unmatched_ = 0;
};

}  // namespace longmap::drivers::usb_imu

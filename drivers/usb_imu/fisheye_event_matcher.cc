#include "drivers/usb_imu/fisheye_event_matcher.h"

#include <cmath>
#include <limits>
#include <string>

#include "shared/core/check.h"

namespace longmap::drivers::usb_imu {

uint8_t ReadFisheyeCounter(const CameraFrame& frame, FisheyeCounterLayout layout) {
  LONGMAP_CHECK(frame.width >= 12 && !frame.pixels.empty(), "fisheye frame too small");
  if (layout == FisheyeCounterLayout::kLowNibblePixel0) return frame.pixels[0] & 0x0f;
  uint8_t counter = 0;
  for (int bit = 0; bit < 4; ++bit) counter |= static_cast<uint8_t>((frame.pixels[bit] & 1) << bit);
  return counter;
}

int ReadFisheyeExposureUs(const CameraFrame& frame) {
  LONGMAP_CHECK(frame.width >= 12 && !frame.pixels.empty(), "fisheye frame too small");
  int value = 0;
  for (int bit = 0; bit < 8; ++bit) value |= (frame.pixels[4 + bit] & 1) << bit;
  return value * 200;
}

core::Status FisheyeMatcherOptions::Validate() const {
  if (max_events < 16) {
    return core::InvalidArgument("FisheyeMatcherOptions.max_events: expected >= 16, got " +
                                 std::to_string(max_events));
  }
  if (max_residual_ns <= 0 || max_initial_latency_ns <= 0) {
    return core::InvalidArgument(
        "FisheyeMatcherOptions: max_residual_ns and "
        "max_initial_latency_ns must be > 0");
  }
  if (!(latency_gain > 0.0 && latency_gain <= 1.0)) {
    return core::InvalidArgument("FisheyeMatcherOptions.latency_gain: expected in (0, 1], got " +
                                 std::to_string(latency_gain));
  }
  return core::Status::Ok();
}

core::Expected<FisheyeEventMatcher> FisheyeEventMatcher::Create(FisheyeMatcherOptions options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return FisheyeEventMatcher(options);
}

void FisheyeEventMatcher::AddEvent(const TimestampEvent& event) {
  if (event.source != TimestampEvent::Source::kFisheyeCamera) return;
  events_.push_back(event);
  if (static_cast<int>(events_.size()) > options_.max_events) events_.pop_front();
}

std::optional<core::TimeNs> FisheyeEventMatcher::Match(uint8_t counter4, core::TimeNs v4l2_t_ns) {
  int best = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(events_.size()); ++i) {
    const TimestampEvent& e = events_[i];
    if ((e.frame_number & 0xf) != (counter4 & 0xf)) continue;
    const double lag_ns = static_cast<double>(v4l2_t_ns - e.t_ns);
    double cost;
    if (latency_ns_) {
      cost = std::abs(lag_ns - *latency_ns_);
      if (cost > static_cast<double>(options_.max_residual_ns)) continue;
    } else {
      // No latency learned yet: the event must precede the buffer, the closest one wins.
      if (lag_ns < 0 || lag_ns > static_cast<double>(options_.max_initial_latency_ns)) continue;
      cost = lag_ns;
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = i;
    }
  }
  if (best < 0) {
    ++unmatched_;
    return std::nullopt;
  }
  const TimestampEvent event = events_[best];
  const double lag_ns = static_cast<double>(v4l2_t_ns - event.t_ns);
  latency_ns_ =
      latency_ns_ ? *latency_ns_ + options_.latency_gain * (lag_ns - *latency_ns_) : lag_ns;
  events_.erase(events_.begin(), events_.begin() + best + 1);
  ++matched_;
  return event.t_ns;
}

}  // namespace longmap::drivers::usb_imu

#include "drivers/clock_mapping.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "shared/core/check.h"

namespace longmap::drivers {

WrapUnwrapper::WrapUnwrapper(int bits) : bits_(bits) {
  LONGMAP_CHECK(bits >= 1 && bits <= 62, "WrapUnwrapper: bits must be in 1..62");
  mask_ = (uint64_t{1} << bits) - 1;
}

int64_t WrapUnwrapper::Nearest(uint64_t raw, int64_t reference) const {
  const uint64_t range = uint64_t{1} << bits_;
  // Two's complement makes (reference mod 2^N) a mask, also for negative references.
  const uint64_t delta = (raw - static_cast<uint64_t>(reference)) & mask_;
  const int64_t signed_delta = delta >= range / 2
                                   ? static_cast<int64_t>(delta) - static_cast<int64_t>(range)
                                   : static_cast<int64_t>(delta);
  return reference + signed_delta;
}

int64_t WrapUnwrapper::Unwrap(uint64_t raw) {
  raw &= mask_;
  if (!has_last_) {
    last_ = has_seed_ ? Nearest(raw, seed_) : static_cast<int64_t>(raw);
    has_last_ = true;
  } else {
    last_ = Nearest(raw, last_);
  }
  return last_;
}

void WrapUnwrapper::Seed(int64_t reference) {
  has_seed_ = true;
  seed_ = reference;
}

void WrapUnwrapper::Reset() {
  has_last_ = false;
  has_seed_ = false;
  last_ = 0;
}

core::Status ClockMapperOptions::Validate() const {
  auto bad = [](const std::string& field, const std::string& expected, const std::string& got) {
    return core::InvalidArgument("ClockMapperOptions." + field + ": expected " + expected +
                                 ", got " + got);
  };
  if (window_ns <= 0) return bad("window_ns", "> 0", std::to_string(window_ns));
  if (max_points < 2) return bad("max_points", ">= 2", std::to_string(max_points));
  if (min_skew_span_ns < 0 || min_skew_span_ns >= window_ns) {
    return bad("min_skew_span_ns", "in [0, window_ns)", std::to_string(min_skew_span_ns));
  }
  if (!(max_abs_skew >= 0.0 && max_abs_skew <= 0.01)) {
    return bad("max_abs_skew", "in [0, 0.01]", std::to_string(max_abs_skew));
  }
  if (reset_threshold_ns <= 0) {
    return bad("reset_threshold_ns", "> 0", std::to_string(reset_threshold_ns));
  }
  if (max_consecutive_late < 1) {
    return bad("max_consecutive_late", ">= 1", std::to_string(max_consecutive_late));
  }
  return core::Status::Ok();
}

core::Expected<ClockMapper> ClockMapper::Create(ClockMapperOptions options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return ClockMapper(options);
}

namespace {
// > 0 when a -> b -> c turns left (counter-clockwise): c lies above the line through a and b.
template <typename P>
double Cross(const P& a, const P& b, const P& c) {
  return static_cast<double>(b.x - a.x) * static_cast<double>(c.y - a.y) -
         static_cast<double>(b.y - a.y) * static_cast<double>(c.x - a.x);
}
}  // namespace

bool ClockMapper::AddObservation(core::TimeNs device_ns, core::TimeNs host_ns) {
  const Point p{device_ns, host_ns - device_ns};
  bool restart = false;
  if (!points_.empty()) {
    const Point& last = points_.back();
    if (p.x < last.x) {
      restart = true;
    } else if (p.x == last.x) {
      // Two arrivals of one device instant: only the earlier one bounds the delay.
      if (p.y >= last.y) return false;
      points_.pop_back();
      RebuildHull();
    } else {
      const double residual_ns = Residual(p);
      if (residual_ns < -static_cast<double>(options_.reset_threshold_ns)) {
        restart = true;
      } else if (residual_ns > static_cast<double>(options_.reset_threshold_ns)) {
        restart = ++consecutive_late_ >= options_.max_consecutive_late;
      } else {
        consecutive_late_ = 0;
      }
    }
  }
  if (restart) {
    Reset();
    ++resets_;
  }
  Append(p);

  // The oldest point is always a hull vertex, so every expiry would mean an O(n) rebuild (hidden
  // points may surface). Expiring in batches, once the window is an eighth too long, makes that
  // rebuild rare: the window holds between window_ns and 1.125 window_ns of data.
  const bool too_many = static_cast<int>(points_.size()) > options_.max_points;
  if (too_many || points_.front().x < p.x - options_.window_ns - options_.window_ns / 8) {
    const int keep = options_.max_points - options_.max_points / 8;
    while (static_cast<int>(points_.size()) > keep ||
           points_.front().x < p.x - options_.window_ns) {
      points_.pop_front();
    }
    RebuildHull();
  }
  Refit();
  return restart;
}

void ClockMapper::Append(const Point& p) {
  points_.push_back(p);
  while (hull_.size() >= 2 && Cross(hull_[hull_.size() - 2], hull_.back(), p) <= 0.0) {
    hull_.pop_back();
  }
  hull_.push_back(p);
}

void ClockMapper::RebuildHull() {
  hull_.clear();
  for (const Point& p : points_) {
    while (hull_.size() >= 2 && Cross(hull_[hull_.size() - 2], hull_.back(), p) <= 0.0) {
      hull_.pop_back();
    }
    hull_.push_back(p);
  }
}

void ClockMapper::Refit() {
  if (points_.empty()) return;
  const int64_t span_ns = points_.back().x - points_.front().x;
  const int64_t x_mid = points_.front().x + span_ns / 2;
  double slope = 0.0;
  if (hull_.size() >= 2 && span_ns >= options_.min_skew_span_ns) {
    // The hull edge over the window's centre solves the LP (see the header).
    auto right = std::upper_bound(hull_.begin(), hull_.end(), x_mid,
                                  [](int64_t x, const Point& q) { return x < q.x; });
    if (right == hull_.end()) --right;
    if (right == hull_.begin()) ++right;
    const Point& a = *(right - 1);
    const Point& b = *right;
    slope = static_cast<double>(b.y - a.y) / static_cast<double>(b.x - a.x);
    slope = std::clamp(slope, -options_.max_abs_skew, options_.max_abs_skew);
  }
  // The highest line of this slope below every point: a = min_i (y_i - slope (x_i - x_mid)).
  // Hull vertices suffice, since the lowest point in any direction is a hull vertex.
  double lowest = std::numeric_limits<double>::infinity();
  for (const Point& q : hull_) {
    lowest = std::min(lowest, static_cast<double>(q.y - hull_.front().y) -
                                  slope * static_cast<double>(q.x - x_mid));
  }
  anchor_x_ = x_mid;
  anchor_y_ = hull_.front().y + static_cast<int64_t>(std::floor(lowest));
  slope_ = slope;
}

double ClockMapper::Residual(const Point& p) const {
  return static_cast<double>(p.y - anchor_y_) - slope_ * static_cast<double>(p.x - anchor_x_);
}

core::TimeNs ClockMapper::ToHost(core::TimeNs device_ns) const {
  LONGMAP_CHECK(has_fit(), "ClockMapper::ToHost before any observation");
  return device_ns + anchor_y_ +
         static_cast<int64_t>(std::llround(slope_ * static_cast<double>(device_ns - anchor_x_)));
}

void ClockMapper::Reset() {
  points_.clear();
  hull_.clear();
  slope_ = 0.0;
  anchor_x_ = 0;
  anchor_y_ = 0;
  consecutive_late_ = 0;
}

}  // namespace longmap::drivers

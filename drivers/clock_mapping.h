#pragma once

// Device clocks to host time. Two pieces:
//
// WrapUnwrapper turns an N-bit wrapping counter (the ZR300's 32-bit, 32 MHz timestamp; its 12-bit
// sample and frame counters) into a monotone int64 by taking, for each raw value, the unwrapped
// value nearest the previous one: u_k = u_{k-1} + ((raw_k - raw_{k-1}) mod 2^N, as a signed
// number). Each wrap adds exactly 2^N; Intel's legacy library added 2^32 - 1 and drifted one tick
// per wrap. Reordering by less than half the range is tolerated.
//
// ClockMapper fits host = device + offset(device) with offset(x) = a + b x online. USB delivery
// only ever adds delay, so every observation (x_i = device time, y_i = host arrival - x_i) lies on
// or above the true line: the truth is the lower envelope. Following Moon, Skelly and Towsley
// ("Estimation and removal of clock skew from network delay measurements", 1999) the estimate is
// the linear program
//     min_{a,b} sum_i (y_i - a - b x_i)   subject to   y_i >= a + b x_i for all i,
// whose solution is the edge of the lower convex hull that spans the window's centre abscissa
// (sum_i (a + b x_i) = N (a + b x_mean), maximised by the hull at x_mean). Heavy-tailed jitter
// cannot pull it: only the few points on the hull matter. The constant part of the latency (the
// smallest delay the USB stack ever shows) is indistinguishable from the offset and is absorbed
// in it; the camera-IMU calibration (Rig::time_offset_ns) takes care of what remains.

#include <cstdint>
#include <deque>
#include <vector>

#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers {

class WrapUnwrapper {
 public:
  explicit WrapUnwrapper(int bits);  // 1..62

  int64_t Unwrap(uint64_t raw);
  // The next Unwrap (after a Reset, or before the first) returns the value nearest `reference`
  // instead of the raw value itself; used so a source that starts late lands in the same epoch
  // as the device's other sources.
  void Seed(int64_t reference);
  void Reset();

  bool initialized() const { return has_last_; }
  int64_t last() const { return last_; }
  int bits() const { return bits_; }

 private:
  int64_t Nearest(uint64_t raw, int64_t reference) const;

  int bits_;
  uint64_t mask_;
  bool has_last_ = false;
  bool has_seed_ = false;
  int64_t seed_ = 0;
  int64_t last_ = 0;
};

struct ClockMapperOptions {
  // Observations older than this (in device time) leave the fit, so the skew can follow
  // temperature; 10 s holds ~2500 ZR300 transfers. They leave in batches: the window spans
  // window_ns to 1.125 window_ns.
  core::TimeNs window_ns = 10 * core::kNsPerSecond;
  int max_points = 8192;  // hard bound on memory, whatever the rate (batches of 1/8 leave)
  // Until the window spans this much device time the slope is too uncertain to use: offset only.
  core::TimeNs min_skew_span_ns = 1 * core::kNsPerSecond;
  // A crystal is good to ~100 ppm; a fitted skew beyond this is noise and is clamped.
  double max_abs_skew = 500e-6;
  // An arrival earlier than the fit by more than this cannot be delay: the device clock jumped
  // (reset, reconnect), so the fit restarts.
  core::TimeNs reset_threshold_ns = 20 * core::kNsPerMillisecond;
  // That many consecutive arrivals later than the fit by more than reset_threshold_ns also mean
  // a jump (forward) rather than jitter.
  int max_consecutive_late = 50;

  core::Status Validate() const;
};

class ClockMapper {
 public:
  // Fails on invalid options (the message names the field and its value).
  static core::Expected<ClockMapper> Create(ClockMapperOptions options = {});

  // Adds one (device time, host arrival time) pair. Device times must increase; a decrease
  // restarts the fit. Returns true when this observation restarted the fit.
  bool AddObservation(core::TimeNs device_ns, core::TimeNs host_ns);

  bool has_fit() const { return !points_.empty(); }
  // Host time of a device instant under the current fit; LONGMAP_CHECKs has_fit().
  core::TimeNs ToHost(core::TimeNs device_ns) const;
  // d(host)/d(device) - 1 of the current fit (0 while the window is short).
  double skew() const { return slope_; }
  void Reset();

  uint64_t resets() const { return resets_; }
  size_t window_size() const { return points_.size(); }
  size_t hull_size() const { return hull_.size(); }

 private:
  explicit ClockMapper(ClockMapperOptions options) : options_(options) {}

  struct Point {
    int64_t x;  // device ns
    int64_t y;  // host ns - device ns
  };
  void Append(const Point& p);
  void RebuildHull();
  void Refit();
  double Residual(const Point& p) const;  // y - offset(x), ns

  ClockMapperOptions options_;
  std::deque<Point> points_;  // the window, increasing x
  std::deque<Point> hull_;    // its lower convex hull, increasing x
  // offset(x) = anchor_y_ + slope_ * (x - anchor_x_)
  int64_t anchor_x_ = 0;
  int64_t anchor_y_ = 0;
  double slope_ = 0.0;
  int consecutive_late_ = 0;
  uint64_t resets_ = 0;
};

}  // namespace longmap::drivers

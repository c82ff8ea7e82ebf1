#pragma once

// Time is int64 nanoseconds everywhere (DESIGN.md). On the robot it is the host's CLOCK_MONOTONIC;
// in datasets it is whatever the recording used (EuRoC: ns since the epoch).

#include <atomic>
#include <cmath>
#include <cstdint>

namespace longmap::core {

using TimeNs = int64_t;

constexpr TimeNs kNsPerSecond = 1'000'000'000;
constexpr TimeNs kNsPerMillisecond = 1'000'000;
constexpr TimeNs kNsPerMicrosecond = 1'000;

constexpr double NsToSeconds(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }
constexpr double NsToMilliseconds(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-6; }
// Rounds to the nearest nanosecond (truncation would turn 0.3 s into 299999999 ns).
inline TimeNs SecondsToNs(double t_s) { return static_cast<TimeNs>(std::llround(t_s * 1e9)); }
inline TimeNs MillisecondsToNs(double t_ms) { return static_cast<TimeNs>(std::llround(t_ms * 1e6)); }

// The clock seam: code that needs "now" takes a Clock&, so tests drive time by hand.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimeNs NowNs() const = 0;
};

// CLOCK_MONOTONIC of the host.
class MonotonicClock final : public Clock {
 public:
  TimeNs NowNs() const override;
  // The process-wide instance, for code that has no clock passed in (it holds no state).
  static const MonotonicClock& Instance();
};

// A clock that moves only when told to; thread-safe so a test thread can drive a worker.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(TimeNs start_ns = 0) : now_ns_(start_ns) {}
  TimeNs NowNs() const override { return now_ns_.load(std::memory_order_acquire); }
  void SetNs(TimeNs t_ns) { now_ns_.store(t_ns, std::memory_order_release); }
  void AdvanceNs(TimeNs dt_ns) { now_ns_.fetch_add(dt_ns, std::memory_order_acq_rel); }

 private:
  std::atomic<TimeNs> now_ns_;
};

}  // namespace longmap::core

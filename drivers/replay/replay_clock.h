#pragma once

// The time seam of the replay source: "now" and "sleep until" on one clock. Pacing sleeps until
// absolute deadlines (clock_nanosleep TIMER_ABSTIME on CLOCK_MONOTONIC), so a late wake-up never
// shifts the deadlines after it: errors do not accumulate over a long replay. Tests use a clock
// whose sleep just jumps time forward, so paced replays run instantly and deterministically.

#include <atomic>
#include <vector>

#include "shared/core/time.h"

namespace longmap::drivers::replay {

class ReplayClock {
 public:
  virtual ~ReplayClock() = default;
  virtual core::TimeNs NowNs() const = 0;
  // Returns at or after t_ns (at once if t_ns is past). Callers bound the wait themselves (the
  // source sleeps in short slices so Stop() is prompt).
  virtual void SleepUntilNs(core::TimeNs t_ns) = 0;
};

// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME), EINTR retried.
class MonotonicReplayClock final : public ReplayClock {
 public:
  core::TimeNs NowNs() const override;
  void SleepUntilNs(core::TimeNs t_ns) override;
};

// Time moves only by sleeping (or by hand); each sleep target is recorded. Thread-safe for one
// sleeping thread and any number of readers.
class FakeReplayClock final : public ReplayClock {
 public:
  explicit FakeReplayClock(core::TimeNs start_ns = 0) : now_ns_(start_ns) {}
  core::TimeNs NowNs() const override { return now_ns_.load(std::memory_order_acquire); }
  void SleepUntilNs(core::TimeNs t_ns) override;
  void AdvanceNs(core::TimeNs dt_ns) { now_ns_.fetch_add(dt_ns, std::memory_order_acq_rel); }
  // Only safe to read once the sleeping thread has stopped.
  const std::vector<core::TimeNs>& sleep_targets() const { return sleep_targets_; }

 private:
  std::atomic<core::TimeNs> now_ns_;
  std::vector<core::TimeNs> sleep_targets_;
};

}  // namespace longmap::drivers::replay

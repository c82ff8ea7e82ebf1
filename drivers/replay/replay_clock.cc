#include "drivers/replay/replay_clock.h"

#include <cerrno>
#include <ctime>

namespace longmap::drivers::replay {

core::TimeNs MonotonicReplayClock::NowNs() const {
  return core::MonotonicClock::Instance().NowNs();
}

void MonotonicReplayClock::SleepUntilNs(core::TimeNs t_ns) {
  if (t_ns <= 0) return;
  timespec deadline{};
  deadline.tv_sec = static_cast<time_t>(t_ns / core::kNsPerSecond);
  deadline.tv_nsec = static_cast<long>(t_ns % core::kNsPerSecond);
  // clock_nanosleep returns the error number instead of setting errno; with TIMER_ABSTIME a
  // signal-interrupted sleep simply resumes towards the same deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
}

void FakeReplayClock::SleepUntilNs(core::TimeNs t_ns) {
  sleep_targets_.push_back(t_ns);
  core::TimeNs now = now_ns_.load(std::memory_order_acquire);
  while (now < t_ns && !now_ns_.compare_exchange_weak(now, t_ns, std::memory_order_acq_rel)) {
  }
}

}  // namespace longmap::drivers::replay

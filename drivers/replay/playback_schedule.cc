#include "drivers/replay/playback_schedule.h"

#include <algorithm>
#include <cmath>

#include "shared/core/check.h"

namespace longmap::drivers::replay {

void PlaybackSchedule::Anchor(core::TimeNs t0_ns, core::TimeNs host0_ns) {
  anchored_ = true;
  t0_ns_ = t0_ns;
  host0_ns_ = host0_ns;
}

core::TimeNs PlaybackSchedule::Deadline(core::TimeNs t_ns) const {
  LONGMAP_CHECK(anchored_, "PlaybackSchedule::Deadline before Anchor");
  const core::TimeNs dt_ns = t_ns - t0_ns_;
  // Rate 1 and 0 add the offset exactly; a double round trip would cost a nanosecond per ~2^53.
  if (rate_ <= 0.0 || rate_ == 1.0) return host0_ns_ + dt_ns;
  return host0_ns_ + static_cast<core::TimeNs>(std::llround(static_cast<double>(dt_ns) / rate_));
}

std::optional<core::TimeNs> PlaybackSchedule::SourceTimeNs(core::TimeNs stamp_ns) const {
  if (!restamp_) return stamp_ns;
  if (!anchored_) return std::nullopt;
  const core::TimeNs dt_ns = stamp_ns - host0_ns_;
  if (rate_ <= 0.0 || rate_ == 1.0) return t0_ns_ + dt_ns;
  return t0_ns_ + static_cast<core::TimeNs>(std::llround(static_cast<double>(dt_ns) * rate_));
}

std::optional<core::TimeNs> PlaybackSchedule::StampNs(core::TimeNs source_ns) const {
  if (!restamp_) return source_ns;
  if (!anchored_) return std::nullopt;
  return Deadline(source_ns);
}

bool SleepUntilOrStopped(ReplayClock* clock, core::TimeNs deadline_ns, core::TimeNs max_slice_ns,
                         const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_acquire)) {
    const core::TimeNs now_ns = clock->NowNs();
    if (now_ns >= deadline_ns) return true;
    clock->SleepUntilNs(std::min(deadline_ns, now_ns + max_slice_ns));
  }
  return false;
}

}  // namespace longmap::drivers::replay

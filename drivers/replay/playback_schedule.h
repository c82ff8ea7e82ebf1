#pragma once

// The timeline of a source that plays recorded or simulated data at a rate (ReplaySource,
// sim::SimSource). Once anchored by its first item (source time t0 published at host time host0),
// the item at source time t is due at the host deadline
//     deadline(t) = host0 + (t - t0) / R        (R = 0: host0 + (t - t0), stamps only)
// and a delivered stamp maps back to source time by the inverse. With restamp_to_host off, stamps
// are the source's own times and both maps are the identity.
//
// Not thread-safe: the owning source guards it with its own mutex.

#include <atomic>
#include <optional>

#include "drivers/replay/replay_clock.h"
#include "shared/core/time.h"

namespace longmap::drivers::replay {

class PlaybackSchedule {
 public:
  PlaybackSchedule(double rate, bool restamp_to_host) : rate_(rate), restamp_(restamp_to_host) {}

  void Anchor(core::TimeNs t0_ns, core::TimeNs host0_ns);
  bool anchored() const { return anchored_; }

  // The host deadline of source time t_ns; the schedule must be anchored.
  core::TimeNs Deadline(core::TimeNs t_ns) const;
  // A delivered stamp -> source time, and back; nullopt before the anchor (when restamping).
  std::optional<core::TimeNs> SourceTimeNs(core::TimeNs stamp_ns) const;
  std::optional<core::TimeNs> StampNs(core::TimeNs source_ns) const;

 private:
  double rate_;
  bool restamp_;
  bool anchored_ = false;
  core::TimeNs t0_ns_ = 0;
  core::TimeNs host0_ns_ = 0;
};

// Sleeps on `clock` until deadline_ns, in slices of at most max_slice_ns so that a stop request is
// noticed promptly. False if `stop` was set before the deadline.
bool SleepUntilOrStopped(ReplayClock* clock, core::TimeNs deadline_ns, core::TimeNs max_slice_ns,
                         const std::atomic<bool>& stop);

}  // namespace longmap::drivers::replay

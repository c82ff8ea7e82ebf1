#pragma once

// What every source that plays data on a PlaybackSchedule shares (ReplaySource: a recording;
// sim::SimSource: the simulator): the rig's streams and their health, the two threads and their
// lifecycle (a producer that loads or renders ahead, a publisher that makes every sink call, so
// sink calls are never concurrent), the schedule's stamps, lateness against deadlines, and the
// conversion of items to the sink's types. A derived source supplies the two loops.
//
// Lifecycle. Start runs ProduceLoop and PublishLoop on their own threads; a source plays once
// (Start after Stop is a FailedPrecondition). Stop sets the stop flag, wakes `changed_` and joins
// both threads. A derived class's destructor must call Stop() itself: the loops are its members'
// users, and the base destructor runs after they are gone (it only checks the threads are joined).

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/replay/playback_schedule.h"
#include "drivers/replay/replay_clock.h"
#include "drivers/sensor_source.h"
#include "shared/sensors/rig.h"

namespace longmap::drivers::replay {

// How a paced source (rate > 0) kept its deadlines.
struct DeliveryTiming {
  uint64_t paced = 0;             // items published against a deadline
  uint64_t late = 0;              // published more than the late threshold after it
  double mean_lateness_ns = 0.0;  // mean of (publication time - deadline), >= 0
  core::TimeNs max_lateness_ns = 0;
};

// The pacing options both sources have (see their option structs for the meaning).
struct PlaybackPacing {
  double rate = 1.0;
  bool restamp_to_host = true;
  core::TimeNs max_sleep_slice_ns = 0;
  core::TimeNs late_threshold_ns = 0;
};

class PlaybackSource : public SensorSource {
 public:
  ~PlaybackSource() override;

  core::Status Start(SensorSink* sink) final;
  void Stop() final;
  void Reconnect() final {}  // nothing to unplug
  // Streams: the rig's camera labels, then the IMU's label.
  std::vector<StreamStatus> Status() const final;

  // End of data: every item delivered, dropped or skipped.
  bool finished() const { return finished_.load(std::memory_order_acquire); }
  // Waits (real time) for finished(); false on timeout.
  bool WaitUntilFinished(core::TimeNs timeout_ns) const;

 protected:
  // `clock` (not owned, null: CLOCK_MONOTONIC) must outlive the source; `kind` names the source
  // in messages ("replay", "sim").
  PlaybackSource(const sensors::Rig& rig, std::string kind, const PlaybackPacing& pacing,
                 ReplayClock* clock);

  // What is played, for messages (a folder, a bag, a simulated session).
  virtual std::string Describe() const = 0;
  virtual void ProduceLoop() = 0;
  // Calls Finish() at the end of data unless stopped.
  virtual void PublishLoop() = 0;

  bool stopping() const { return stop_.load(std::memory_order_acquire); }
  bool paced() const { return pacing_.rate > 0.0; }
  // Sleeps until the deadline unless stopped first (false then).
  bool SleepUntil(core::TimeNs deadline_ns) const;
  // The stamp of the item at source time t_ns due at deadline_ns.
  core::TimeNs Stamp(core::TimeNs deadline_ns, core::TimeNs t_ns) const {
    return pacing_.restamp_to_host ? deadline_ns : t_ns;
  }
  // Counts the publication just made against its deadline; true if it was late. Takes mutex_.
  bool RecordLateness(core::TimeNs deadline_ns);

  // Sink calls, from the publisher only; they take mutex_ for the counters. DeliverImu counts
  // the IMU stream's frame; DeliverImage sends one camera image (counting is the caller's).
  void DeliverImu(const sensors::ImuSample& sample, core::TimeNs stamp_ns);
  void DeliverImage(size_t camera, uint64_t sequence, const cv::Mat& gray, core::TimeNs stamp_ns);
  // Tells the sink about health changes since the last call; mutex_ must not be held.
  void NotifyHealthChanges();
  void SetAllHealth(StreamHealth health);
  void Finish();

  // The schedule's maps of a stamp to source time and back (take mutex_); nullopt before the
  // first publication.
  std::optional<core::TimeNs> SourceTimeNs(core::TimeNs stamp_ns) const;
  std::optional<core::TimeNs> StampNs(core::TimeNs source_ns) const;

  ReplayClock* clock_;
  mutable std::mutex mutex_;  // guards the members below and the derived source's shared state
  mutable std::condition_variable changed_;
  PlaybackSchedule schedule_;
  std::vector<StreamStatus> streams_;  // cameras, then the IMU
  DeliveryTiming delivery_;

 private:
  std::string kind_;
  PlaybackPacing pacing_;
  MonotonicReplayClock monotonic_;
  SensorSink* sink_ = nullptr;
  std::thread produce_thread_;
  std::thread publish_thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  bool started_ = false;
  std::vector<StreamHealth> notified_health_;  // as last told to the sink
  double lateness_sum_ns_ = 0.0;
};

}  // namespace longmap::drivers::replay

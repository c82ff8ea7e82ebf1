#pragma once

// A recorded session (ReplayData: an ASL folder or a ROS1 bag) as a live SensorSource. Every
// camera frame and every IMU sample is delivered once (once per loop, see Loops), merged into one
// stream in recording-time order (ties: IMU before cameras, cameras by index, so a frame's IMU
// samples are already there).
//
// Pacing. rate R > 0: the item recorded at t is published at the host deadline
//     deadline(t) = host0 + (t - t0) / R
// where (t0, host0) are the first item's recording time and the host time at which it was
// published. Deadlines are absolute (clock_nanosleep TIMER_ABSTIME through ReplayClock), so a
// late wake-up never delays the items after it, and a slow sink makes items late without
// shifting the schedule (ReplayTiming says by how much). rate 0: no sleeping at all; the sink's
// own speed paces the replay (each sink call returns before the next item goes out).
//
// Stamps. With restamp_to_host, each item carries the host CLOCK_MONOTONIC time it is published
// at, taken from the schedule rather than read after the wake-up, so the recording's relative
// timing survives exactly: stamp = deadline(t) for R > 0, host0 + (t - t0) for R = 0 (the
// recording shifted onto the host clock). Otherwise items keep their recording times.
// RecordingTimeNs() maps a stamp back (ground-truth scoring needs the recording's clock).
//
// Loops. With loops = N > 1 the recording plays N times back to back, as one longer recording
// whose time keeps increasing: loop k's items carry their recorded time + k * P, where the loop
// period P is the IMU's span plus one frame period of camera 0 (the rig's rate_hz; without a
// camera, one mean IMU interval), so the seam comes at the recording's frame cadence. Frame
// sequence numbers keep increasing too. The motion jumps at each seam (an
// estimator resets there, as after a tracking loss). RecordingTimeNs() maps to this looped
// timeline: only the first loop lies on the recording's ground truth. A recording with fewer than
// two IMU samples has no period and plays once.
//
// Threads: a prefetch thread loads images ahead (at most prefetch_frames per camera, so memory is
// bounded and disk reads do not jitter delivery), and a publisher thread merges, sleeps and calls
// the sink, for every stream: sink calls are never concurrent. A frame that fails to load is
// skipped, counted as a drop and an error of its camera, and named in last_error.

#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "drivers/replay/playback_source.h"
#include "drivers/replay/replay_data.h"

namespace longmap::drivers::replay {

struct ReplayOptions {
  // Speed factor: 1 = as recorded, 20 = twenty times faster; 0 = as fast as the sink takes it.
  double rate = 1.0;
  // Stamps on the host clock (see above), else the recording's own times.
  bool restamp_to_host = true;
  int prefetch_frames = 4;  // images loaded ahead, per camera (>= 1)
  int loops = 1;            // times the recording is played, back to back (>= 1; see above)
  // Longest single sleep (ns): Stop() is noticed within this.
  core::TimeNs max_sleep_slice_ns = 20 * core::kNsPerMillisecond;
  // A paced item published later than this behind its deadline counts as late (ns).
  core::TimeNs late_threshold_ns = 5 * core::kNsPerMillisecond;

  core::Status Validate() const;
};

// Delivery timing of a paced replay (rate > 0), measured on the ReplayClock.
struct ReplayTiming : DeliveryTiming {
  uint64_t prefetch_stalls = 0;  // the publisher had to wait for an image still loading
};

class ReplaySource final : public PlaybackSource {
 public:
  // `clock` (not owned, may be null for CLOCK_MONOTONIC) must outlive the source. Fails on invalid
  // options (the message names the field and its value); `data` must not be null.
  static core::Expected<std::unique_ptr<ReplaySource>> Create(std::unique_ptr<ReplayData> data,
                                                              ReplayOptions options,
                                                              ReplayClock* clock = nullptr);
  ~ReplaySource() override;

  // The recording time of a delivered stamp and back; nullopt before the first publication.
  std::optional<core::TimeNs> RecordingTimeNs(core::TimeNs stamp_ns) const { return SourceTimeNs(stamp_ns); }
  using PlaybackSource::StampNs;
  // The time shift from one loop to the next (0 when the recording plays once).
  core::TimeNs loop_period_ns() const { return loop_period_ns_; }
  // Loops begun so far (1 while the first plays); a loop begins with its first published item.
  int loops_started() const;

  ReplayTiming timing() const;
  const ReplayData& data() const { return *data_; }
  const ReplayOptions& options() const { return options_; }

 private:
  ReplaySource(std::unique_ptr<ReplayData> data, ReplayOptions options, ReplayClock* clock);

  struct Loaded {
    size_t index = 0;
    core::Expected<ReplayImage> image = core::NotFound("not loaded");
  };
  enum class Pick { kNone, kImu, kCamera, kWait };

  std::string Describe() const override { return data_->Describe(); }
  void ProduceLoop() override;  // the prefetcher
  void PublishLoop() override;
  // Under mutex_: drops unusable heads, then chooses the earliest item.
  Pick ChooseNext(size_t* camera);
  void Deliver(size_t camera, size_t index, core::TimeNs t_ns, const cv::Mat& gray,
               core::TimeNs stamp_ns);
  // Item counts and times over all loops: index i is item i % n of loop i / n.
  size_t LoopedFrames(size_t camera) const { return loops_ * data_->num_frames(camera); }
  size_t LoopedImu() const { return loops_ * data_->imu().size(); }
  sensors::ImuSample LoopedImuSample(size_t index) const;
  core::TimeNs LoopShift(size_t index, size_t per_loop) const {
    return static_cast<core::TimeNs>(index / per_loop) * loop_period_ns_;
  }

  std::unique_ptr<ReplayData> data_;
  ReplayOptions options_;
  size_t loops_ = 1;  // options_.loops, or 1 without a loop period
  core::TimeNs loop_period_ns_ = 0;

  // Guarded by mutex_. Frame and IMU indices count over all loops (see LoopedFrames).
  std::vector<std::deque<Loaded>> loaded_;  // per camera, in index order
  std::vector<size_t> next_load_;           // per camera
  std::vector<size_t> next_deliver_;        // per camera
  std::vector<core::TimeNs> last_t_ns_;     // per camera, (looped) time of the last delivery
  size_t next_imu_ = 0;
  int loops_started_ = 0;
  uint64_t prefetch_stalls_ = 0;
};

}  // namespace longmap::drivers::replay

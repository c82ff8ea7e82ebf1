#pragma once

// The simulator as a live SensorSource, for running longmapd or `longmap record` with no
// hardware: it plays one simulated session (SimFrames: session k of `longmap sim city`), rendering
// its frames on a thread while it delivers them, with the IMU samples, in one stream in session
// time order (ties: IMU before cameras, cameras by index, so a frame's IMU samples are already
// there when it arrives).
//
// Pacing, as ReplaySource (drivers/replay/replay_source.h): rate R > 0 publishes the item of
// session time t at the absolute host deadline
//     deadline(t) = host0 + (t - t0) / R
// on a ReplayClock (tests: a fake one), anchored when the first frame is rendered, so building
// the city and the shadows is not counted against the schedule. Rate 0: no deadlines, every frame
// is waited for and delivered, at the speed of the renderer or of the sink, whichever is slower.
//
// A camera, not a recording. Rendering a 752x480 stereo pair takes longer than the 50 ms between
// frames here, so at rate R a render thread works ahead into a bounded queue and the publisher
// never waits for it: a frame that is not rendered by its deadline is dropped like a camera drops
// one (counted per camera as drops and sequence gaps, health degraded until the next delivered
// frame), and the IMU, which costs nothing to produce, stays on its schedule. The render thread
// skips a frame whose deadline has passed, and (predict_render_time) one it cannot finish in time
// by the median of its recent render times, so a renderer slower than real time delivers every
// n-th frame on time instead of every frame late. Delivered frames keep their frame index as
// `sequence`, so the gaps are visible downstream.
//
// Stamps. With restamp_to_host, every item carries its host time from the schedule: deadline(t)
// at rate R, host0 + (t - t0) at rate 0. SessionTimeNs() maps a stamp back to the session's clock
// (the clock of its ground truth), StampNs() the other way.
//
// Threads: the render thread (SimFrames::Render, in order) and the publisher, which makes every
// sink call, so sink calls are never concurrent. Stop() returns once the frame being rendered is
// finished (one stereo render of the default rig: 0.1-0.5 s here, depending on the load).

#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "drivers/replay/playback_source.h"
#include "drivers/sim/sim_frames.h"

namespace longmap::drivers::sim {

struct SimSourceOptions {
  // Speed factor: 1 = real time, 0.5 = half speed; 0 = as fast as renderer and sink allow.
  double rate = 1.0;
  // Stamps on the host clock (see above), else the session's own times.
  bool restamp_to_host = true;
  int render_ahead_frames = 4;  // rendered frames queued ahead of their deadline (>= 1)
  // Rate > 0: the render thread skips a frame it cannot render by its deadline, judged by the
  // median of its last 5 render times (else only frames whose deadline has passed).
  bool predict_render_time = true;
  // Longest single sleep (ns): Stop() is noticed within this.
  core::TimeNs max_sleep_slice_ns = 20 * core::kNsPerMillisecond;
  // A paced item published later than this behind its deadline counts as late (ns).
  core::TimeNs late_threshold_ns = 5 * core::kNsPerMillisecond;

  core::Status Validate() const;
};

// Delivery and rendering figures of a run.
struct SimTiming : replay::DeliveryTiming {
  uint64_t imu_late = 0;  // late IMU samples (only a sink slower than the IMU makes any)
  uint64_t frames_rendered = 0;      // frames the renderer finished (delivered or too late)
  uint64_t frames_not_ready = 0;     // frames not rendered by their deadline: dropped
  uint64_t frames_not_rendered = 0;  // of those, skipped by the renderer without rendering
  double mean_render_ms = 0.0;       // real time per rendered frame, all cameras
};

class SimSource final : public replay::PlaybackSource {
 public:
  // `clock` (not owned, null: CLOCK_MONOTONIC) must outlive the source. Fails on invalid options
  // (the message names the field and its value); `frames` must not be null.
  static core::Expected<std::unique_ptr<SimSource>> Create(std::unique_ptr<SimFrames> frames,
                                                           SimSourceOptions options,
                                                           replay::ReplayClock* clock = nullptr);
  ~SimSource() override;

  // The session time of a delivered stamp and back; nullopt before the first publication.
  std::optional<core::TimeNs> SessionTimeNs(core::TimeNs stamp_ns) const { return SourceTimeNs(stamp_ns); }
  using PlaybackSource::StampNs;

  SimTiming timing() const;
  const SimFrames& frames() const { return *frames_; }
  const SimSourceOptions& options() const { return options_; }

 private:
  SimSource(std::unique_ptr<SimFrames> frames, SimSourceOptions options,
            replay::ReplayClock* clock);

  struct Rendered {
    size_t index = 0;
    std::vector<cv::Mat> images;  // one per camera
  };

  std::string Describe() const override { return frames_->Describe(); }
  void ProduceLoop() override;  // the renderer
  void PublishLoop() override;
  // Under mutex_: true if the renderer should not start frame `index` (passed or hopeless).
  bool ShouldSkip(size_t index) const;
  void DeliverFrame(const Rendered& rendered, core::TimeNs stamp_ns);
  // Under mutex_: frame `index` missed its deadline.
  void DropFrame(size_t index);

  std::unique_ptr<SimFrames> frames_;
  SimSourceOptions options_;

  // Guarded by mutex_.
  std::deque<Rendered> rendered_;  // in index order, at most render_ahead_frames
  bool render_done_ = false;
  size_t next_frame_ = 0;  // the next frame the publisher is due to deliver or drop
  std::vector<core::TimeNs> recent_render_ns_;  // on clock_, the last few, for the prediction
  double render_real_s_sum_ = 0.0;
  bool last_frame_dropped_ = false;
  SimTiming timing_;  // its DeliveryTiming part lives in the base's delivery_
};

}  // namespace longmap::drivers::sim

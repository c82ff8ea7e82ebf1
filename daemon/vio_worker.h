#pragma once

// The VIO thread: takes each synchronized frame (after the IMU published before it), runs the VIO
// engine (vio::Odometry, configured by the `vio:` section of the daemon's config), and publishes
// the odometry of every frame and, at the localization rate, the tracked features of a frame for
// the localization thread. Frames lost to the bounded queue are counted from sequence gaps.

#include <atomic>
#include <memory>
#include <optional>

#include "iceoryx_posh/popo/publisher.hpp"
#include "iceoryx_posh/popo/subscriber.hpp"
#include "iceoryx_posh/popo/wait_set.hpp"

#include "daemon/daemon_options.h"
#include "daemon/pipeline_stats.h"
#include "daemon/sequence_tracker.h"
#include "daemon/topics.h"
#include "shared/vio/odometry.h"

namespace longmap::daemon {

class VioWorker {
 public:
  // block: the frames and IMU queues block the sensor instead of dropping (replay rate 0).
  static core::Expected<std::unique_ptr<VioWorker>> Create(const DaemonOptions& options,
                                                           const sensors::Rig& rig, bool block,
                                                           PipelineStats* stats);

  // The thread body; returns when stop is set (after draining nothing further).
  void Run(const std::atomic<bool>& stop);
  // Test hook: after this many frames the thread stops taking frames (a stuck pipeline).
  void StallAfterFrames(uint64_t frames) { stall_after_frames_ = frames; }
  bool Matched() const;
  // Nothing waiting in the frame queue.
  bool Idle() const { return !frames_.hasData(); }

 private:
  VioWorker(const DaemonOptions& options, bool block, PipelineStats* stats,
            std::unique_ptr<vio::Odometry> odometry);
  void DrainImu();
  void ProcessFrame(const FrameMsg& frame, int64_t taken_ns);
  void PublishKeyframe(const FrameMsg& frame, const vio::OdometryResult& result);

  DaemonOptions options_;
  PipelineStats* stats_;
  std::unique_ptr<vio::Odometry> engine_;
  iox::popo::Subscriber<FrameMsg> frames_;
  iox::popo::Subscriber<ImuBatchMsg> imu_;
  iox::popo::Publisher<OdometryMsg> odometry_;
  iox::popo::Publisher<KeyframeFeaturesMsg> keyframes_;
  iox::popo::WaitSet<> waitset_;
  SequenceTracker frame_sequences_;
  SequenceTracker imu_sequences_;
  uint64_t odometry_sequence_ = 0;
  uint64_t keyframe_sequence_ = 0;
  std::optional<int64_t> last_keyframe_t_ns_;
  uint64_t stall_after_frames_ = 0;  // 0: never
};

}  // namespace longmap::daemon

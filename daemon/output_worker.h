#pragma once

// The output thread: for every VIO odometry message, the map pose T_G_I = T_G_M * T_M_I goes out
// on DDS (frame "map"; frame "odom" with the VIO pose until the first localization), the
// odometry on the odom topic, and a status a few times a second. Localization results update
// T_G_M through TGmFusion (gated), whenever they come: the pose stream never waits for them.
// The systemd watchdog is fed from this loop, only while the pipeline makes progress. With a
// PoseRecorder (--record-poses) each published pose is also handed to it (a copy into its ring;
// the recorder's thread writes it): the worker itself keeps no poses.

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "iceoryx_posh/popo/subscriber.hpp"
#include "iceoryx_posh/popo/wait_set.hpp"

#include "daemon/daemon_options.h"
#include "daemon/notifier.h"
#include "daemon/pipeline_stats.h"
#include "daemon/pose_recorder.h"
#include "daemon/sequence_tracker.h"
#include "daemon/t_g_m_fusion.h"
#include "daemon/topics.h"
#include "ros_dds/dds_io.h"

namespace longmap::daemon {

class OutputWorker {
 public:
  // `recorder` (not owned, may be null) must outlive Run.
  static core::Expected<std::unique_ptr<OutputWorker>> Create(const DaemonOptions& options,
                                                              PipelineStats* stats,
                                                              Notifier* notifier,
                                                              PoseRecorder* recorder);

  void Run(const std::atomic<bool>& stop);
  bool Matched() const;
  // Everything VIO published has been handled.
  bool Idle() const { return !odometry_.hasData() && !localization_.hasData(); }

  FusionCounters fusion_counters() const;
  // Forget T_G_M (after a map reload into another frame G); thread-safe.
  void RequestFusionReset() { reset_fusion_.store(true, std::memory_order_release); }

 private:
  OutputWorker(const DaemonOptions& options, PipelineStats* stats, Notifier* notifier,
               PoseRecorder* recorder);
  void HandleLocalization(const LocalizationMsg& msg);
  void HandleOdometry(const OdometryMsg& msg);
  void PublishStatus(int64_t now_ns);
  void FeedWatchdog(int64_t now_ns);

  DaemonOptions options_;
  PipelineStats* stats_;
  Notifier* notifier_;
  PoseRecorder* recorder_;
  iox::popo::Subscriber<OdometryMsg> odometry_;
  iox::popo::Subscriber<LocalizationMsg> localization_;
  iox::popo::WaitSet<> waitset_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer> pose_writer_;
  std::unique_ptr<dds::Writer> odom_writer_;
  std::unique_ptr<dds::Writer> status_writer_;
  TGmFusion fusion_;
  mutable std::mutex fusion_mutex_;  // guards fusion_ counters for fusion_counters()
  std::atomic<bool> reset_fusion_{false};
  SequenceTracker odometry_sequences_;
  SequenceTracker localization_sequences_;
  bool ever_localized_ = false;
  int32_t last_num_inliers_ = 0;
  uint8_t last_vio_status_ = 0;
  int64_t last_status_ns_ = 0;
  int64_t last_watchdog_ns_ = 0;
};

}  // namespace longmap::daemon

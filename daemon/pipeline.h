#pragma once

// longmapd's thread graph (DESIGN.md):
//   sensor source --frames, imu--> VIO --odometry--> output --DDS--> rt/longmap/{pose,odom,status}
//                                   \--keyframe_features--> localization --localization--/
// every arrow an iceoryx topic (topics.h). The Pipeline owns the source, the three worker threads
// and the counters, starts them in dependency order (subscribers matched before the source
// publishes), stops them in reverse, and assembles the report. With record_poses it also owns the
// PoseRecorder that streams the published poses to file, stamped on the source's clock; it keeps
// no poses and no ground truth itself (scoring is `longmap eval-traj`'s, after the run).
// Iceoryx's runtime must be up (ipc.h) before Create.

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <thread>

#include "daemon/daemon_options.h"
#include "daemon/daemon_report.h"
#include "daemon/notifier.h"
#include "daemon/pipeline_stats.h"
#include "daemon/pose_recorder.h"
#include "drivers/source_config.h"
#include "shared/loc/frame_localizer.h"

namespace longmap::daemon {

class SensorPublisher;
class VioWorker;
class LocalizationWorker;
class OutputWorker;

class Pipeline {
 public:
  // Opens the source (replay dataset or source config) and builds every stage. `map`: the
  // localization map, or none to run VIO only (poses then stay in the odom frame).
  static core::Expected<std::unique_ptr<Pipeline>> Create(const DaemonOptions& options,
                                                          Notifier* notifier,
                                                          std::optional<loc::LocalizationMapHandle> map);
  ~Pipeline();

  // Starts the workers, waits (up to 5 s) until every internal topic is matched, then the source.
  core::Status Start();
  // True once the sensor published its first frame.
  bool Streaming() const { return stats_.frames_in.load() > 0; }
  // A replay that has been played and whose every frame went through the pipeline.
  bool Finished() const;
  // Swaps in a new map (validated first; on error the old one stays).
  core::Status ReloadMap(loc::LocalizationMapHandle map);
  // Counts a SIGHUP's outcome for the report (a map that failed to load never reaches ReloadMap).
  void RecordMapReload(bool accepted) {
    (accepted ? stats_.map_reloads : stats_.map_reloads_rejected).fetch_add(1);
  }
  bool has_localization() const { return localization_ != nullptr; }
  // Test hook: VIO stops taking frames after this many.
  void StallVioAfterFrames(uint64_t frames);
  // Stops the source, drains briefly, joins the workers, then finishes the pose recording (its
  // files renamed into place). Idempotent.
  void Stop();
  // After Stop.
  DaemonReport Report(const std::string& exit_reason) const;
  // After Stop: whether the pose files were written and renamed (Ok without record_poses).
  const core::Status& recording_status() const { return recording_status_; }

  const sensors::Rig& rig() const { return rig_; }
  const PipelineStats& stats() const { return stats_; }

 private:
  explicit Pipeline(const DaemonOptions& options);
  void StartWorker(std::thread* thread, const char* name, const ThreadOptions& thread_options,
                   std::function<void()> body);

  DaemonOptions options_;
  PipelineStats stats_;
  std::unique_ptr<drivers::OpenedSource> opened_;  // a source config
  std::unique_ptr<drivers::replay::ReplaySource> replay_;  // --replay
  drivers::SensorSource* source_ = nullptr;
  sensors::Rig rig_;
  bool block_ = false;
  std::unique_ptr<PoseRecorder> recorder_;  // after the source: its clock maps the stamps
  core::Status recording_status_;
  std::unique_ptr<SensorPublisher> sensor_;
  std::unique_ptr<VioWorker> vio_;
  std::unique_ptr<loc::FrameLocalizer> frame_localizer_;
  std::unique_ptr<LocalizationWorker> localization_;
  std::unique_ptr<OutputWorker> output_;
  std::atomic<bool> stop_vio_{false};
  std::atomic<bool> stop_localization_{false};
  std::atomic<bool> stop_output_{false};
  std::thread vio_thread_;
  std::thread localization_thread_;
  std::thread output_thread_;
  bool started_ = false;
  bool stopped_ = false;
  int64_t start_ns_ = 0;
  int64_t stop_ns_ = 0;
};

}  // namespace longmap::daemon

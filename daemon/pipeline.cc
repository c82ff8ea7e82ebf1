#include "daemon/pipeline.h"

#include <chrono>
#include <functional>

#include "daemon/localization_worker.h"
#include "daemon/output_worker.h"
#include "daemon/sensor_publisher.h"
#include "daemon/thread_setup.h"
#include "daemon/vio_worker.h"
#include "drivers/replay/asl_replay_data.h"
#include "shared/core/log.h"

namespace longmap::daemon {
namespace {

int64_t NowNs() { return core::MonotonicClock::Instance().NowNs(); }

// Matching through RouDi takes about one discovery interval (100 ms).
constexpr core::TimeNs kMatchTimeoutNs = 5 * core::kNsPerSecond;

}  // namespace

core::Expected<std::unique_ptr<Pipeline>> Pipeline::Create(
    const DaemonOptions& options, Notifier* notifier,
    std::optional<loc::LocalizationMapHandle> map) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<Pipeline> p(new Pipeline(options));
  if (!options.replay.empty()) {
    LONGMAP_ASSIGN_OR_RETURN(std::unique_ptr<drivers::replay::AslReplayData> data,
                             drivers::replay::AslReplayData::Open(options.replay));
    drivers::replay::ReplayOptions replay;
    replay.rate = options.replay_rate;
    replay.loops = options.replay_loops;
    replay.restamp_to_host = true;  // latency is measured on the host clock
    LONGMAP_ASSIGN_OR_RETURN(p->replay_,
                             drivers::replay::ReplaySource::Create(std::move(data), replay));
    p->source_ = p->replay_.get();
    p->rig_ = p->replay_->data().rig();
    p->block_ = options.replay_rate == 0.0;
  } else {
    LONGMAP_ASSIGN_OR_RETURN(const drivers::SourceConfig config,
                             drivers::ReadSourceConfig(options.source));
    LONGMAP_ASSIGN_OR_RETURN(p->opened_, drivers::OpenSource(config));
    p->source_ = &p->opened_->source();
    p->replay_ = nullptr;
    p->rig_ = p->opened_->rig();
    p->block_ = p->opened_->paced_by_sink();
  }
  if (p->rig_.cameras.size() > static_cast<size_t>(kMaxCameras)) {
    LONGMAP_LOG_WARN("the rig has {} cameras; longmapd uses the first {}", p->rig_.cameras.size(),
                     kMaxCameras);
    p->rig_.cameras.erase(p->rig_.cameras.begin() + kMaxCameras, p->rig_.cameras.end());
  }
  LONGMAP_LOG_INFO("source: {} ({} cameras){}",
                   p->replay_ ? p->replay_->data().Describe() : p->opened_->Describe(),
                   p->rig_.cameras.size(), p->block_ ? ", paced by the pipeline" : "");

  if (!options.record_poses.empty()) {
    // A recording or a simulated session has a clock of its own (its ground truth's); live
    // sensors have only the host's.
    SourceTimeFn source_time;
    if (p->replay_) {
      source_time = [replay = p->replay_.get()](core::TimeNs t) {
        return replay->RecordingTimeNs(t);
      };
    } else if (p->opened_->replay() != nullptr || p->opened_->sim() != nullptr) {
      source_time = [opened = p->opened_.get()](core::TimeNs t) { return opened->SourceTimeNs(t); };
    }
    LONGMAP_ASSIGN_OR_RETURN(
        p->recorder_,
        PoseRecorder::Create(options.record_poses, std::move(source_time), p->rig_.time_offset_ns));
    LONGMAP_LOG_INFO("recording poses to {} and {}", p->recorder_->path(),
                     p->recorder_->odom_path());
  }

  // Subscribers before publishers, so no sample goes out unmatched.
  LONGMAP_ASSIGN_OR_RETURN(p->output_,
                           OutputWorker::Create(options, &p->stats_, notifier, p->recorder_.get()));
  if (map && options.localization.rate_hz > 0.0) {
    LONGMAP_ASSIGN_OR_RETURN(p->frame_localizer_,
                             loc::FrameLocalizer::Create(p->rig_, options.localizer, nullptr));
    LONGMAP_ASSIGN_OR_RETURN(const uint32_t generation,
                             p->frame_localizer_->Install(std::move(*map)));
    p->stats_.map_generation.store(generation);
    p->localization_ =
        std::make_unique<LocalizationWorker>(options, p->frame_localizer_.get(), &p->stats_);
  }
  LONGMAP_ASSIGN_OR_RETURN(p->vio_, VioWorker::Create(options, p->rig_, p->block_, &p->stats_));
  LONGMAP_ASSIGN_OR_RETURN(p->sensor_,
                           SensorPublisher::Create(options, p->rig_, p->block_, &p->stats_));
  return p;
}

Pipeline::Pipeline(const DaemonOptions& options) : options_(options) {}

Pipeline::~Pipeline() { Stop(); }

void Pipeline::StartWorker(std::thread* thread, const char* name,
                           const ThreadOptions& thread_options, std::function<void()> body) {
  *thread = std::thread([name, thread_options, body = std::move(body)] {
    ApplyThreadOptions(name, thread_options);
    body();
  });
}

core::Status Pipeline::Start() {
  LONGMAP_CHECK(!started_, "Pipeline::Start twice");
  started_ = true;
  start_ns_ = NowNs();
  StartWorker(&output_thread_, "lm-output", options_.threads.output,
              [this] { output_->Run(stop_output_); });
  if (localization_) {
    StartWorker(&localization_thread_, "lm-localize", options_.threads.localization,
                [this] { localization_->Run(stop_localization_); });
  }
  StartWorker(&vio_thread_, "lm-vio", options_.threads.vio, [this] { vio_->Run(stop_vio_); });

  const int64_t deadline_ns = NowNs() + kMatchTimeoutNs;
  while (!(sensor_->Matched() && vio_->Matched() && output_->Matched() &&
           (!localization_ || localization_->Matched()))) {
    if (NowNs() > deadline_ns) {
      return core::FailedPrecondition(
          "the pipeline's iceoryx topics did not match within 5 s (is RouDi healthy?)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return source_->Start(sensor_.get());
}

bool Pipeline::Finished() const {
  const bool source_finished =
      replay_ ? replay_->finished() : (opened_ != nullptr && opened_->finished());
  if (!source_finished) return false;
  const uint64_t in = stats_.frames_in.load();
  const uint64_t done = stats_.frames_processed.load() + stats_.frames_dropped.load();
  return done >= in && vio_->Idle() && output_->Idle() &&
         stats_.odometry_received.load() + stats_.odometry_dropped.load() >=
             stats_.frames_processed.load();
}

core::Status Pipeline::ReloadMap(loc::LocalizationMapHandle map) {
  if (!frame_localizer_) {
    return core::FailedPrecondition(
        "longmapd was started without a localization map; restart it with --map");
  }
  LONGMAP_ASSIGN_OR_RETURN(const uint32_t generation, frame_localizer_->Install(std::move(map)));
  // The new map may live in another frame G: T_G_M starts again.
  output_->RequestFusionReset();
  LONGMAP_LOG_INFO("map reload accepted (generation {})", generation);
  return core::Status::Ok();
}

void Pipeline::StallVioAfterFrames(uint64_t frames) { vio_->StallAfterFrames(frames); }

void Pipeline::Stop() {
  if (stopped_ || !started_) return;
  stopped_ = true;
  // The source first: at rate 0 its publisher may wait for VIO, which must keep consuming.
  source_->Stop();
  stop_vio_.store(true);
  if (vio_thread_.joinable()) vio_thread_.join();
  stop_localization_.store(true);
  if (localization_thread_.joinable()) localization_thread_.join();
  // Let the output thread publish what VIO finished.
  const int64_t drain_deadline_ns = NowNs() + 200 * core::kNsPerMillisecond;
  while (!output_->Idle() && NowNs() < drain_deadline_ns) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stop_output_.store(true);
  if (output_thread_.joinable()) output_thread_.join();
  stop_ns_ = NowNs();
  if (recorder_) {
    recording_status_ = recorder_->Finish();
    if (recording_status_.ok()) {
      LONGMAP_LOG_INFO("poses recorded to {} and {}", recorder_->path(), recorder_->odom_path());
    } else {
      LONGMAP_LOG_ERROR("{}", recording_status_.ToString());
    }
  }
}

DaemonReport Pipeline::Report(const std::string& exit_reason) const {
  DaemonReport r;
  r.frames_in = stats_.frames_in.load();
  r.frames_processed = stats_.frames_processed.load();
  // Whatever the sensor bundled and VIO never finished was lost (queue overflow, no chunk, or
  // still queued at a SIGTERM).
  r.frames_dropped = r.frames_in > r.frames_processed ? r.frames_in - r.frames_processed : 0;
  r.imu_batches_dropped = stats_.imu_batches_dropped.load();
  r.odometry_dropped = stats_.odometry_dropped.load();
  r.keyframes_skipped = stats_.keyframes_skipped.load();
  r.localization_results_dropped = stats_.localization_results_dropped.load();
  r.sync_unmatched_frames = stats_.sync_unmatched.load();
  r.poses_published = stats_.poses_published.load();
  r.poses_localized = stats_.poses_localized.load();
  r.poses_after_first_localization = stats_.poses_after_first_localization.load();
  r.vio_tracking_frames = stats_.vio_tracking_frames.load();
  r.vio_mean_tracked_landmarks = r.vio_tracking_frames == 0
                                     ? 0.0
                                     : static_cast<double>(stats_.vio_tracked_landmarks.load()) /
                                           static_cast<double>(r.vio_tracking_frames);
  r.vio_max_tracked_landmarks = stats_.vio_max_tracked_landmarks.load();
  r.vio_resets = stats_.vio_resets.load();
  r.localization_queries = stats_.localization_queries.load();
  r.localization_successes = stats_.localization_successes.load();
  r.map_reloads = stats_.map_reloads.load();
  r.map_reloads_rejected = stats_.map_reloads_rejected.load();
  r.fusion = output_->fusion_counters();
  r.latency = stats_.end_to_end.Summary();
  r.driver_to_vio = stats_.driver_to_vio.Summary();
  r.vio = stats_.vio.Summary();
  r.output = stats_.output.Summary();
  r.localization_query = stats_.localization_query.Summary();
  r.duration_s = core::NsToSeconds((stop_ns_ > 0 ? stop_ns_ : NowNs()) - start_ns_);
  r.exit_reason = exit_reason;
  if (replay_) {
    r.replay_rate = replay_->options().rate;
    const drivers::replay::ReplayTiming timing = replay_->timing();
    r.replay_late_items = timing.late;
    r.replay_max_lateness_ms = core::NsToMilliseconds(timing.max_lateness_ns);
    r.replay_loops = replay_->loops_started();
  } else {
    r.replay_rate = -1.0;
  }
  if (recorder_) {
    const PoseRecorderCounters counters = recorder_->counters();
    PoseRecordSummary record;
    record.path = recorder_->path();
    record.odom_path = recorder_->odom_path();
    record.map_poses = counters.map_poses;
    record.odom_poses = counters.odom_poses;
    record.dropped = counters.dropped;
    record.unmapped = counters.unmapped;
    record.error = recording_status_.ok() ? "" : recording_status_.ToString();
    r.pose_record = record;
  }
  return r;
}

}  // namespace longmap::daemon

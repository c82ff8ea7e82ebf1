#include "daemon/output_worker.h"

#include "daemon/ipc.h"
#include "daemon/odom_covariance.h"
#include "shared/core/log.h"

namespace longmap::daemon {
namespace {

int64_t NowNs() { return core::MonotonicClock::Instance().NowNs(); }

core::SE3 PoseFrom(const double* q, const double* p) {
  return core::SE3(Eigen::Quaterniond(q[3], q[0], q[1], q[2]), Eigen::Vector3d(p[0], p[1], p[2]));
}

}  // namespace

core::Expected<std::unique_ptr<OutputWorker>> OutputWorker::Create(const DaemonOptions& options,
                                                                   PipelineStats* stats,
                                                                   Notifier* notifier,
                                                                   PoseRecorder* recorder) {
  std::unique_ptr<OutputWorker> w(new OutputWorker(options, stats, notifier, recorder));
  LONGMAP_ASSIGN_OR_RETURN(w->participant_, dds::Participant::Create(options.dds.domain));
  const int depth = options.dds.history_depth;
  LONGMAP_ASSIGN_OR_RETURN(w->pose_writer_,
                           dds::Writer::Create(w->participant_.get(), dds::TopicType::kPoseStamped,
                                               options.topics.pose, depth));
  LONGMAP_ASSIGN_OR_RETURN(w->odom_writer_,
                           dds::Writer::Create(w->participant_.get(), dds::TopicType::kOdometry,
                                               options.topics.odom, depth));
  LONGMAP_ASSIGN_OR_RETURN(w->status_writer_,
                           dds::Writer::Create(w->participant_.get(), dds::TopicType::kStatus,
                                               options.topics.status, depth));
  return w;
}

OutputWorker::OutputWorker(const DaemonOptions& options, PipelineStats* stats, Notifier* notifier,
                           PoseRecorder* recorder)
    : options_(options),
      stats_(stats),
      notifier_(notifier),
      recorder_(recorder),
      odometry_(Service(options.topics.iceoryx_service, kOdometryInstance),
                MakeSubscriberOptions(options.queues.odometry, false)),
      localization_(Service(options.topics.iceoryx_service, kLocalizationInstance),
                    MakeSubscriberOptions(options.queues.localization, false)),
      fusion_(options.fusion) {
  auto attach_failed = [](auto) {
    LONGMAP_CHECK(false, "cannot attach a subscriber to the output waitset");
  };
  waitset_.attachState(odometry_, iox::popo::SubscriberState::HAS_DATA).or_else(attach_failed);
  waitset_.attachState(localization_, iox::popo::SubscriberState::HAS_DATA).or_else(attach_failed);
  stats_->last_odometry_ns.store(NowNs(), std::memory_order_relaxed);
}

bool OutputWorker::Matched() const {
  return odometry_.getSubscriptionState() == iox::SubscribeState::SUBSCRIBED;
}

FusionCounters OutputWorker::fusion_counters() const {
  std::lock_guard<std::mutex> lock(fusion_mutex_);
  return fusion_.counters();
}

void OutputWorker::Run(const std::atomic<bool>& stop) {
  // Wake often enough for the watchdog and the status, whatever the data rate.
  const int64_t wd_ns = notifier_->watchdog_period_ns();
  const int64_t wait_ms =
      wd_ns > 0 ? std::clamp<int64_t>(wd_ns / 4 / core::kNsPerMillisecond, 1, 50) : 50;
  const auto timeout = iox::units::Duration::fromMilliseconds(static_cast<uint64_t>(wait_ms));
  while (!stop.load(std::memory_order_acquire)) {
    bool any = false;
    while (true) {  // results first: the poses below use the freshest T_G_M
      auto taken = localization_.take();
      if (taken.has_error()) break;
      HandleLocalization(*taken.value());
      any = true;
    }
    while (true) {
      auto taken = odometry_.take();
      if (taken.has_error()) break;
      HandleOdometry(*taken.value());
      any = true;
    }
    const int64_t now_ns = NowNs();
    FeedWatchdog(now_ns);
    if (now_ns - last_status_ns_ >= core::SecondsToNs(1.0 / options_.dds.status_rate_hz)) {
      PublishStatus(now_ns);
    }
    if (!any) waitset_.timedWait(timeout);
  }
}

void OutputWorker::HandleLocalization(const LocalizationMsg& msg) {
  stats_->localization_results_dropped.fetch_add(localization_sequences_.Observe(msg.sequence),
                                                 std::memory_order_relaxed);
  last_num_inliers_ = msg.num_inliers;
  if (!msg.has_T_G_I) return;
  LocalizationMeasurement m;
  m.t_ns = msg.t_ns;
  m.T_G_I = PoseFrom(msg.q_G_I, msg.p_G_I);
  m.T_M_I = PoseFrom(msg.q_M_I, msg.p_M_I);
  for (int i = 0; i < 36; ++i) m.covariance_I(i / 6, i % 6) = msg.covariance_I[i];
  m.num_inliers = msg.num_inliers;
  std::lock_guard<std::mutex> lock(fusion_mutex_);
  if (reset_fusion_.exchange(false, std::memory_order_acq_rel)) fusion_.Reset();
  const FusionDecision decision = fusion_.Add(m);
  if (decision == FusionDecision::kBootstrapped) {
    LONGMAP_LOG_INFO("localized: T_G_M from {} results ({} inliers)", fusion_.counters().results,
                     msg.num_inliers);
  } else if (IsRejection(decision)) {
    LONGMAP_LOG_DEBUG("localization result rejected: {}", FusionDecisionName(decision));
  }
}

void OutputWorker::HandleOdometry(const OdometryMsg& msg) {
  const int64_t received_ns = NowNs();
  stats_->odometry_dropped.fetch_add(odometry_sequences_.Observe(msg.sequence),
                                     std::memory_order_relaxed);
  stats_->odometry_received.fetch_add(1, std::memory_order_relaxed);
  stats_->last_odometry_ns.store(received_ns, std::memory_order_relaxed);
  stats_->frames_in_at_last_odometry.store(stats_->frames_in.load(std::memory_order_relaxed),
                                           std::memory_order_relaxed);
  last_vio_status_ = msg.status;
  if (msg.status != static_cast<uint8_t>(OdometryStatus::kTracking)) return;

  const core::SE3 T_M_I = PoseFrom(msg.q_M_I, msg.p_M_I);
  bool localized = false;
  core::SE3 T_G_I;
  {
    std::lock_guard<std::mutex> lock(fusion_mutex_);
    localized = fusion_.State(msg.t_ns) == LocalizationState::kLocalized;
    ever_localized_ = ever_localized_ || fusion_.has_estimate();
    // After a reset (map reload) the last T_G_M holds until the new map bootstraps one.
    if (ever_localized_) T_G_I = fusion_.T_G_M() * T_M_I;
  }
  dds::PoseStampedData pose;
  pose.stamp_ns = msg.t_ns;
  pose.frame_id = ever_localized_ ? options_.topics.map_frame : options_.topics.odom_frame;
  pose.pose = ever_localized_ ? T_G_I : T_M_I;
  const core::Status written = pose_writer_->Write(pose);
  const int64_t written_ns = NowNs();
  if (!written.ok()) {
    LONGMAP_LOG_WARN("{}", written.ToString());
  } else {
    stats_->poses_published.fetch_add(1, std::memory_order_relaxed);
    if (ever_localized_) {
      stats_->poses_after_first_localization.fetch_add(1, std::memory_order_relaxed);
      if (localized) stats_->poses_localized.fetch_add(1, std::memory_order_relaxed);
    }
    stats_->end_to_end.Add(core::NsToMilliseconds(written_ns - msg.frame_published_ns));
    stats_->output.Add(core::NsToMilliseconds(written_ns - msg.vio_done_ns));
  }

  // Odometry after the pose: the pose is the latency-critical one.
  dds::OdometryData odom;
  odom.stamp_ns = msg.t_ns;
  odom.frame_id = options_.topics.odom_frame;
  odom.child_frame_id = options_.topics.body_frame;
  odom.pose = T_M_I;
  // The twist is in the body frame: v_I = R_M_I^T v_M. The covariances are the estimator's in
  // ROS's convention (odom_covariance.h: pose in odom, linear twist in the body, angular rate
  // not provided: -1); without one (VIO's compute_covariance off, or a window without full-rank
  // information) both stay 0, "unknown" by ROS convention.
  const Eigen::Vector3d v_M(msg.v_M[0], msg.v_M[1], msg.v_M[2]);
  odom.linear_mps = T_M_I.q().conjugate() * v_M;
  if (msg.has_covariance) {
    const RosOdometryCovariance covariance =
        ToRosOdometryCovariance(UnpackCovariance(msg.covariance), T_M_I, v_M);
    odom.pose_covariance = covariance.pose;
    odom.twist_covariance = covariance.twist;
  }
  const core::Status odom_written = odom_writer_->Write(odom);
  if (!odom_written.ok()) LONGMAP_LOG_WARN("{}", odom_written.ToString());

  // Recorded last: both DDS writes are the latency-critical part.
  if (recorder_ != nullptr) {
    if (ever_localized_ && written.ok()) recorder_->Record(PoseFrame::kMap, msg.t_ns, T_G_I);
    recorder_->Record(PoseFrame::kOdom, msg.t_ns, T_M_I);
  }
}

void OutputWorker::PublishStatus(int64_t now_ns) {
  last_status_ns_ = now_ns;
  dds::StatusData s;
  s.stamp_ns = now_ns;
  s.frame_id = options_.topics.map_frame;
  {
    std::lock_guard<std::mutex> lock(fusion_mutex_);
    const LocalizationState state = fusion_.State(now_ns);
    s.localization_state = static_cast<uint8_t>(state);
    s.localization_state_name = LocalizationStateName(state);
    s.t_g_m_age_s = fusion_.has_estimate() ? fusion_.AgeS(now_ns) : -1.0;
    s.T_G_M = fusion_.T_G_M();
    s.localization_accepted = fusion_.counters().accepted + fusion_.counters().bootstraps;
    s.localization_rejected = fusion_.counters().rejected_inliers +
                              fusion_.counters().rejected_tilt + fusion_.counters().rejected_jump +
                              fusion_.counters().rejected_gate;
  }
  s.vio_status = last_vio_status_;
  s.last_num_inliers = last_num_inliers_;
  s.map_generation = stats_->map_generation.load(std::memory_order_relaxed);
  s.frames_in = stats_->frames_in.load(std::memory_order_relaxed);
  s.frames_processed = stats_->frames_processed.load(std::memory_order_relaxed);
  s.frames_dropped = stats_->frames_dropped.load(std::memory_order_relaxed);
  s.poses_published = stats_->poses_published.load(std::memory_order_relaxed);
  s.localization_queries = stats_->localization_queries.load(std::memory_order_relaxed);
  const LatencySummary latency = stats_->end_to_end.Summary();
  s.latency_p50_ms = latency.p50_ms;
  s.latency_p99_ms = latency.p99_ms;
  s.latency_max_ms = latency.max_ms;
  s.vio_p50_ms = stats_->vio.Summary().p50_ms;
  s.localization_p50_ms = stats_->localization_query.Summary().p50_ms;
  const core::Status written = status_writer_->Write(s);
  if (!written.ok()) LONGMAP_LOG_WARN("{}", written.ToString());
  notifier_->Status(std::string(s.localization_state_name) + ", " + std::to_string(s.frames_in) +
                    " frames in, " + std::to_string(s.frames_dropped) + " dropped, " +
                    std::to_string(s.poses_published) + " poses");
}

void OutputWorker::FeedWatchdog(int64_t now_ns) {
  const int64_t period_ns = notifier_->watchdog_period_ns();
  if (period_ns <= 0 || now_ns - last_watchdog_ns_ < period_ns / 2) return;
  // Stuck: frames came in since the last odometry, and that was longer ago than the timeout.
  const bool frames_waiting = stats_->frames_in.load(std::memory_order_relaxed) >
                              stats_->frames_in_at_last_odometry.load(std::memory_order_relaxed);
  const bool stalled =
      frames_waiting && now_ns - stats_->last_odometry_ns.load(std::memory_order_relaxed) >
                            core::SecondsToNs(options_.watchdog.stall_timeout_s);
  if (stalled) return;  // systemd restarts us after WatchdogSec
  notifier_->Watchdog();
  last_watchdog_ns_ = now_ns;
}

}  // namespace longmap::daemon

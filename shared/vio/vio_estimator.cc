#include "shared/vio/vio_estimator.h"

#include <cmath>
#include <string>
#include <utility>

namespace longmap::vio {
namespace {

// VioResult::covariance: the [dp, dphi, dv] block of the 15-dim state covariance.
std::optional<Matrix9d> PoseVelocityCovariance(const std::optional<Matrix15d>& P) {
  if (!P) return std::nullopt;
  return Matrix9d(P->topLeftCorner<9, 9>());
}

}  // namespace

core::Status HealthCheckOptions::Validate() const {
  const auto bad = [](const std::string& field, double value, const std::string& expected) {
    return core::InvalidArgument("HealthCheckOptions: field '" + field + "': expected " + expected +
                                 ", got " + std::to_string(value));
  };
  if (min_tracked_landmarks < 0) return bad("min_tracked_landmarks", min_tracked_landmarks, ">= 0");
  if (max_weak_frames < 1) return bad("max_weak_frames", max_weak_frames, ">= 1");
  for (const auto& [name, v] : {std::pair{"max_speed_mps", max_speed_mps},
                                {"max_gyro_bias_radps", max_gyro_bias_radps},
                                {"max_accel_bias_mps2", max_accel_bias_mps2},
                                {"max_imu_chi2", max_imu_chi2}}) {
    if (!(v > 0.0)) return bad(name, v, "> 0");
  }
  if (max_bad_imu_frames < 1) return bad("max_bad_imu_frames", max_bad_imu_frames, ">= 1");
  return core::Status::Ok();
}

core::Status VioEstimatorOptions::Validate() const {
  const auto bad = [](const std::string& field, double value, const std::string& expected) {
    return core::InvalidArgument("VioEstimatorOptions: field '" + field + "': expected " +
                                 expected + ", got " + std::to_string(value));
  };
  if (max_keyframes < 2) return bad("max_keyframes", max_keyframes, ">= 2");
  if (!(default_sigma_px > 0.0)) return bad("default_sigma_px", default_sigma_px, "> 0");
  LONGMAP_RETURN_IF_ERROR(keyframes.Validate());
  LONGMAP_RETURN_IF_ERROR(optimizer.Validate());
  LONGMAP_RETURN_IF_ERROR(landmarks.Validate());
  return health.Validate().WithContext("VioEstimatorOptions.health");
}

core::Status ValidateEstimatorOptions(const VioEstimatorOptions& options,
                                      const InitializerOptions& init) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_RETURN_IF_ERROR(init.Validate());
  if (init.dynamic_start.frames > options.max_keyframes) {
    return core::InvalidArgument(
        "InitializerOptions.dynamic_start: field 'frames': expected <= the estimator's "
        "max_keyframes (" +
        std::to_string(options.max_keyframes) + "), got " +
        std::to_string(init.dynamic_start.frames));
  }
  return core::Status::Ok();
}

core::Expected<VioEstimator> VioEstimator::Create(const sensors::Rig& rig,
                                                  const VioEstimatorOptions& options,
                                                  const InitializerOptions& init,
                                                  const core::Clock* clock) {
  LONGMAP_RETURN_IF_ERROR(rig.Validate());
  LONGMAP_RETURN_IF_ERROR(ValidateEstimatorOptions(options, init));
  LONGMAP_ASSIGN_OR_RETURN(Initializer initializer,
                           Initializer::Create(rig, init, options.landmarks));
  return VioEstimator(rig, options, std::move(initializer),
                      clock != nullptr ? clock : &core::MonotonicClock::Instance());
}

VioEstimator::VioEstimator(const sensors::Rig& rig, const VioEstimatorOptions& options,
                           Initializer initializer, const core::Clock* clock)
    : rig_(rig),
      options_(options),
      clock_(clock),
      window_(std::make_unique<WindowState>()),
      optimizer_(rig, options.optimizer),
      covariance_(rig, options.optimizer),
      initializer_(std::move(initializer)) {
  window_->g_M = GravityM();
}

core::Status VioEstimator::AddImu(const sensors::ImuSample& sample) { return imu_.Add(sample); }

void VioEstimator::PruneImu() {
  imu_.DropBefore(tracking_ && !window_->frames.empty()
                      ? window_->frames.back()->t_ns
                      : initializer_.ImuNeededFrom(last_frame_t_ns_, last_good_));
}

core::Expected<VioResult> VioEstimator::AddFrame(const FrameObservations& frame) {
  const core::TimeNs start_ns = clock_->NowNs();
  if (frame.cameras.size() != rig_.cameras.size()) {
    return core::InvalidArgument("AddFrame: t_ns=" + std::to_string(frame.t_ns) + ": " +
                                 std::to_string(frame.cameras.size()) +
                                 " cameras of observations for a rig of " +
                                 std::to_string(rig_.cameras.size()));
  }
  if (last_frame_t_ns_ != 0 && frame.t_ns <= last_frame_t_ns_) {
    return core::InvalidArgument("AddFrame: t_ns=" + std::to_string(frame.t_ns) +
                                 " is not after the previous frame's " +
                                 std::to_string(last_frame_t_ns_));
  }
  PendingFrame pending{next_frame_id_, frame.t_ns, ObservationSet(frame.cameras.size())};
  for (size_t c = 0; c < frame.cameras.size(); ++c) {
    for (const FeatureObservation& o : frame.cameras[c]) {
      if (o.track_id == 0 || !o.uv_px.allFinite() || !std::isfinite(o.sigma_px)) {
        return core::InvalidArgument("AddFrame: t_ns=" + std::to_string(frame.t_ns) + " camera " +
                                     std::to_string(c) + ": observation of track " +
                                     std::to_string(o.track_id) +
                                     " needs a track id != 0, a finite pixel and a finite sigma");
      }
      const double sigma = o.sigma_px > 0.0 ? o.sigma_px : options_.default_sigma_px;
      pending.observations[c][o.track_id] = Observation{o.uv_px, sigma};
    }
  }
  ++next_frame_id_;
  last_frame_t_ns_ = frame.t_ns;

  VioResult result = tracking_ ? Track(std::move(pending)) : Initialize(std::move(pending));
  result.num_resets = num_resets_;
  PruneImu();
  result.timing.total_ms = core::NsToMilliseconds(clock_->NowNs() - start_ns);
  return result;
}

VioResult VioEstimator::Initialize(PendingFrame frame) {
  VioResult result;
  result.t_ns = frame.t_ns;
  if (!initializer_.TryStart(std::move(frame), imu_, last_good_, &optimizer_, window_.get())) {
    return result;
  }
  tracking_ = true;
  weak_frames_ = 0;
  bad_imu_frames_ = 0;
  WindowFrame& newest = *window_->frames.back();
  const int tracked = optimizer_.NumTrackedLandmarks(window_.get(), newest);
  result = MakeResult(newest, tracked);
  if (options_.compute_covariance) {
    const core::TimeNs covariance_start = clock_->NowNs();
    result.covariance = PoseVelocityCovariance(covariance_.OnKeyframe(window_.get()));
    result.timing.covariance_ms = core::NsToMilliseconds(clock_->NowNs() - covariance_start);
  }
  last_good_ = TrackedState{newest.t_ns, newest.State()};
  return result;
}

VioResult VioEstimator::MakeResult(const WindowFrame& frame, int num_tracked) const {
  VioResult r;
  r.t_ns = frame.t_ns;
  r.status = VioStatus::kTracking;
  r.state = frame.State();
  r.is_keyframe = frame.is_keyframe;
  r.num_tracked_landmarks = num_tracked;
  int n = 0;
  for (const auto& [id, l] : window_->landmarks) n += l.initialized ? 1 : 0;
  r.num_landmarks = n;
  r.num_keyframes = window_->NumKeyframes();
  return r;
}

FailureReason VioEstimator::CheckHealth(const WindowFrame& frame, const SolveSummary& summary,
                                        int num_tracked) {
  if (!summary.usable) return FailureReason::kSolverFailure;
  const HealthCheckOptions& o = options_.health;
  const NavState s = frame.State();
  // Written as !(x <= limit) so that a NaN (a diverged solve) fails them too.
  if (!s.T_M_I.t().allFinite() || !s.T_M_I.q().coeffs().allFinite() ||
      !(s.v_M.norm() <= o.max_speed_mps) || !(s.gyro_bias.norm() <= o.max_gyro_bias_radps) ||
      !(s.accel_bias.norm() <= o.max_accel_bias_mps2)) {
    return FailureReason::kImplausibleState;
  }
  weak_frames_ = num_tracked < o.min_tracked_landmarks ? weak_frames_ + 1 : 0;
  if (weak_frames_ > o.max_weak_frames) return FailureReason::kTooFewFeatures;
  const double chi2 = optimizer_.NewestImuChi2(window_.get());
  bad_imu_frames_ = chi2 > o.max_imu_chi2 ? bad_imu_frames_ + 1 : 0;
  if (bad_imu_frames_ >= o.max_bad_imu_frames) return FailureReason::kInconsistentImu;
  return FailureReason::kNone;
}

VioResult VioEstimator::Lose(core::TimeNs t_ns, FailureReason failure, double solve_ms,
                             double marginalization_ms) {
  VioResult lost;
  lost.t_ns = t_ns;
  lost.status = VioStatus::kLost;
  lost.failure = failure;
  if (last_good_) lost.state = last_good_->state;
  lost.timing.solve_ms = solve_ms;
  lost.timing.marginalization_ms = marginalization_ms;
  Reset();
  return lost;
}

void VioEstimator::Reset() {
  window_->Clear();
  initializer_.Reset();
  tracking_ = false;
  weak_frames_ = 0;
  bad_imu_frames_ = 0;
  marginalization_pending_ = false;
  covariance_pending_ = false;
  pending_marginalization_ms_ = 0.0;
  pending_covariance_ms_ = 0.0;
  covariance_.Reset();
  ++num_resets_;
}

void VioEstimator::RunPendingWork() {
  if (marginalization_pending_) {
    const core::TimeNs start_ns = clock_->NowNs();
    // Landmarks still observed move to a newer keyframe; only the rest leave with the oldest
    // (window_landmarks.h says why).
    HandOverAnchors(rig_, window_.get());
    optimizer_.MarginalizeOldest(window_.get());
    marginalization_pending_ = false;
    pending_marginalization_ms_ += core::NsToMilliseconds(clock_->NowNs() - start_ns);
  }
  // The newest keyframe's marginal (state_covariance.h).
  if (covariance_pending_) {
    const core::TimeNs start_ns = clock_->NowNs();
    covariance_.OnKeyframe(window_.get());
    covariance_pending_ = false;
    pending_covariance_ms_ += core::NsToMilliseconds(clock_->NowNs() - start_ns);
  }
}

VioResult VioEstimator::Track(PendingFrame pending) {
  // The work the last keyframe left for this frame, unless the caller ran it already.
  RunPendingWork();
  const double marginalization_ms = std::exchange(pending_marginalization_ms_, 0.0);
  const double covariance_ms = std::exchange(pending_covariance_ms_, 0.0);
  WindowFrame* last = window_->frames.back().get();
  auto frame = std::make_unique<WindowFrame>();
  frame->id = pending.id;
  frame->t_ns = pending.t_ns;
  frame->observations = std::move(pending.observations);
  const NavState from = last->State();
  frame->imu_samples = imu_.Between(last->t_ns, frame->t_ns);
  ImuPreintegration pre(from.gyro_bias, from.accel_bias, rig_.imu.noise);
  pre.IntegrateRange(frame->imu_samples, last->t_ns, frame->t_ns);
  // The window holds only preintegrations that whiten (every IMU factor is built from them): one
  // that does not (the IMU left a gap of a frame period or more since the keyframe, e.g. at a
  // looped replay's seam) leaves the frame unconstrained, so tracking is lost.
  if (!pre.SqrtInformation().ok()) {
    return Lose(frame->t_ns, FailureReason::kUnusableImu, 0.0, marginalization_ms);
  }
  frame->SetState(pre.Predict(from, GravityM()));
  frame->imu = pre;
  window_->frames.push_back(std::move(frame));
  WindowFrame* current = window_->frames.back().get();

  // Between keyframes only the newest state moves (ORB-SLAM's motion-only tracking); the whole
  // window is optimized when the frame becomes a keyframe.
  const core::TimeNs solve_start = clock_->NowNs();
  SolveSummary summary = optimizer_.Optimize(window_.get(), /*newest_only=*/true);
  double solve_ms = core::NsToMilliseconds(clock_->NowNs() - solve_start);
  int tracked = optimizer_.NumTrackedLandmarks(window_.get(), *current);

  const FailureReason failure = CheckHealth(*current, summary, tracked);
  if (failure != FailureReason::kNone) {
    return Lose(current->t_ns, failure, solve_ms, marginalization_ms);
  }

  const KeyframeDecision decision = SelectKeyframe(options_.keyframes, rig_.cameras[0].camera,
                                                   rig_.cameras[0].T_I_C, *last, *current);
  VioResult result;
  if (decision.is_keyframe) {
    current->is_keyframe = true;
    const core::TimeNs window_start = clock_->NowNs();
    summary = optimizer_.Optimize(window_.get());
    optimizer_.RemoveOutliers(window_.get());
    solve_ms += core::NsToMilliseconds(clock_->NowNs() - window_start);
    tracked = optimizer_.NumTrackedLandmarks(window_.get(), *current);
    CreateLandmarks(rig_, options_.landmarks, current, window_.get());
    TriangulatePendingLandmarks(rig_, options_.landmarks, window_.get());
    result = MakeResult(*current, tracked);
    marginalization_pending_ = window_->NumKeyframes() > options_.max_keyframes;
    covariance_pending_ = options_.compute_covariance;
  } else {
    result = MakeResult(*current, tracked);
  }
  // Until its own marginal (next frame), a keyframe gets the previous one's propagated.
  if (options_.compute_covariance) {
    result.covariance = PoseVelocityCovariance(covariance_.OnFrame(*last, *current, GravityM()));
  }
  if (!decision.is_keyframe) {
    window_->frames.pop_back();  // with its visual terms; its IMU span restarts at `last`
  }
  last_good_ = TrackedState{result.t_ns, result.state};
  result.timing.solve_ms = solve_ms;
  result.timing.marginalization_ms = marginalization_ms;
  result.timing.covariance_ms = covariance_ms;
  return result;
}

}  // namespace longmap::vio

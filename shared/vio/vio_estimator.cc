#include "shared/vio/vio_estimator.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "shared/core/so3.h"

namespace longmap::vio {
namespace {

// VioResult::covariance: the [dp, dphi, dv] block of the 15-dim state covariance.
std::optional<Matrix9d> PoseVelocityCovariance(const std::optional<Matrix15d>& P) {
  if (!P) return std::nullopt;
  return Matrix9d(P->topLeftCorner<9, 9>());
}

}  // namespace

core::Status VioOptions::Validate() const {
  const auto bad = [](const std::string& field, double value, const std::string& expected) {
    return core::InvalidArgument("VioOptions: field '" + field + "': expected " + expected +
                                 ", got " + std::to_string(value));
  };
  if (max_keyframes < 2) return bad("max_keyframes", max_keyframes, ">= 2");
  if (!(default_sigma_px > 0.0)) return bad("default_sigma_px", default_sigma_px, "> 0");
  if (!(static_window_s > 0.0)) return bad("static_window_s", static_window_s, "> 0");
  if (!(max_still_motion_px > 0.0)) return bad("max_still_motion_px", max_still_motion_px, "> 0");
  if (!(init_window_s > 0.0)) return bad("init_window_s", init_window_s, "> 0");
  if (!(mono_init_window_s > 0.0)) return bad("mono_init_window_s", mono_init_window_s, "> 0");
  if (!(min_init_accel_std_mps2 >= 0.0)) {
    return bad("min_init_accel_std_mps2", min_init_accel_std_mps2, ">= 0");
  }
  if (init_frames < 3 || init_frames > max_keyframes) {
    return bad("init_frames", init_frames, "in [3, max_keyframes]");
  }
  if (init_attempt_stride < 1) return bad("init_attempt_stride", init_attempt_stride, ">= 1");
  if (init_refinement_rounds < 1) {
    return bad("init_refinement_rounds", init_refinement_rounds, ">= 1");
  }
  for (const auto& [name, v] : {std::pair{"prior_position_sigma_m", prior_position_sigma_m},
                                {"prior_yaw_sigma_rad", prior_yaw_sigma_rad},
                                {"prior_tilt_sigma_rad", prior_tilt_sigma_rad},
                                {"prior_velocity_sigma_mps", prior_velocity_sigma_mps},
                                {"prior_velocity_sigma_mono_mps", prior_velocity_sigma_mono_mps},
                                {"prior_gyro_bias_sigma_radps", prior_gyro_bias_sigma_radps},
                                {"prior_accel_bias_sigma_mps2", prior_accel_bias_sigma_mps2},
                                {"max_speed_mps", max_speed_mps},
                                {"max_gyro_bias_radps", max_gyro_bias_radps},
                                {"max_accel_bias_mps2", max_accel_bias_mps2},
                                {"max_imu_chi2", max_imu_chi2}}) {
    if (!(v > 0.0)) return bad(name, v, "> 0");
  }
  if (min_tracked_landmarks < 0) return bad("min_tracked_landmarks", min_tracked_landmarks, ">= 0");
  if (max_weak_frames < 1) return bad("max_weak_frames", max_weak_frames, ">= 1");
  if (max_bad_imu_frames < 1) return bad("max_bad_imu_frames", max_bad_imu_frames, ">= 1");
  if (!(max_reinit_dead_reckoning_s >= 0.0)) {
    return bad("max_reinit_dead_reckoning_s", max_reinit_dead_reckoning_s, ">= 0");
  }
  LONGMAP_RETURN_IF_ERROR(keyframes.Validate());
  LONGMAP_RETURN_IF_ERROR(optimizer.Validate());
  LONGMAP_RETURN_IF_ERROR(landmarks.Validate());
  return core::Status::Ok();
}

core::Expected<VioEstimator> VioEstimator::Create(const sensors::Rig& rig,
                                                  const VioOptions& options,
                                                  const core::Clock* clock) {
  LONGMAP_RETURN_IF_ERROR(rig.Validate());
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return VioEstimator(rig, options, clock != nullptr ? clock : &core::MonotonicClock::Instance());
}

VioEstimator::VioEstimator(const sensors::Rig& rig, const VioOptions& options,
                           const core::Clock* clock)
    : rig_(rig),
      options_(options),
      clock_(clock),
      window_(std::make_unique<WindowState>()),
      optimizer_(rig, options.optimizer),
      covariance_(rig, options.optimizer) {
  options_.alignment.estimate_scale = rig_.cameras.size() < 2;
  window_->g_M = GravityM();
}

core::Status VioEstimator::AddImu(const sensors::ImuSample& sample) {
  if (!sample.accel_mps2.allFinite() || !sample.gyro_radps.allFinite()) {
    return core::InvalidArgument("AddImu: non-finite sample at t_ns=" +
                                 std::to_string(sample.t_ns));
  }
  if (!imu_.empty() && sample.t_ns <= imu_.back().t_ns) {
    return core::InvalidArgument("AddImu: t_ns=" + std::to_string(sample.t_ns) +
                                 " is not after the previous sample's " +
                                 std::to_string(imu_.back().t_ns));
  }
  imu_.push_back(sample);
  return core::Status::Ok();
}

std::vector<sensors::ImuSample> VioEstimator::SamplesBetween(core::TimeNs t0,
                                                             core::TimeNs t1) const {
  // The sample in force at t0 (the last one at or before it), then every one inside (t0, t1).
  std::vector<sensors::ImuSample> out;
  auto it =
      std::upper_bound(imu_.begin(), imu_.end(), t0,
                       [](core::TimeNs t, const sensors::ImuSample& s) { return t < s.t_ns; });
  if (it != imu_.begin()) --it;
  for (; it != imu_.end() && it->t_ns < t1; ++it) out.push_back(*it);
  return out;
}

ImuPreintegration VioEstimator::Preintegrate(core::TimeNs t0, core::TimeNs t1,
                                             const NavState& from) const {
  ImuPreintegration pre(from.gyro_bias, from.accel_bias, rig_.imu.noise);
  pre.IntegrateRange(SamplesBetween(t0, t1), t0, t1);
  return pre;
}

void VioEstimator::PruneImu() {
  core::TimeNs keep_from =
      last_frame_t_ns_ - core::SecondsToNs(std::max(options_.static_window_s, InitWindowS()) + 0.1);
  if (tracking_ && !window_->frames.empty()) keep_from = window_->frames.back()->t_ns;
  if (!tracking_ && !init_frames_.empty())
    keep_from = std::min(keep_from, init_frames_.front().t_ns);
  // The gap since tracking was lost, for ContinuityTransform.
  if (!tracking_ && last_good_ &&
      last_frame_t_ns_ - last_good_t_ns_ <=
          core::SecondsToNs(options_.max_reinit_dead_reckoning_s)) {
    keep_from = std::min(keep_from, last_good_t_ns_);
  }
  while (imu_.size() > 1 && imu_[1].t_ns <= keep_from) imu_.pop_front();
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

core::SE3 VioEstimator::ContinuityTransform(core::TimeNs t_ns) const {
  if (!last_good_) return core::SE3();
  // Where the last good state went meanwhile, by the IMU alone: over a few seconds its drift
  // (bias and tilt errors, ~0.5 a_err t^2) is far below the distance travelled.
  NavState s = *last_good_;
  const bool covered = !imu_.empty() && imu_.front().t_ns <= last_good_t_ns_;
  if (covered && t_ns > last_good_t_ns_ &&
      t_ns - last_good_t_ns_ <= core::SecondsToNs(options_.max_reinit_dead_reckoning_s)) {
    s = Preintegrate(last_good_t_ns_, t_ns, *last_good_).Predict(*last_good_, GravityM());
  }
  if (!s.T_M_I.t().allFinite()) s = *last_good_;
  const double yaw = core::YawOf(s.T_M_I.R());
  return core::SE3(Eigen::Matrix3d(core::RotationZ(yaw)), s.T_M_I.t());
}

std::unique_ptr<LinearPrior> VioEstimator::MakeInitialPrior(WindowFrame* frame) const {
  // Rotation errors are right-perturbations dphi; in M they are R dphi, whose z component is yaw
  // and x, y the tilt: sqrt information diag(1/tilt, 1/tilt, 1/yaw) R.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(15, 15);
  const Eigen::Matrix3d R = frame->State().T_M_I.R();
  J.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity() / options_.prior_position_sigma_m;
  J.block<3, 3>(3, 3) =
      Eigen::Vector3d(1.0 / options_.prior_tilt_sigma_rad, 1.0 / options_.prior_tilt_sigma_rad,
                      1.0 / options_.prior_yaw_sigma_rad)
          .asDiagonal() *
      R;
  const double velocity_sigma = rig_.cameras.size() < 2 ? options_.prior_velocity_sigma_mono_mps
                                                        : options_.prior_velocity_sigma_mps;
  J.block<3, 3>(6, 6) = Eigen::Matrix3d::Identity() / velocity_sigma;
  J.block<3, 3>(9, 9) = Eigen::Matrix3d::Identity() / options_.prior_gyro_bias_sigma_radps;
  J.block<3, 3>(12, 12) = Eigen::Matrix3d::Identity() / options_.prior_accel_bias_sigma_mps2;
  return std::make_unique<LinearPrior>(
      std::vector<StateBlock>{frame->PoseStateBlock(), frame->SpeedBiasStateBlock()}, J,
      Eigen::VectorXd::Zero(15));
}

VioResult VioEstimator::Initialize(PendingFrame frame) {
  VioResult result;
  result.t_ns = frame.t_ns;
  init_frames_.push_back(std::move(frame));
  const core::TimeNs span_ns = core::SecondsToNs(InitWindowS());
  while (init_frames_.size() > 1 && init_frames_.back().t_ns - init_frames_[1].t_ns >= span_ns) {
    init_frames_.pop_front();
  }
  bool ok = TryStaticInit(init_frames_.back());
  if (!ok && ++frames_since_init_attempt_ >= options_.init_attempt_stride &&
      init_frames_.back().t_ns - init_frames_.front().t_ns >= span_ns * 9 / 10) {
    frames_since_init_attempt_ = 0;
    ok = TryDynamicInit();
  }
  if (!ok) return result;
  tracking_ = true;
  init_frames_.clear();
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
  last_good_ = newest.State();
  last_good_t_ns_ = newest.t_ns;
  return result;
}

bool VioEstimator::TryStaticInit(const PendingFrame& frame) {
  const core::TimeNs t0 = frame.t_ns - core::SecondsToNs(options_.static_window_s);
  if (imu_.empty() || imu_.front().t_ns > t0) return false;
  std::vector<sensors::ImuSample> samples;
  for (const auto& s : imu_) {
    if (s.t_ns >= t0 && s.t_ns <= frame.t_ns) samples.push_back(s);
  }
  const StaticInitResult still =
      InitializeStatic(samples, rig_.imu.gravity_mps2, options_.static_init);
  if (!still.still) return false;
  // A constant velocity looks still to the IMU: the image must agree (OpenVINS' disparity check).
  const PendingFrame* first = nullptr;
  for (const PendingFrame& f : init_frames_) {
    if (f.t_ns >= t0) {
      first = &f;
      break;
    }
  }
  if (first == nullptr || first == &frame) return false;
  std::vector<double> motion_px;
  for (const auto& [track, obs] : frame.observations[0]) {
    const auto it = first->observations[0].find(track);
    if (it != first->observations[0].end())
      motion_px.push_back((obs.uv_px - it->second.uv_px).norm());
  }
  // Without features the image cannot confirm stillness (a blackout at constant velocity).
  if (motion_px.size() < static_cast<size_t>(options_.min_tracked_landmarks)) return false;
  std::nth_element(motion_px.begin(), motion_px.begin() + motion_px.size() / 2, motion_px.end());
  if (motion_px[motion_px.size() / 2] > options_.max_still_motion_px) return false;
  const core::SE3 T = ContinuityTransform(frame.t_ns);
  auto kf = std::make_unique<WindowFrame>();
  kf->id = frame.id;
  kf->t_ns = frame.t_ns;
  kf->is_keyframe = true;
  kf->observations = frame.observations;
  NavState s;
  s.T_M_I = core::SE3(T.q() * still.q_M_I, T.t());
  s.gyro_bias = still.gyro_bias;
  kf->SetState(s);
  window_->Clear();
  window_->frames.push_back(std::move(kf));
  WindowFrame* f = window_->frames.back().get();
  window_->prior = MakeInitialPrior(f);
  CreateLandmarks(rig_, options_.landmarks, f, window_.get());
  return true;
}

bool VioEstimator::TryDynamicInit() {
  // Evenly spaced frames of the buffer, first and last included.
  const int n_buf = static_cast<int>(init_frames_.size());
  const int n = std::min(options_.init_frames, n_buf);
  if (n < 3) return false;
  std::vector<const PendingFrame*> chosen;
  for (int k = 0; k < n; ++k) chosen.push_back(&init_frames_[k * (n_buf - 1) / (n - 1)]);
  // Excitation: without acceleration the alignment cannot tell speed from scale or tilt. The
  // spread of the specific-force vectors (body frame, so rotation counts too; VINS-Mono's test).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> accels;
  for (const auto& s : imu_) {
    if (s.t_ns < chosen.front()->t_ns || s.t_ns > chosen.back()->t_ns) continue;
    accels.push_back(s.accel_mps2);
    mean += s.accel_mps2;
  }
  if (accels.size() < 2) return false;
  mean /= static_cast<double>(accels.size());
  double var = 0.0;
  for (const auto& a : accels) var += (a - mean).squaredNorm();
  if (!options_.alignment.estimate_scale) {
    // Stereo knows its scale; velocity and gravity need no excitation beyond the IMU's own.
  } else if (std::sqrt(var / accels.size()) < options_.min_init_accel_std_mps2) {
    return false;
  }
  // Gyro rotations and preintegrations about the best bias guess there is.
  NavState guess;
  if (last_good_) guess.gyro_bias = last_good_->gyro_bias;
  if (last_good_) guess.accel_bias = last_good_->accel_bias;
  std::vector<ImuPreintegration> pre;
  std::vector<Eigen::Quaterniond> q_V_I = {Eigen::Quaterniond::Identity()};
  std::vector<ObservationSet> observations = {chosen[0]->observations};
  for (int k = 1; k < n; ++k) {
    pre.push_back(Preintegrate(chosen[k - 1]->t_ns, chosen[k]->t_ns, guess));
    q_V_I.push_back((q_V_I.back() * pre.back().delta_q()).normalized());
    observations.push_back(chosen[k]->observations);
  }
  const BootstrapResult visual = BootstrapVisual(rig_, observations, q_V_I, options_.bootstrap);
  if (!visual.ok) return false;
  const AlignmentResult aligned = AlignVisualInertial(visual.T_V_C, rig_.cameras[0].T_I_C, pre,
                                                      rig_.imu.gravity_mps2, options_.alignment);
  if (!aligned.ok) return false;

  const core::SE3 T = ContinuityTransform(chosen[0]->t_ns);
  window_->Clear();
  for (int k = 0; k < n; ++k) {
    auto f = std::make_unique<WindowFrame>();
    f->id = chosen[k]->id;
    f->t_ns = chosen[k]->t_ns;
    f->is_keyframe = true;
    f->observations = chosen[k]->observations;
    NavState s = aligned.states_M[k];
    s.T_M_I = T * s.T_M_I;
    s.v_M = T.q() * s.v_M;
    f->SetState(s);
    if (k > 0) {
      const NavState from = window_->frames.back()->State();
      f->imu_samples = SamplesBetween(chosen[k - 1]->t_ns, chosen[k]->t_ns);
      ImuPreintegration p(from.gyro_bias, from.accel_bias, rig_.imu.noise);
      p.IntegrateRange(f->imu_samples, chosen[k - 1]->t_ns, chosen[k]->t_ns);
      f->imu = p;
    }
    window_->frames.push_back(std::move(f));
  }
  window_->prior = MakeInitialPrior(window_->frames.front().get());
  for (auto& f : window_->frames) CreateLandmarks(rig_, options_.landmarks, f.get(), window_.get());
  TriangulatePendingLandmarks(rig_, options_.landmarks, window_.get());
  // The alignment's scale is only as good as the visual positions' second differences; the
  // joint visual-inertial problem over the same frames refines it (and for mono it must).
  SolveSummary summary;
  for (int round = 0; round < options_.init_refinement_rounds; ++round) {
    summary = optimizer_.Optimize(window_.get());
    optimizer_.RemoveOutliers(window_.get());
    TriangulatePendingLandmarks(rig_, options_.landmarks, window_.get());
  }
  if (!summary.usable) {
    window_->Clear();
    return false;
  }
  return true;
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
  const NavState s = frame.State();
  if (!s.T_M_I.t().allFinite() || !s.v_M.allFinite() || s.v_M.norm() > options_.max_speed_mps ||
      s.gyro_bias.norm() > options_.max_gyro_bias_radps ||
      s.accel_bias.norm() > options_.max_accel_bias_mps2) {
    return FailureReason::kImplausibleState;
  }
  weak_frames_ = num_tracked < options_.min_tracked_landmarks ? weak_frames_ + 1 : 0;
  if (weak_frames_ > options_.max_weak_frames) return FailureReason::kTooFewFeatures;
  const double chi2 = optimizer_.NewestImuChi2(window_.get());
  bad_imu_frames_ = chi2 > options_.max_imu_chi2 ? bad_imu_frames_ + 1 : 0;
  if (bad_imu_frames_ >= options_.max_bad_imu_frames) return FailureReason::kInconsistentImu;
  return FailureReason::kNone;
}

void VioEstimator::Reset() {
  window_->Clear();
  init_frames_.clear();
  tracking_ = false;
  frames_since_init_attempt_ = 0;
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
  frame->imu_samples = SamplesBetween(last->t_ns, frame->t_ns);
  ImuPreintegration pre(from.gyro_bias, from.accel_bias, rig_.imu.noise);
  pre.IntegrateRange(frame->imu_samples, last->t_ns, frame->t_ns);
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
    VioResult lost;
    lost.t_ns = current->t_ns;
    lost.status = VioStatus::kLost;
    lost.failure = failure;
    if (last_good_) lost.state = *last_good_;
    lost.timing.solve_ms = solve_ms;
    lost.timing.marginalization_ms = marginalization_ms;
    Reset();
    return lost;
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
  last_good_ = result.state;
  last_good_t_ns_ = result.t_ns;
  result.timing.solve_ms = solve_ms;
  result.timing.marginalization_ms = marginalization_ms;
  result.timing.covariance_ms = covariance_ms;
  return result;
}

}  // namespace longmap::vio

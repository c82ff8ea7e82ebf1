#include "shared/vio/initializer.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "shared/core/so3.h"

namespace longmap::vio {
namespace {

core::Status Bad(const std::string& type, const std::string& field, double value,
                 const std::string& expected) {
  return core::InvalidArgument(type + ": field '" + field + "': expected " + expected + ", got " +
                               std::to_string(value));
}

}  // namespace

core::Status StaticStartOptions::Validate() const {
  const std::string type = "StaticStartOptions";
  if (!(window_s > 0.0)) return Bad(type, "window_s", window_s, "> 0");
  if (!(max_image_motion_px > 0.0)) {
    return Bad(type, "max_image_motion_px", max_image_motion_px, "> 0");
  }
  if (min_features < 0) return Bad(type, "min_features", min_features, ">= 0");
  return core::Status::Ok();
}

core::Status DynamicStartOptions::Validate() const {
  const std::string type = "DynamicStartOptions";
  if (!(window_s > 0.0)) return Bad(type, "window_s", window_s, "> 0");
  if (!(mono_window_s > 0.0)) return Bad(type, "mono_window_s", mono_window_s, "> 0");
  if (!(min_mono_accel_std_mps2 >= 0.0)) {
    return Bad(type, "min_mono_accel_std_mps2", min_mono_accel_std_mps2, ">= 0");
  }
  if (frames < 3) return Bad(type, "frames", frames, ">= 3");
  if (attempt_stride < 1) return Bad(type, "attempt_stride", attempt_stride, ">= 1");
  if (refinement_rounds < 1) return Bad(type, "refinement_rounds", refinement_rounds, ">= 1");
  return core::Status::Ok();
}

core::Status InitialPriorOptions::Validate() const {
  for (const auto& [name, v] : {std::pair{"position_sigma_m", position_sigma_m},
                                {"yaw_sigma_rad", yaw_sigma_rad},
                                {"tilt_sigma_rad", tilt_sigma_rad},
                                {"velocity_sigma_mps", velocity_sigma_mps},
                                {"velocity_sigma_mono_mps", velocity_sigma_mono_mps},
                                {"gyro_bias_sigma_radps", gyro_bias_sigma_radps},
                                {"accel_bias_sigma_mps2", accel_bias_sigma_mps2}}) {
    if (!(v > 0.0)) return Bad("InitialPriorOptions", name, v, "> 0");
  }
  return core::Status::Ok();
}

core::Status InitializerOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(static_start.Validate().WithContext("InitializerOptions.static_start"));
  LONGMAP_RETURN_IF_ERROR(dynamic_start.Validate().WithContext("InitializerOptions.dynamic_start"));
  LONGMAP_RETURN_IF_ERROR(prior.Validate().WithContext("InitializerOptions.prior"));
  if (!(max_dead_reckoning_s >= 0.0)) {
    return Bad("InitializerOptions", "max_dead_reckoning_s", max_dead_reckoning_s, ">= 0");
  }
  return core::Status::Ok();
}

core::Expected<Initializer> Initializer::Create(const sensors::Rig& rig,
                                                const InitializerOptions& options,
                                                const LandmarkOptions& landmarks) {
  LONGMAP_RETURN_IF_ERROR(rig.Validate());
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_RETURN_IF_ERROR(landmarks.Validate());
  return Initializer(rig, options, landmarks);
}

Initializer::Initializer(const sensors::Rig& rig, const InitializerOptions& options,
                         const LandmarkOptions& landmarks)
    : rig_(rig), options_(options), landmarks_(landmarks) {
  options_.dynamic_start.alignment.estimate_scale = rig_.cameras.size() < 2;
}

void Initializer::Reset() {
  frames_.clear();
  frames_since_attempt_ = 0;
}

core::TimeNs Initializer::ImuNeededFrom(core::TimeNs newest_t_ns,
                                        const std::optional<TrackedState>& last_good) const {
  core::TimeNs keep_from =
      newest_t_ns -
      core::SecondsToNs(std::max(options_.static_start.window_s, DynamicWindowS()) + 0.1);
  if (!frames_.empty()) keep_from = std::min(keep_from, frames_.front().t_ns);
  // The gap since tracking was lost, for ContinuityTransform.
  if (last_good &&
      newest_t_ns - last_good->t_ns <= core::SecondsToNs(options_.max_dead_reckoning_s)) {
    keep_from = std::min(keep_from, last_good->t_ns);
  }
  return keep_from;
}

bool Initializer::TryStart(PendingFrame frame, const ImuBuffer& imu,
                           const std::optional<TrackedState>& last_good, WindowOptimizer* optimizer,
                           WindowState* window) {
  frames_.push_back(std::move(frame));
  const core::TimeNs span_ns = core::SecondsToNs(DynamicWindowS());
  while (frames_.size() > 1 && frames_.back().t_ns - frames_[1].t_ns >= span_ns) {
    frames_.pop_front();
  }
  bool ok = TryStatic(frames_.back(), imu, last_good, window);
  if (!ok && ++frames_since_attempt_ >= options_.dynamic_start.attempt_stride &&
      frames_.back().t_ns - frames_.front().t_ns >= span_ns * 9 / 10) {
    frames_since_attempt_ = 0;
    ok = TryDynamic(imu, last_good, optimizer, window);
  }
  if (ok) frames_.clear();
  return ok;
}

core::SE3 Initializer::ContinuityTransform(core::TimeNs t_ns, const ImuBuffer& imu,
                                           const std::optional<TrackedState>& last_good) const {
  if (!last_good) return core::SE3();
  // Where the last good state went meanwhile, by the IMU alone: over a few seconds its drift
  // (bias and tilt errors, ~0.5 a_err t^2) is far below the distance travelled.
  NavState s = last_good->state;
  const bool covered = !imu.empty() && imu.front_t_ns() <= last_good->t_ns;
  if (covered && t_ns > last_good->t_ns &&
      t_ns - last_good->t_ns <= core::SecondsToNs(options_.max_dead_reckoning_s)) {
    s = imu.Preintegrate(last_good->t_ns, t_ns, last_good->state, rig_.imu.noise)
            .Predict(last_good->state, GravityM());
  }
  if (!s.T_M_I.t().allFinite()) s = last_good->state;
  const double yaw = core::YawOf(s.T_M_I.R());
  return core::SE3(Eigen::Matrix3d(core::RotationZ(yaw)), s.T_M_I.t());
}

std::unique_ptr<LinearPrior> Initializer::MakeInitialPrior(WindowFrame* frame) const {
  // Rotation errors are right-perturbations dphi; in M they are R dphi, whose z component is yaw
  // and x, y the tilt: sqrt information diag(1/tilt, 1/tilt, 1/yaw) R.
  const InitialPriorOptions& prior = options_.prior;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(15, 15);
  const Eigen::Matrix3d R = frame->State().T_M_I.R();
  J.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity() / prior.position_sigma_m;
  J.block<3, 3>(3, 3) = Eigen::Vector3d(1.0 / prior.tilt_sigma_rad, 1.0 / prior.tilt_sigma_rad,
                                        1.0 / prior.yaw_sigma_rad)
                            .asDiagonal() *
                        R;
  const double velocity_sigma =
      rig_.cameras.size() < 2 ? prior.velocity_sigma_mono_mps : prior.velocity_sigma_mps;
  J.block<3, 3>(6, 6) = Eigen::Matrix3d::Identity() / velocity_sigma;
  J.block<3, 3>(9, 9) = Eigen::Matrix3d::Identity() / prior.gyro_bias_sigma_radps;
  J.block<3, 3>(12, 12) = Eigen::Matrix3d::Identity() / prior.accel_bias_sigma_mps2;
  return std::make_unique<LinearPrior>(
      std::vector<StateBlock>{frame->PoseStateBlock(), frame->SpeedBiasStateBlock()}, J,
      Eigen::VectorXd::Zero(15));
}

bool Initializer::TryStatic(const PendingFrame& frame, const ImuBuffer& imu,
                            const std::optional<TrackedState>& last_good,
                            WindowState* window) const {
  const StaticStartOptions& o = options_.static_start;
  const core::TimeNs t0 = frame.t_ns - core::SecondsToNs(o.window_s);
  if (imu.empty() || imu.front_t_ns() > t0) return false;
  const StaticInitResult still =
      InitializeStatic(imu.Within(t0, frame.t_ns), rig_.imu.gravity_mps2, o.imu);
  if (!still.still) return false;
  // A constant velocity looks still to the IMU: the image must agree (OpenVINS' disparity check).
  const PendingFrame* first = nullptr;
  for (const PendingFrame& f : frames_) {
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
  if (motion_px.size() < static_cast<size_t>(o.min_features)) return false;
  std::nth_element(motion_px.begin(), motion_px.begin() + motion_px.size() / 2, motion_px.end());
  if (motion_px[motion_px.size() / 2] > o.max_image_motion_px) return false;
  const core::SE3 T = ContinuityTransform(frame.t_ns, imu, last_good);
  auto kf = std::make_unique<WindowFrame>();
  kf->id = frame.id;
  kf->t_ns = frame.t_ns;
  kf->is_keyframe = true;
  kf->observations = frame.observations;
  NavState s;
  s.T_M_I = core::SE3(T.q() * still.q_M_I, T.t());
  s.gyro_bias = still.gyro_bias;
  kf->SetState(s);
  window->Clear();
  window->frames.push_back(std::move(kf));
  WindowFrame* f = window->frames.back().get();
  window->prior = MakeInitialPrior(f);
  CreateLandmarks(rig_, landmarks_, f, window);
  return true;
}

bool Initializer::TryDynamic(const ImuBuffer& imu, const std::optional<TrackedState>& last_good,
                             WindowOptimizer* optimizer, WindowState* window) const {
  const DynamicStartOptions& o = options_.dynamic_start;
  // Evenly spaced frames of the buffer, first and last included.
  const int n_buf = static_cast<int>(frames_.size());
  const int n = std::min(o.frames, n_buf);
  if (n < 3) return false;
  std::vector<const PendingFrame*> chosen;
  for (int k = 0; k < n; ++k) chosen.push_back(&frames_[k * (n_buf - 1) / (n - 1)]);
  // Excitation: without acceleration the alignment cannot tell speed from scale or tilt. The
  // spread of the specific-force vectors (body frame, so rotation counts too; VINS-Mono's test).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> accels;
  for (const sensors::ImuSample& s : imu.Within(chosen.front()->t_ns, chosen.back()->t_ns)) {
    accels.push_back(s.accel_mps2);
    mean += s.accel_mps2;
  }
  if (accels.size() < 2) return false;
  mean /= static_cast<double>(accels.size());
  double var = 0.0;
  for (const auto& a : accels) var += (a - mean).squaredNorm();
  if (!o.alignment.estimate_scale) {
    // Stereo knows its scale; velocity and gravity need no excitation beyond the IMU's own.
  } else if (std::sqrt(var / accels.size()) < o.min_mono_accel_std_mps2) {
    return false;
  }
  // Gyro rotations and preintegrations about the best bias guess there is.
  NavState guess;
  if (last_good) guess.gyro_bias = last_good->state.gyro_bias;
  if (last_good) guess.accel_bias = last_good->state.accel_bias;
  std::vector<ImuPreintegration> pre;
  std::vector<Eigen::Quaterniond> q_V_I = {Eigen::Quaterniond::Identity()};
  std::vector<ObservationSet> observations = {chosen[0]->observations};
  for (int k = 1; k < n; ++k) {
    pre.push_back(imu.Preintegrate(chosen[k - 1]->t_ns, chosen[k]->t_ns, guess, rig_.imu.noise));
    q_V_I.push_back((q_V_I.back() * pre.back().delta_q()).normalized());
    observations.push_back(chosen[k]->observations);
  }
  const BootstrapResult visual = BootstrapVisual(rig_, observations, q_V_I, o.bootstrap);
  if (!visual.ok) return false;
  const AlignmentResult aligned = AlignVisualInertial(visual.T_V_C, rig_.cameras[0].T_I_C, pre,
                                                      rig_.imu.gravity_mps2, o.alignment);
  if (!aligned.ok) return false;

  const core::SE3 T = ContinuityTransform(chosen[0]->t_ns, imu, last_good);
  window->Clear();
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
      const NavState from = window->frames.back()->State();
      f->imu_samples = imu.Between(chosen[k - 1]->t_ns, chosen[k]->t_ns);
      ImuPreintegration p(from.gyro_bias, from.accel_bias, rig_.imu.noise);
      p.IntegrateRange(f->imu_samples, chosen[k - 1]->t_ns, chosen[k]->t_ns);
      // An IMU gap between two of the frames: no start from them (the window holds only
      // preintegrations that whiten, vio_estimator.h).
      if (!p.SqrtInformation().ok()) {
        window->Clear();
        return false;
      }
      f->imu = p;
    }
    window->frames.push_back(std::move(f));
  }
  window->prior = MakeInitialPrior(window->frames.front().get());
  for (auto& f : window->frames) CreateLandmarks(rig_, landmarks_, f.get(), window);
  TriangulatePendingLandmarks(rig_, landmarks_, window);
  // The alignment's scale is only as good as the visual positions' second differences; the
  // joint visual-inertial problem over the same frames refines it (and for mono it must).
  SolveSummary summary;
  for (int round = 0; round < o.refinement_rounds; ++round) {
    summary = optimizer->Optimize(window);
    optimizer->RemoveOutliers(window);
    TriangulatePendingLandmarks(rig_, landmarks_, window);
  }
  if (!summary.usable) {
    window->Clear();
    return false;
  }
  return true;
}

}  // namespace longmap::vio

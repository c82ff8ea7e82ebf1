#include "shared/vio/visual_bootstrap.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "shared/core/so3.h"

namespace longmap::vio {
namespace {

bool LandmarkPoint(const sensors::Rig& rig, WindowState& state, const Landmark& l,
                   Eigen::Vector3d* X_V) {
  const WindowFrame* anchor = state.FindFrame(l.anchor_frame_id);
  if (anchor == nullptr || !l.initialized) return false;
  *X_V = anchor->State().T_M_I *
         (rig.cameras[l.anchor_camera].T_I_C * (l.bearing_Ca / l.inverse_distance));
  return true;
}

// The position of `frame` (rotation known) from the initialized landmarks it observes:
// Hat(b) R_C_I R_V_I^T p = Hat(b) R_C_I (R_V_I^T X - t_I_C), least squares, then once more
// without the views more than 1 deg off.
bool SolvePosition(const sensors::Rig& rig, WindowState& state, int min_points,
                   WindowFrame* frame) {
  const Eigen::Matrix3d Rt_V_I = frame->State().T_M_I.R().transpose();
  struct Row {
    Eigen::Matrix3d M;
    Eigen::Vector3d y;
    Eigen::Vector3d X_I_minus;  // R_V_I^T X, for the error check
    Eigen::Vector3d b;
    int c;
  };
  std::vector<Row> rows;
  for (size_t c = 0; c < frame->observations.size(); ++c) {
    const Eigen::Matrix3d R_C_I = rig.cameras[c].T_I_C.R().transpose();
    for (const auto& [track, obs] : frame->observations[c]) {
      const auto it = state.landmarks.find(track);
      if (it == state.landmarks.end()) continue;
      Eigen::Vector3d X, b;
      if (!LandmarkPoint(rig, state, it->second, &X)) continue;
      if (!rig.cameras[c].camera.Unproject(obs.uv_px, &b)) continue;
      const Eigen::Matrix3d Hb = core::Hat(b);
      rows.push_back({Hb * R_C_I * Rt_V_I, Hb * R_C_I * (Rt_V_I * X - rig.cameras[c].T_I_C.t()),
                      Rt_V_I * X, b, static_cast<int>(c)});
    }
  }
  std::vector<uint8_t> use(rows.size(), 1);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Aty = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t k = 0; k < rows.size(); ++k) {
      if (!use[k]) continue;
      AtA += rows[k].M.transpose() * rows[k].M;
      Aty += rows[k].M.transpose() * rows[k].y;
      ++n;
    }
    if (n < min_points) return false;
    p = AtA.ldlt().solve(Aty);
    for (size_t k = 0; k < rows.size(); ++k) {
      const Eigen::Matrix3d R_C_I = rig.cameras[rows[k].c].T_I_C.R().transpose();
      const Eigen::Vector3d p_C =
          R_C_I * (rows[k].X_I_minus - Rt_V_I * p - rig.cameras[rows[k].c].T_I_C.t());
      const double cos_err = p_C.normalized().dot(rows[k].b);
      use[k] = cos_err > std::cos(M_PI / 180.0) ? 1 : 0;
    }
  }
  if (!p.allFinite()) return false;
  frame->pose.head<3>() = p;
  return true;
}

std::unique_ptr<WindowFrame> MakeFrame(int64_t id, const ObservationSet& obs,
                                       const Eigen::Quaterniond& q_V_I) {
  auto f = std::make_unique<WindowFrame>();
  f->id = id;
  f->is_keyframe = true;
  f->observations = obs;
  NavState s;
  s.T_M_I = core::SE3(q_V_I, Eigen::Vector3d::Zero());
  f->SetState(s);
  return f;
}

// Mono: the first-to-last translation direction with known rotation, scaled to 1, with the
// sign that puts most points in front. False without enough parallax or points.
bool InitialMonoBaseline(const sensors::Rig& rig, const BootstrapOptions& options,
                         const WindowFrame& first, WindowFrame* last) {
  const core::SE3& T_I_C = rig.cameras[0].T_I_C;
  const core::SE3 T_V_C0 = first.State().T_M_I * T_I_C;
  const Eigen::Quaterniond q_V_C1 = last->State().T_M_I.q() * T_I_C.q();
  const Eigen::Matrix3d R_C1_C0 = (q_V_C1.conjugate() * T_V_C0.q()).toRotationMatrix();
  std::vector<Eigen::Vector3d> f0s, f1s;
  std::vector<double> parallax_px;
  for (const auto& [track, obs0] : first.observations[0]) {
    const auto it = last->observations[0].find(track);
    if (it == last->observations[0].end()) continue;
    Eigen::Vector3d f0, f1;
    if (!rig.cameras[0].camera.Unproject(obs0.uv_px, &f0) ||
        !rig.cameras[0].camera.Unproject(it->second.uv_px, &f1)) {
      continue;
    }
    f0s.push_back(R_C1_C0 * f0);
    f1s.push_back(f1);
    parallax_px.push_back(std::acos(std::clamp(f0s.back().dot(f1), -1.0, 1.0)) *
                          rig.cameras[0].camera.MeanFocalLength());
  }
  if (static_cast<int>(f0s.size()) < options.min_points) return false;
  std::nth_element(parallax_px.begin(), parallax_px.begin() + parallax_px.size() / 2,
                   parallax_px.end());
  if (parallax_px[parallax_px.size() / 2] < options.min_parallax_px) return false;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (size_t k = 0; k < f0s.size(); ++k) {
    const Eigen::Vector3d m = f0s[k].cross(f1s[k]);
    M += m * m.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
  Eigen::Vector3d t = eig.eigenvectors().col(0);  // t_C1_C0, up to sign
  // Depth d0 of each point along R f0 in C1: d0 (R f0) + t = d1 f1; its sign votes.
  int in_front = 0;
  for (size_t k = 0; k < f0s.size(); ++k) {
    const Eigen::Vector3d a = f1s[k].cross(f0s[k]);
    const double d0 = -a.dot(f1s[k].cross(t)) / a.squaredNorm();
    in_front += d0 > 0.0 ? 1 : -1;
  }
  if (in_front < 0) t = -t;
  // T_V_C1 = T_V_C0 * T_C0_C1, T_C0_C1 = (R^T, -R^T t); then the body T_V_I1 = T_V_C1 T_C_I.
  const core::SE3 T_C0_C1(Eigen::Matrix3d(R_C1_C0.transpose()), -(R_C1_C0.transpose() * t));
  NavState s = last->State();
  s.T_M_I = T_V_C0 * T_C0_C1 * T_I_C.Inverse();
  last->SetState(s);
  return true;
}

// The reconstruction proper; T_I_C0 (nullptr: identity) converts its body poses to camera 0's.
BootstrapResult BootstrapCameraFrame(const sensors::Rig& rig,
                                     const std::vector<ObservationSet>& observations,
                                     const std::vector<Eigen::Quaterniond>& q_V_I,
                                     const BootstrapOptions& options, const core::SE3* T_I_C0);

}  // namespace

BootstrapResult BootstrapVisual(const sensors::Rig& rig,
                                const std::vector<ObservationSet>& observations,
                                const std::vector<Eigen::Quaterniond>& q_V_I,
                                const BootstrapOptions& options) {
  BootstrapResult result;
  const int N = static_cast<int>(observations.size());
  if (N < 3 || q_V_I.size() != observations.size()) return result;
  const bool stereo = rig.cameras.size() >= 2;
  if (!stereo) {
    // Mono has no metric scale, so the metric lever arm t_I_C must not enter its reconstruction:
    // it is solved for the camera itself (a rig whose body is camera 0), rotations conjugated.
    sensors::Rig camera_rig = rig;
    camera_rig.cameras[0].T_I_C = core::SE3();
    const Eigen::Quaterniond q_I_C = rig.cameras[0].T_I_C.q();
    std::vector<Eigen::Quaterniond> q_V_C;
    for (const auto& q : q_V_I) q_V_C.push_back((q_I_C.conjugate() * q * q_I_C).normalized());
    return BootstrapCameraFrame(camera_rig, observations, q_V_C, options, nullptr);
  }
  return BootstrapCameraFrame(rig, observations, q_V_I, options, &rig.cameras[0].T_I_C);
}

namespace {

BootstrapResult BootstrapCameraFrame(const sensors::Rig& rig,
                                     const std::vector<ObservationSet>& observations,
                                     const std::vector<Eigen::Quaterniond>& q_V_I,
                                     const BootstrapOptions& options, const core::SE3* T_I_C0) {
  BootstrapResult result;
  const int N = static_cast<int>(observations.size());
  const bool stereo = rig.cameras.size() >= 2;
  WindowState state;
  if (stereo) {
    state.frames.push_back(MakeFrame(0, observations[0], q_V_I[0]));
    CreateLandmarks(rig, options.landmarks, state.frames.back().get(), &state);
    for (int k = 1; k < N; ++k) {
      auto frame = MakeFrame(k, observations[k], q_V_I[k]);
      if (!SolvePosition(rig, state, options.min_points, frame.get())) return result;
      state.frames.push_back(std::move(frame));
      CreateLandmarks(rig, options.landmarks, state.frames.back().get(), &state);
    }
  } else {
    state.frames.push_back(MakeFrame(0, observations[0], q_V_I[0]));
    auto last = MakeFrame(N - 1, observations[N - 1], q_V_I[N - 1]);
    if (!InitialMonoBaseline(rig, options, *state.frames[0], last.get())) return result;
    state.frames.push_back(std::move(last));
    CreateLandmarks(rig, options.landmarks, state.frames[0].get(), &state);
    TriangulatePendingLandmarks(rig, options.landmarks, &state);
    for (int k = 1; k + 1 < N; ++k) {
      auto frame = MakeFrame(k, observations[k], q_V_I[k]);
      if (!SolvePosition(rig, state, options.min_points, frame.get())) return result;
      state.frames.insert(state.frames.end() - 1, std::move(frame));
    }
    TriangulatePendingLandmarks(rig, options.landmarks, &state);
  }

  // Bundle adjustment with the first pose held (the gauge; for mono the scale stays free and
  // only the damping holds it, which is all the alignment needs).
  state.prior = std::make_unique<LinearPrior>(
      std::vector<StateBlock>{state.frames[0]->PoseStateBlock()},
      Eigen::MatrixXd(1e4 * Eigen::MatrixXd::Identity(6, 6)), Eigen::VectorXd::Zero(6));
  WindowOptimizerOptions ba_options;
  ba_options.max_iterations = options.max_iterations;
  WindowOptimizer optimizer(rig, ba_options);
  SolveSummary summary = optimizer.Optimize(&state);
  optimizer.RemoveOutliers(&state);
  summary = optimizer.Optimize(&state);
  if (!summary.usable || summary.num_landmarks < options.min_points) return result;
  result.num_points = summary.num_landmarks;
  result.rms_whitened_error =
      std::sqrt(2.0 * summary.final_cost / std::max(1, summary.num_visual_terms) / 2.0);
  if (result.rms_whitened_error > options.max_rms_whitened_error) return result;
  // V is camera 0 of the first frame: T_V_Ck = T_C0_I0 T_I0_Ik T_I_C0 (with a camera-only rig,
  // T_I_C0 = identity and this is the solved pose itself).
  const core::SE3 T_I_C = T_I_C0 != nullptr ? *T_I_C0 : core::SE3();
  const core::SE3 T_V_I0 = T_I_C.Inverse() * state.frames[0]->State().T_M_I.Inverse();
  for (const auto& f : state.frames) result.T_V_C.push_back(T_V_I0 * f->State().T_M_I * T_I_C);
  result.ok = true;
  return result;
}

}  // namespace

}  // namespace longmap::vio

#include "shared/vio/window_optimizer.h"

#include <string>
#include <unordered_map>

#include <ceres/problem.h>
#include <ceres/solver.h>

#include "shared/core/check.h"
#include "shared/vio/imu_factor.h"
#include "shared/vio/reprojection_factor.h"

namespace longmap::vio {
namespace {

// Smallest inverse distance a landmark keeps after a solve (1/m): 1e6 m, a point at infinity.
constexpr double kMinInverseDistance = 1e-6;

}  // namespace

core::Status WindowOptimizerOptions::Validate() const {
  if (!(huber_px > 0.0)) {
    return core::InvalidArgument("WindowOptimizerOptions: huber_px must be > 0, got " +
                                 std::to_string(huber_px));
  }
  if (max_iterations <= 0 || max_mono_iterations <= 0 || max_newest_only_iterations <= 0) {
    return core::InvalidArgument(
        "WindowOptimizerOptions: max_iterations, max_mono_iterations and "
        "max_newest_only_iterations must be > 0, got " +
        std::to_string(max_iterations) + ", " + std::to_string(max_mono_iterations) + " and " +
        std::to_string(max_newest_only_iterations));
  }
  if (!(max_reprojection_error_px > 0.0) || !(min_distance_m > 0.0) ||
      !(max_gyro_bias_drift_radps > 0.0) || !(max_accel_bias_drift_mps2 > 0.0)) {
    return core::InvalidArgument(
        "WindowOptimizerOptions: max_reprojection_error_px, min_distance_m and the bias drift "
        "limits must be > 0");
  }
  return core::Status::Ok();
}

WindowOptimizer::WindowOptimizer(const sensors::Rig& rig, const WindowOptimizerOptions& options)
    : rig_(rig), options_(options) {}

const ceres::LossFunction* WindowOptimizer::LossFor(double sigma_px) {
  auto& loss = losses_[sigma_px];
  // The residual is whitened by sigma, so the threshold in its units is huber_px / sigma.
  if (!loss) loss = std::make_unique<ceres::HuberLoss>(options_.huber_px / sigma_px);
  return loss.get();
}

void WindowOptimizer::RefreshPreintegrations(WindowState* state) const {
  for (size_t k = 1; k < state->frames.size(); ++k) {
    WindowFrame& from = *state->frames[k - 1];
    WindowFrame& to = *state->frames[k];
    if (!to.imu.has_value()) continue;
    const NavState s = from.State();
    const double dbg = (s.gyro_bias - to.imu->linearization_gyro_bias()).norm();
    const double dba = (s.accel_bias - to.imu->linearization_accel_bias()).norm();
    if (dbg <= options_.max_gyro_bias_drift_radps && dba <= options_.max_accel_bias_drift_mps2) {
      continue;
    }
    ImuPreintegration pre(s.gyro_bias, s.accel_bias, rig_.imu.noise);
    pre.IntegrateRange(to.imu_samples, from.t_ns, to.t_ns);
    to.imu = pre;
  }
}

WindowOptimizer::Term WindowOptimizer::ImuTerm(WindowFrame* from, WindowFrame* to) const {
  LONGMAP_CHECK(to->imu.has_value(), "IMU term without a preintegration");
  Term t;
  t.owned = std::make_unique<ImuFactor>(*to->imu, Eigen::Vector3d(0, 0, -rig_.imu.gravity_mps2));
  t.cost = t.owned.get();
  t.blocks = {from->PoseStateBlock(), from->SpeedBiasStateBlock(), to->PoseStateBlock(),
              to->SpeedBiasStateBlock()};
  return t;
}

void WindowOptimizer::AddVisualTerms(WindowState* state, Landmark* l, int64_t frame_id,
                                     std::vector<Term>* terms) {
  WindowFrame* anchor = state->FindFrame(l->anchor_frame_id);
  LONGMAP_CHECK(anchor != nullptr, "landmark anchored outside the window");
  const core::SE3 T_M_Ia = anchor->State().T_M_I;
  for (auto& f : state->frames) {
    if (f->id < l->anchor_frame_id || (frame_id >= 0 && f->id != frame_id)) continue;
    const core::SE3 T_M_It = f->State().T_M_I;
    for (size_t c = 0; c < f->observations.size(); ++c) {
      const bool same_frame = f->id == l->anchor_frame_id;
      if (same_frame && static_cast<int>(c) == l->anchor_camera) continue;
      const auto it = f->observations[c].find(l->track_id);
      if (it == f->observations[c].end()) continue;
      AnchoredObservation obs;
      obs.camera = &rig_.cameras[c].camera;
      obs.T_I_Ca = rig_.cameras[l->anchor_camera].T_I_C;
      obs.T_I_Ct = rig_.cameras[c].T_I_C;
      obs.bearing_Ca = l->bearing_Ca;
      obs.uv_px = it->second.uv_px;
      obs.sigma_px = it->second.sigma_px;
      Eigen::Vector2d r;
      // Ceres needs a valid starting point: a view that cannot project the point now is left out.
      if (!AnchoredReprojectionResidual(obs, T_M_Ia, T_M_It, l->inverse_distance, &r)) continue;
      Term t;
      if (same_frame) {
        t.owned = std::make_unique<SameFrameReprojectionFactor>(obs);
        t.blocks = {l->InverseDistanceBlock()};
      } else {
        t.owned = std::make_unique<ReprojectionFactor>(obs);
        t.blocks = {anchor->PoseStateBlock(), f->PoseStateBlock(), l->InverseDistanceBlock()};
      }
      t.cost = t.owned.get();
      t.loss = LossFor(obs.sigma_px);
      t.track_id = l->track_id;
      t.frame_id = f->id;
      t.camera = static_cast<int>(c);
      t.sigma_px = obs.sigma_px;
      terms->push_back(std::move(t));
    }
  }
}

std::vector<WindowOptimizer::Term> WindowOptimizer::BuildTerms(WindowState* state,
                                                               bool newest_only) {
  std::vector<Term> terms;
  if (newest_only) {
    WindowFrame* newest = state->frames.back().get();
    if (state->frames.size() >= 2 && newest->imu.has_value()) {
      terms.push_back(ImuTerm(state->frames[state->frames.size() - 2].get(), newest));
    }
    for (auto& [track, l] : state->landmarks) {
      if (l.initialized) AddVisualTerms(state, &l, newest->id, &terms);
    }
    return terms;
  }
  if (state->prior) {
    Term t;
    t.cost = state->prior.get();
    t.blocks = state->prior->blocks();
    terms.push_back(std::move(t));
  }
  for (size_t k = 1; k < state->frames.size(); ++k) {
    // Frames without IMU (a visual-only bootstrap) are tied by vision alone.
    if (!state->frames[k]->imu.has_value()) continue;
    terms.push_back(ImuTerm(state->frames[k - 1].get(), state->frames[k].get()));
  }
  for (auto& [track, l] : state->landmarks) {
    if (l.initialized) AddVisualTerms(state, &l, -1, &terms);
  }
  return terms;
}

SolveSummary WindowOptimizer::Optimize(WindowState* state, bool newest_only) {
  SolveSummary summary;
  if (state->frames.empty()) return summary;
  RefreshPreintegrations(state);
  std::vector<Term> terms = BuildTerms(state, newest_only);

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (auto& f : state->frames) {
    problem.AddParameterBlock(f->pose.data(), kPoseAmbientSize, &pose_manifold_);
    problem.AddParameterBlock(f->speed_bias.data(), kSpeedBiasSize);
  }
  std::unordered_map<const double*, int> landmark_terms;
  for (Term& t : terms) {
    std::vector<double*> blocks;
    for (const StateBlock& b : t.blocks) blocks.push_back(b.data);
    problem.AddResidualBlock(const_cast<ceres::CostFunction*>(t.cost),
                             const_cast<ceres::LossFunction*>(t.loss), blocks);
    if (t.track_id != 0) {
      ++summary.num_visual_terms;
      ++landmark_terms[t.blocks.back().data];
    }
  }
  summary.num_landmarks = static_cast<int>(landmark_terms.size());
  // A lone frame without prior or terms has nothing to optimize.
  if (terms.empty()) return summary;
  // No bounds on rho: a bounded problem makes Ceres' trust-region minimizer project every step
  // and follow it with an Armijo line search (extra cost and gradient evaluations: 15 % of the
  // VIO's time, measured). The reprojection stays defined for a slightly negative rho (h keeps
  // the bearing term), and RemoveOutliers drops the landmarks that leave (0, 1 / min_distance_m].
  if (newest_only) {
    for (const auto& [rho, n] : landmark_terms) {
      problem.SetParameterBlockConstant(const_cast<double*>(rho));
    }
  }
  if (newest_only) {
    for (size_t k = 0; k + 1 < state->frames.size(); ++k) {
      problem.SetParameterBlockConstant(state->frames[k]->pose.data());
      problem.SetParameterBlockConstant(state->frames[k]->speed_bias.data());
    }
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  const int window_iterations =
      rig_.cameras.size() < 2 ? options_.max_mono_iterations : options_.max_iterations;
  solver_options.max_num_iterations =
      newest_only ? options_.max_newest_only_iterations : window_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);
  summary.usable = ceres_summary.IsSolutionUsable();
  summary.iterations = static_cast<int>(ceres_summary.iterations.size());
  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  return summary;
}

int WindowOptimizer::RemoveOutliers(WindowState* state) {
  int removed = 0;
  std::vector<uint64_t> dead;
  for (auto& [track, l] : state->landmarks) {
    if (!l.initialized) continue;
    if (!(l.inverse_distance > kMinInverseDistance) ||
        l.inverse_distance > 1.0 / options_.min_distance_m) {
      dead.push_back(track);
      continue;
    }
    std::vector<Term> terms;
    AddVisualTerms(state, &l, -1, &terms);
    int bad = 0;
    for (const Term& t : terms) {
      std::vector<const double*> params;
      for (const StateBlock& b : t.blocks) params.push_back(b.data);
      Eigen::Vector2d e;
      if (!t.cost->Evaluate(params.data(), e.data(), nullptr) ||
          e.norm() * t.sigma_px > options_.max_reprojection_error_px) {
        state->FindFrame(t.frame_id)->observations[t.camera].erase(track);
        ++bad;
      }
    }
    removed += bad;
    if (bad > 0 && 2 * bad >= static_cast<int>(terms.size())) dead.push_back(track);
  }
  for (uint64_t track : dead) state->landmarks.erase(track);
  return removed;
}

void WindowOptimizer::MarginalizeOldest(WindowState* state) {
  LONGMAP_CHECK(state->frames.size() >= 2, "MarginalizeOldest needs two frames");
  WindowFrame* oldest = state->frames[0].get();
  RefreshPreintegrations(state);
  std::vector<Term> terms;
  if (state->prior) {
    Term t;
    t.cost = state->prior.get();
    t.blocks = state->prior->blocks();
    terms.push_back(std::move(t));
  }
  terms.push_back(ImuTerm(oldest, state->frames[1].get()));
  std::vector<double*> to_marginalize = {oldest->pose.data(), oldest->speed_bias.data()};
  for (auto& [track, l] : state->landmarks) {
    if (l.anchor_frame_id != oldest->id || !l.initialized) continue;
    const size_t before = terms.size();
    AddVisualTerms(state, &l, -1, &terms);
    if (terms.size() > before) to_marginalize.push_back(&l.inverse_distance);
  }
  Marginalizer marginalizer(options_.marginalization);
  for (const Term& t : terms) marginalizer.AddTerm(t.cost, t.loss, t.blocks);
  std::unique_ptr<LinearPrior> prior = marginalizer.Marginalize(to_marginalize);
  state->prior = std::move(prior);  // the old prior went into the new one

  for (auto it = state->landmarks.begin(); it != state->landmarks.end();) {
    it = it->second.anchor_frame_id == oldest->id ? state->landmarks.erase(it) : std::next(it);
  }
  state->frames.pop_front();
  state->frames.front()->imu.reset();
  state->frames.front()->imu_samples.clear();
}

int WindowOptimizer::NumTrackedLandmarks(WindowState* state, const WindowFrame& frame) {
  int n = 0;
  for (auto& [track, l] : state->landmarks) {
    if (!l.initialized || l.anchor_frame_id > frame.id) continue;
    bool seen = false;
    for (size_t c = 0; c < frame.observations.size() && !seen; ++c) {
      if (frame.id == l.anchor_frame_id && static_cast<int>(c) == l.anchor_camera) continue;
      seen = frame.observations[c].count(track) > 0;
    }
    n += seen ? 1 : 0;
  }
  return n;
}

double WindowOptimizer::NewestImuChi2(WindowState* state) {
  if (state->frames.size() < 2) return 0.0;
  Term t = ImuTerm(state->frames[state->frames.size() - 2].get(), state->frames.back().get());
  std::vector<const double*> params;
  for (const StateBlock& b : t.blocks) params.push_back(b.data);
  Eigen::Matrix<double, 15, 1> e;
  t.cost->Evaluate(params.data(), e.data(), nullptr);
  return e.squaredNorm();
}

}  // namespace longmap::vio

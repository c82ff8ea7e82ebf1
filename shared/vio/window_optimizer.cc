#include "shared/vio/window_optimizer.h"

#include <array>
#include <string>

#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "shared/core/check.h"
#include "shared/vio/imu_factor.h"
#include "shared/vio/reprojection_factor.h"
#include "shared/vio/window_observations.h"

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
    : rig_(rig), options_(options), losses_(options.huber_px) {}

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
    // The same samples whitened before; biases that no longer let them (non-finite, from a
    // diverged solve that the health checks then catch) keep the first-order correction.
    if (pre.SqrtInformation().ok()) to.imu = pre;
  }
}

WindowOptimizer::Term WindowOptimizer::ImuTerm(WindowFrame* from, WindowFrame* to) const {
  LONGMAP_CHECK(to->imu.has_value(), "IMU term without a preintegration");
  Term t;
  t.owned = std::make_unique<ImuFactor>(*to->imu, Eigen::Vector3d(0, 0, -rig_.imu.gravity_mps2));
  t.cost = t.owned.get();
  t.blocks = {from->PoseStateBlock(), from->SpeedBiasStateBlock(), to->PoseStateBlock(),
              to->SpeedBiasStateBlock()};
  t.num_blocks = 4;
  return t;
}

void WindowOptimizer::AddVisualTerms(WindowState* state, Landmark* l, int64_t frame_id,
                                     std::vector<Term>* terms) {
  WindowFrame* anchor = state->FindFrame(l->anchor_frame_id);
  ForEachProjectingObservation(
      rig_, state, *l, frame_id,
      [&](WindowFrame* f, int /*camera*/, const AnchoredObservation& obs,
          const Eigen::Vector2d& /*residual*/) {
        Term t;
        if (f == anchor) {
          t.cost = same_frame_factors_.Acquire(obs);
          t.blocks[0] = l->InverseDistanceBlock();
          t.num_blocks = 1;
        } else {
          t.cost = reprojection_factors_.Acquire(obs);
          t.blocks = {anchor->PoseStateBlock(), f->PoseStateBlock(), l->InverseDistanceBlock()};
          t.num_blocks = 3;
        }
        t.loss = losses_.For(obs.sigma_px);
        t.visual = true;
        terms->push_back(std::move(t));
      });
}

void WindowOptimizer::BuildTerms(WindowState* state, bool newest_only) {
  terms_.clear();
  reprojection_factors_.ReleaseAll();
  same_frame_factors_.ReleaseAll();
  if (newest_only) {
    WindowFrame* newest = state->frames.back().get();
    if (state->frames.size() >= 2 && newest->imu.has_value()) {
      terms_.push_back(ImuTerm(state->frames[state->frames.size() - 2].get(), newest));
    }
    for (auto& [track, l] : state->landmarks) {
      if (l.initialized) AddVisualTerms(state, &l, newest->id, &terms_);
    }
    return;
  }
  for (size_t k = 1; k < state->frames.size(); ++k) {
    // Frames without IMU (a visual-only bootstrap) are tied by vision alone.
    if (!state->frames[k]->imu.has_value()) continue;
    terms_.push_back(ImuTerm(state->frames[k - 1].get(), state->frames[k].get()));
  }
  for (auto& [track, l] : state->landmarks) {
    if (l.initialized) AddVisualTerms(state, &l, -1, &terms_);
  }
}

SolveSummary WindowOptimizer::Optimize(WindowState* state, bool newest_only) {
  SolveSummary summary;
  if (state->frames.empty()) return summary;
  RefreshPreintegrations(state);
  BuildTerms(state, newest_only);

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (auto& f : state->frames) {
    problem.AddParameterBlock(f->pose.data(), kPoseAmbientSize, &pose_manifold_);
    problem.AddParameterBlock(f->speed_bias.data(), kSpeedBiasSize);
  }
  const bool with_prior = !newest_only && state->prior != nullptr;
  if (with_prior) {
    std::vector<double*> blocks;
    for (const StateBlock& b : state->prior->blocks()) blocks.push_back(b.data);
    problem.AddResidualBlock(state->prior.get(), nullptr, blocks);
  }
  // The inverse distances with a term, in the order they were added (a landmark's terms are
  // consecutive): the Schur ordering's first group and, for newest_only, the constant blocks.
  std::vector<double*> rhos;
  for (Term& t : terms_) {
    std::array<double*, 4> blocks{};
    for (int i = 0; i < t.num_blocks; ++i) blocks[i] = t.blocks[i].data;
    problem.AddResidualBlock(const_cast<ceres::CostFunction*>(t.cost),
                             const_cast<ceres::LossFunction*>(t.loss), blocks.data(), t.num_blocks);
    if (t.visual) {
      ++summary.num_visual_terms;
      double* rho = t.blocks[t.num_blocks - 1].data;
      if (rhos.empty() || rhos.back() != rho) rhos.push_back(rho);
    }
  }
  summary.num_landmarks = static_cast<int>(rhos.size());
  // A lone frame without prior or terms has nothing to optimize.
  if (terms_.empty() && !with_prior) return summary;
  // No bounds on rho: a bounded problem makes Ceres' trust-region minimizer project every step
  // and follow it with an Armijo line search (extra cost and gradient evaluations: 15 % of the
  // VIO's time, measured). The reprojection stays defined for a slightly negative rho (h keeps
  // the bearing term), and RemoveOutliers drops the landmarks that leave (0, 1 / min_distance_m].
  if (newest_only) {
    for (double* rho : rhos) problem.SetParameterBlockConstant(rho);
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
  if (!newest_only && !rhos.empty()) {
    // Landmarks first, then the frames: what Ceres would find itself, but its search for an
    // independent set walks every residual block on every solve.
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (double* rho : rhos) ordering->AddElementToGroup(rho, 0);
    for (auto& f : state->frames) {
      ordering->AddElementToGroup(f->pose.data(), 1);
      ordering->AddElementToGroup(f->speed_bias.data(), 1);
    }
    solver_options.linear_solver_ordering = ordering;
  }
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
    // One evaluation per observation, at the estimate the solve left, with no factor built.
    int bad = 0;
    int total = 0;
    ForEachProjectingObservation(
        rig_, state, l, -1,
        [&](WindowFrame* f, int camera, const AnchoredObservation& obs,
            const Eigen::Vector2d& residual) {
          ++total;
          if (residual.norm() * obs.sigma_px > options_.max_reprojection_error_px) {
            // Only the visited element goes; the visitor holds no iterator into this map.
            f->observations[camera].erase(track);
            ++bad;
          }
        });
    removed += bad;
    if (bad > 0 && 2 * bad >= total) dead.push_back(track);
  }
  for (uint64_t track : dead) state->landmarks.erase(track);
  return removed;
}

void WindowOptimizer::MarginalizeOldest(WindowState* state) {
  LONGMAP_CHECK(state->frames.size() >= 2, "MarginalizeOldest needs two frames");
  WindowFrame* oldest = state->frames[0].get();
  RefreshPreintegrations(state);
  terms_.clear();
  reprojection_factors_.ReleaseAll();
  same_frame_factors_.ReleaseAll();
  terms_.push_back(ImuTerm(oldest, state->frames[1].get()));
  std::vector<double*> to_marginalize = {oldest->pose.data(), oldest->speed_bias.data()};
  for (auto& [track, l] : state->landmarks) {
    if (l.anchor_frame_id != oldest->id || !l.initialized) continue;
    const size_t before = terms_.size();
    AddVisualTerms(state, &l, -1, &terms_);
    if (terms_.size() > before) to_marginalize.push_back(&l.inverse_distance);
  }
  Marginalizer marginalizer(options_.marginalization);
  if (state->prior) marginalizer.AddTerm(state->prior.get(), nullptr, state->prior->blocks());
  for (const Term& t : terms_) {
    marginalizer.AddTerm(
        t.cost, t.loss, std::vector<StateBlock>(t.blocks.begin(), t.blocks.begin() + t.num_blocks));
  }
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
  std::array<const double*, 4> params{};
  for (int i = 0; i < t.num_blocks; ++i) params[i] = t.blocks[i].data;
  Eigen::Matrix<double, 15, 1> e;
  t.cost->Evaluate(params.data(), e.data(), nullptr);
  return e.squaredNorm();
}

}  // namespace longmap::vio

#pragma once

// Full-batch visual-inertial weighted least squares over a multi-session map (maplab's `optvi`),
// with Ceres' Levenberg-Marquardt:
//   min  sum_obs rho(|e_obs|^2) + sum_imu |e_imu|^2
// e_obs: a good landmark's reprojection into each observing camera, whitened by the keypoint's
//        uncertainty_px, under a robust loss rho (point_reprojection_factor.h);
// e_imu: the preintegrated IMU term between consecutive vertices of a mission from the edge's raw
//        samples, preintegrated about the current bias estimates, with the bias random walk as its
//        last 6 rows (vio/imu_factor.h: one factor carries both; the walk's weight is
//        1 / (random_walk^2 dt)).
//
// States and frames. Vertex poses T_M_I, velocities v_M and biases stay in their own mission frame
// M, as the map stores them, rather than in G: the IMU term needs gravity in the vertex's frame,
// and M is gravity aligned by construction (VIO), while T_G_M may carry a roll/pitch estimate from
// 6-DoF alignment; a mission's IMU chain and its own landmarks then never depend on T_G_M, which
// enters only the cross-mission reprojections (a merged landmark of mission L seen from mission V:
// p_V = T_G_V^-1 T_G_L p_L). Writing back is a copy, with no re-expression of 100k landmarks.
// Landmarks: their p_M (good quality only).
//
// Gauge. Per co-observation component (missions linked by cross-mission observations), the first
// mission in map order is its anchor: its T_G_M is fixed, and so are the position and yaw of its
// first vertex (gauge_manifold.h), the 4 DoF a VI problem cannot observe. Other missions of the
// component: with optimize_base_frames = false (maplab's default, "baseframes are fixed") their
// T_G_M is fixed too and their vertices are free, pinned to the anchor through shared landmarks;
// with true, each of their T_G_M is free and their own first vertex's position and yaw are fixed
// instead, so the mission-to-global drift is carried by T_G_M alone. A mission alone in its
// component always keeps T_G_M fixed.
//
// Rounds. max_iterations LM iterations run in rounds of iterations_per_round. After each round the
// states go back to the map, every observation's reprojection error is measured in pixels, those
// above max_reprojection_error_px (or behind the camera) are unlinked from the map, landmarks that
// lost observers have their quality re-evaluated (a bad one leaves the problem), and the IMU terms
// are re-preintegrated about the new biases. Missions whose base frame is unknown, or that have no
// IMU edge, are left out (reported). Observations that cannot be projected at the start of a
// round (behind the camera) sit that round out.

#include <cstdint>
#include <string>
#include <vector>

#include "mapper/landmark_quality/landmark_quality.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::optimization {

// "auto" picks sparse_schur for problems with fewer vertices than this (see linear_solver).
inline constexpr int kAutoSparseSchurMaxVertices = 300;

// The robust loss rho on the whitened reprojection residuals (Ceres' CauchyLoss, HuberLoss).
enum class RobustLoss { kCauchy, kHuber, kNone };
const char* RobustLossName(RobustLoss loss);  // "cauchy", "huber", "none"
// The loss named so; else InvalidArgument "expected cauchy, huber or none, got '<name>'".
core::Expected<RobustLoss> RobustLossFromName(const std::string& name);

// How each LM step's linear system is solved (see VisualInertialOptions::linear_solver).
enum class LinearSolver { kAuto, kSparseSchur, kIterativeSchur };
const char* LinearSolverName(LinearSolver solver);  // "auto", "sparse_schur", "iterative_schur"
// The solver named so; else InvalidArgument "expected auto, sparse_schur or iterative_schur, got
// '<name>'".
core::Expected<LinearSolver> LinearSolverFromName(const std::string& name);

struct VisualInertialOptions {
  int max_iterations = 30;        // LM iterations over all rounds (maplab's ba_num_iterations)
  int iterations_per_round = 10;  // outlier rejection and re-preintegration between rounds
  // px; maplab's outlier solver uses 50 px, but we reject only after a round has converged, where
  // an inlier with ~1 px keypoint noise lies far below 10 px.
  double max_reprojection_error_px = 10.0;
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 3.0;            // of the whitened residual, i.e. in keypoint sigmas
  bool optimize_base_frames = false;  // free T_G_M of non-anchor missions (see the gauge above)
  // kAuto, kIterativeSchur (PCG on the implicit Schur complement, SCHUR_JACOBI
  // preconditioner) or kSparseSchur (explicit Schur complement, CHOLMOD). Measured with
  // `longmap bench-ba`, 4 missions, 2 cores, sparse vs iterative: 525 keyframes / 182k
  // observations 4.5 vs 1.1 s per iteration; 2100 / 730k 85 vs 3.1 s and 2.1 vs 0.76 GB.
  // Overlapping missions make the reduced camera matrix a wide band whose Cholesky factor grows
  // as n * band^2, so sparse_schur cannot reach the paper's scale; on the tests' 120-keyframe maps
  // it is the faster one (one exact step where PCG needs hundreds of products) and converges
  // tighter. kAuto: sparse_schur below kAutoSparseSchurMaxVertices vertices, else iterative.
  LinearSolver linear_solver = LinearSolver::kAuto;
  int num_threads = 0;                // 0: std::thread::hardware_concurrency()
  double function_tolerance = 1e-12;  // maplab's solver settings
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  landmark_quality::LandmarkQualityOptions
      quality;  // re-applied to landmarks that lost observations

  core::Status Validate() const;
};

struct IterationRecord {
  int round = 0;
  int iteration = 0;  // Ceres' iteration number within the round (0 = the initial state)
  double cost = 0.0;  // 0.5 * sum of (robustified) squared whitened residuals
  double cost_change = 0.0;
  double gradient_max_norm = 0.0;
  bool step_successful = false;
  int linear_solver_iterations = 0;
  double iteration_time_s = 0.0;
  double cumulative_time_s = 0.0;  // since the first round's solve began
};

struct OptimizationReport {
  int missions = 0;                           // optimized
  std::vector<std::string> skipped_missions;  // "<id hex>: <reason>"
  int64_t vertices = 0;
  int64_t landmarks = 0;            // in the last round's problem
  int64_t reprojection_terms = 0;   // in the last round's problem
  int64_t cross_mission_terms = 0;  // of which across missions
  int64_t imu_terms = 0;
  int64_t rejected_observations = 0;  // unlinked from the map, over all rounds
  int64_t landmarks_marked_bad = 0;
  int rounds = 0;
  int iterations = 0;                       // LM iterations over all rounds
  double initial_cost = 0.0;                // first round, before
  double final_cost = 0.0;                  // last round, after
  double mean_reprojection_error_px = 0.0;  // over the kept observations, at the end
  double build_seconds = 0.0;               // building the Ceres problems
  double solve_seconds = 0.0;               // Ceres' total time (preprocessing included)
  double minimizer_seconds = 0.0;           // Ceres' iterations only
  double total_seconds = 0.0;
  std::string termination;  // the last round's Ceres termination message
  std::string gauge;        // which blocks were held, in words
  std::vector<IterationRecord> history;
};

// Optimizes `map` in place. Fails (map unchanged) on invalid options, when no mission can be
// optimized or no good landmark is observed; `progress` (optional) counts LM iterations.
core::Expected<OptimizationReport> OptimizeVisualInertial(
    map::Map* map, const VisualInertialOptions& options,
    core::ProgressReporter* progress = nullptr);

}  // namespace longmap::optimization

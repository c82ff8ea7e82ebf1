#pragma once

// The sliding-window problem: builds the Ceres problem of a WindowState (prior, IMU terms between
// consecutive frames, reprojection terms of the initialized landmarks with a Huber loss in
// pixels), solves it, removes the observations it cannot explain, and marginalizes the oldest
// keyframe (marginalization.md). Stateless apart from the rig, the options, the shared loss and
// manifold objects and the pools of reusable factors: the state is the WindowState passed in.

#include <array>
#include <map>
#include <memory>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include "shared/core/status.h"
#include "shared/sensors/rig.h"
#include "shared/vio/marginalization.h"
#include "shared/vio/pose_manifold.h"
#include "shared/vio/reprojection_factor.h"
#include "shared/vio/window_observations.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

struct WindowOptimizerOptions {
  double huber_px = 1.5;               // Huber threshold of the reprojection error (px)
  // Levenberg-Marquardt iterations of a whole-window solve with stereo (count). 2, not 5: the
  // window starts from the previous solution and the newest frame's own solve, and on a 60 s sim
  // city stereo session (vio_bench --dataset) a keyframe's CPU time fell from 29 to 18 ms p50
  // (front end included) at an ATE of 0.051 % of the distance instead of 0.044 %.
  int max_iterations = 2;
  // The same for a mono rig (count): its scale is observed only through the accelerations and
  // converges over many keyframe solves; with fewer iterations it did not (synthetic 30 s mono:
  // ATE 2.5 % at 5 iterations, 9 % and two losses at 3).
  int max_mono_iterations = 5;
  int max_newest_only_iterations = 4;  // the same for the newest frame alone (count)
  double max_reprojection_error_px =
      3.0;                      // after a solve, observations beyond this are removed (px)
  double min_distance_m = 0.1;  // landmarks nearer than this are dropped (m)
  double max_gyro_bias_drift_radps = 0.01;  // re-integrate an IMU term when its start's gyro
                                            // bias moved this far from its linearization (rad/s)
  double max_accel_bias_drift_mps2 = 0.1;   // likewise for the accel bias (m/s^2)
  MarginalizationOptions marginalization;

  core::Status Validate() const;
};

struct SolveSummary {
  bool usable = false;  // Ceres returned a usable solution
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int num_visual_terms = 0;
  int num_landmarks = 0;  // landmarks with at least one term
};

class WindowOptimizer {
 public:
  WindowOptimizer(const sensors::Rig& rig, const WindowOptimizerOptions& options);

  // The whole window, or (newest_only) the newest frame's pose, speed and biases alone against
  // the rest held fixed: its IMU term and its reprojection terms (tracking between keyframes).
  SolveSummary Optimize(WindowState* state, bool newest_only = false);
  // Removes observations whose reprojection error exceeds the limit, and landmarks nearer than
  // min_distance_m, with rho <= 1e-6 (the solve leaves rho unbounded), or with most of their
  // observations removed. Returns observations removed.
  int RemoveOutliers(WindowState* state);
  // Marginalizes the oldest frame, its speed and biases, and the landmarks anchored in it into
  // the window's prior, then removes them.
  void MarginalizeOldest(WindowState* state);

  // Landmarks with at least one reprojection term in `frame` (its own anchor observations
  // excluded).
  int NumTrackedLandmarks(WindowState* state, const WindowFrame& frame);
  // |e|^2 of the IMU term ending at the newest frame (0 without one); ~chi2 with 15 dof.
  double NewestImuChi2(WindowState* state);

 private:
  // One residual block: its cost (owned for the few IMU terms, pooled for the visual ones) and
  // the state blocks it reads. At most 4 blocks (the IMU term); the prior is added on its own.
  struct Term {
    std::unique_ptr<ceres::CostFunction> owned;
    const ceres::CostFunction* cost = nullptr;
    const ceres::LossFunction* loss = nullptr;
    std::array<StateBlock, 4> blocks;
    int num_blocks = 0;
    bool visual = false;
  };

  // Re-integrates IMU terms whose linearization bias is too far from the current estimate.
  void RefreshPreintegrations(WindowState* state) const;
  Term ImuTerm(WindowFrame* from, WindowFrame* to) const;
  // Appends the landmark's reprojection terms valid at the current estimate (`frame_id` >= 0:
  // only those observed in that frame).
  void AddVisualTerms(WindowState* state, Landmark* landmark, int64_t frame_id,
                      std::vector<Term>* terms);
  // Fills terms_ with the IMU and visual terms of a solve (the prior excluded).
  void BuildTerms(WindowState* state, bool newest_only);

  sensors::Rig rig_;
  WindowOptimizerOptions options_;
  PoseManifold pose_manifold_;
  WhitenedHuberLosses losses_;
  FactorPool<ReprojectionFactor> reprojection_factors_;
  FactorPool<SameFrameReprojectionFactor> same_frame_factors_;
  std::vector<Term> terms_;  // scratch of the current build, kept for its capacity
};

}  // namespace longmap::vio

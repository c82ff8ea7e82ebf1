#pragma once

// The uncertainty of the estimator's newest state, for consumers of the odometry (a fusion filter,
// a planner): the marginal covariance of the newest frame's [pose, velocity, biases] given all
// the information the window holds (its prior, IMU terms and reprojection terms).
//
// Convention: the 15-dim error state of ImuPreintegration::Residual and pose_manifold.h,
//   x (+) d = [p + dp, R Exp(dphi), v + dv, bg + dbg, ba + dba],  d = [dp, dphi, dv, dbg, dba],
// so dp (m) and dv (m/s) are in the mission frame M, dphi (rad) is a right (body-frame)
// perturbation of R_M_I; the covariance is E[d d^T] in that order.
//
// Where it is computed, and why:
// - For a keyframe: the exact (linearized) marginal. Every window term is handed to the
//   Marginalizer (marginalization.h), every block but the keyframe's pose and speed-and-bias is
//   marginalized, and the prior's Hessian H* (the marginal information) is inverted. Landmarks
//   are eliminated per anchor keyframe (OnKeyframe says why that is exact), a landmark's views
//   from one frame as one term (StackedReprojection), then the older frames densely (~150
//   dimensions). Measured with vio_bench --dataset out/shared5/session_00 (60 s stereo sim city,
//   ~800 window landmarks, ~7000 reprojection terms): 10.9 ms p50, 18.7 ms max per keyframe;
//   one Marginalizer over all landmarks at once took 100-300 ms (its dense H is ~1200^2).
// - It runs one frame later, as the oldest keyframe's marginalization does (vio_estimator.h):
//   at the start of the next frame, after that marginalization (which leaves the keyframe's
//   marginal unchanged, to first order, and makes the window smaller), where the solve is the
//   cheap newest-frame one; right after the keyframe's window solve it added its whole cost to
//   the slowest frames. The keyframe itself reports the previous keyframe's covariance
//   propagated to it, as every frame between keyframes does. Cost on that session, off -> on:
//   ms per frame p50 6.15 -> 6.37, p99 19.3 -> 22.6; non-keyframes p99 9.3 -> 16.6; ATE equal.
// - Between keyframes only the newest frame moves (the motion-only solve), so instead of a
//   marginal per frame the newest keyframe's covariance is propagated through the frame's
//   preintegrated IMU term. That ignores the frame's own reprojection terms: larger than the true
//   marginal (conservative), and 15x15 arithmetic instead of a window marginal.
// The gauge: M is fixed by the first initialization's prior (position, yaw); that prior lives on
// in the window's marginalization prior, so position and yaw variances grow with the distance
// travelled while roll and pitch stay observable through gravity. The covariance is only as
// consistent as the window's information: the prior keeps its first-estimate Jacobians while
// the other terms relinearize (no FEJ), which lends the unobservable directions spurious
// information (state_covariance_test measures the position NEES).

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <ceres/loss_function.h>
#include <Eigen/Core>

#include "shared/sensors/rig.h"
#include "shared/vio/imu_preintegration.h"
#include "shared/vio/marginalization.h"
#include "shared/vio/reprojection_factor.h"
#include "shared/vio/window_observations.h"
#include "shared/vio/window_optimizer.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

inline constexpr int kStateErrorSize = 15;  // [dp, dphi, dv, dbg, dba]

// The covariance of the `keep` blocks (tangent coordinates, concatenated in keep's order) from
// the terms added to `marginalizer`, with `to_marginalize` (every other block of those terms)
// marginalized: the inverse of the Schur complement H* the Marginalizer returns. nullopt when
// H* is not of full rank (a kept direction without information has no finite covariance) or a
// kept block touches no term.
std::optional<Eigen::MatrixXd> MarginalCovariance(const Marginalizer& marginalizer,
                                                  const std::vector<double*>& to_marginalize,
                                                  const std::vector<StateBlock>& keep);

// The covariance of the newest state p_i propagated to a later state j through the IMU term
// between them (first order): with r(x_i (+) d_i, x_j (+) d_j) ~ r0 + J_i d_i + J_j d_j = noise,
// noise ~ N(0, Information()^-1) independent of d_i ~ N(0, P_i),
//   P_j = J_j^-1 (J_i P_i J_i^T + Information()^-1) J_j^-T.
Matrix15d PropagateStateCovariance(const Matrix15d& P_i, const ImuPreintegration& preintegration,
                                   const NavState& i, const NavState& j,
                                   const Eigen::Vector3d& g_M);

// One landmark's reprojection terms from one frame (one per camera seeing it there) as a single
// Marginalizer term over [anchor pose, frame pose, rho], each observation weighted by its own
// robust loss (sqrt(rho') on its rows, as Ceres does for rho'' <= 0): the Marginalizer's cost
// grows with its number of terms, and with stereo this halves them. Factors and losses are not
// owned.
class StackedReprojection final : public ceres::CostFunction {
 public:
  StackedReprojection() { Reset(); }
  void Reset();  // no views
  void Add(const ReprojectionFactor* factor, const ceres::LossFunction* loss);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<const ReprojectionFactor*> factors_;
  std::vector<const ceres::LossFunction*> losses_;
};

// Keeps the newest keyframe's covariance and serves every frame's (the estimator owns one).
class StateCovarianceTracker {
 public:
  StateCovarianceTracker(const sensors::Rig& rig, const WindowOptimizerOptions& options);

  // The marginal of the window's newest frame (a keyframe, its window solved), from the same
  // terms as the solve (prior, IMU, reprojection with its Huber loss), kept for the frames that
  // follow it. nullopt (and nothing kept) when not of full rank.
  std::optional<Matrix15d> OnKeyframe(WindowState* state);
  // A frame tied by frame.imu to the keyframe `from`: the covariance kept for `from` propagated
  // to it; nullopt when none is kept for that keyframe.
  std::optional<Matrix15d> OnFrame(const WindowFrame& from, const WindowFrame& frame,
                                   const Eigen::Vector3d& g_M) const;
  void Reset() { keyframe_covariance_.reset(); }

 private:
  sensors::Rig rig_;
  WindowOptimizerOptions options_;
  std::optional<Matrix15d> keyframe_covariance_;
  int64_t keyframe_id_ = 0;  // the frame keyframe_covariance_ belongs to
  WhitenedHuberLosses losses_;
  // Factors reused across keyframes, as the window optimizer's (thousands per keyframe).
  FactorPool<ReprojectionFactor> reprojection_factors_;
  FactorPool<SameFrameReprojectionFactor> same_frame_factors_;
  FactorPool<StackedReprojection> stacked_terms_;
};

}  // namespace longmap::vio

#pragma once

// Trajectories from sampled poses (a recorded ground truth):
//   InterpolatedTrajectory: poses interpolated linearly (slerp); no derivatives. For rendering
//     frames along a trajectory whose IMU is recorded too (`sim render --imu`).
//   PoseSplineTrajectory: a uniform cumulative cubic B-spline on SE(3) = R^3 x SO(3) through
//     control poses resampled from the samples every knot_s (Kim et al. 1995; Sommer et al. 2020),
//     with analytic velocity, acceleration and body rate, so an IMU can be synthesized. It
//     smooths the samples slightly (a B-spline approximates its control points): the written
//     ground truth is the spline, consistent with the synthesized IMU.
//
// Rotation, at segment i with local s in [0, 1) and Omega_j = Log(R_{i+j-1}^T R_{i+j}):
//   R(s) = R_i Exp(l1 Omega_1) Exp(l2 Omega_2) Exp(l3 Omega_3),
//   l1 = (5 + 3s - 3s^2 + s^3)/6, l2 = (1 + 3s + 3s^2 - 2s^3)/6, l3 = s^3/6,
//   body rate: w_0 = 0, w_j = Exp(-l_j Omega_j) w_{j-1} + l_j' Omega_j, omega = w_3 / knot_s.

#include <vector>

#include "shared/core/status.h"
#include "shared/io/trajectory.h"
#include "shared/sim/trajectory.h"

namespace longmap::sim {

class InterpolatedTrajectory final : public Trajectory {
 public:
  // Requires at least 2 poses with increasing timestamps; time 0 is the first pose.
  static core::Expected<InterpolatedTrajectory> Create(const io::Trajectory& trajectory);
  TrajectoryState Evaluate(double t_s) const override;
  double duration_s() const override;

 private:
  std::vector<double> t_s_;
  std::vector<core::SE3> poses_;
};

class PoseSplineTrajectory final : public Trajectory {
 public:
  static core::Expected<PoseSplineTrajectory> Create(const io::Trajectory& trajectory,
                                                     double knot_s = 0.1);
  TrajectoryState Evaluate(double t_s) const override;
  double duration_s() const override { return duration_s_; }

 private:
  double knot_s_ = 0.1;
  double duration_s_ = 0.0;
  std::vector<Eigen::Vector3d> p_;      // control positions
  std::vector<Eigen::Quaterniond> q_;   // control rotations
  std::vector<Eigen::Vector3d> omega_;  // Log(q_k^-1 q_k+1)
};

}  // namespace longmap::sim

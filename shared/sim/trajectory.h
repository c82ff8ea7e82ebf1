#pragma once

// A continuous-time trajectory of the body (IMU) frame I in the world W, with the analytic
// derivatives the IMU needs: velocity and acceleration in W, angular velocity in I. Time is in
// seconds from the trajectory's start.

#include <memory>

#include <Eigen/Core>

#include "shared/core/se3.h"

namespace longmap::sim {

struct TrajectoryState {
  core::SE3 T_W_I;
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();      // m/s^2, kinematic (without gravity)
  Eigen::Vector3d omega_I = Eigen::Vector3d::Zero();  // rad/s, body frame
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual TrajectoryState Evaluate(double t_s) const = 0;
  virtual double duration_s() const = 0;
};

// Standing still at one pose (IMU noise statistics, initialization tests).
class StaticTrajectory final : public Trajectory {
 public:
  StaticTrajectory(const core::SE3& T_W_I, double duration_s)
      : T_W_I_(T_W_I), duration_s_(duration_s) {}
  TrajectoryState Evaluate(double) const override {
    TrajectoryState s;
    s.T_W_I = T_W_I_;
    return s;
  }
  double duration_s() const override { return duration_s_; }

 private:
  core::SE3 T_W_I_;
  double duration_s_;
};

}  // namespace longmap::sim

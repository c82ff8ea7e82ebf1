#pragma once

// On-manifold IMU preintegration (Forster et al., "On-Manifold Preintegration for Real-Time
// Visual-Inertial Odometry", T-RO 2017), with first-order bias correction and the covariance of
// the preintegrated terms. The derivation and conventions are in imu_preintegration.md.
//
// Between keyframes i and j the IMU samples are summarized, independent of the states, as
//   dR_ij = prod_k Exp((w_k - bg) dt_k)
//   dv_ij = sum_k dR_ik (a_k - ba) dt_k
//   dp_ij = sum_k dv_ik dt_k + 1/2 dR_ik (a_k - ba) dt_k^2
// with each sample held constant until the next (Forster's Euler scheme).

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/imu.h"

namespace longmap::vio {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Matrix15d = Eigen::Matrix<double, 15, 15>;
using Vector15d = Eigen::Matrix<double, 15, 1>;

// One keyframe's navigation state: pose T_M_I (IMU in the mission frame), velocity v_M, biases.
struct NavState {
  core::SE3 T_M_I;
  Eigen::Vector3d v_M = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // m/s^2
};

class ImuPreintegration {
 public:
  // Integrates about the bias estimates (gyro_bias, accel_bias) given here; Correct() moves them.
  ImuPreintegration(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias,
                    const sensors::ImuNoise& noise);

  // Integrates the measurement `sample` over dt_s seconds (the sample is held constant).
  void Integrate(const sensors::ImuSample& sample, double dt_s);
  // Integrates a time-ordered run of samples from t_start_ns to t_end_ns: each sample holds until
  // the next, the first covers from t_start_ns, the last up to t_end_ns.
  void IntegrateRange(const std::vector<sensors::ImuSample>& samples, core::TimeNs t_start_ns,
                      core::TimeNs t_end_ns);

  double dt_s() const { return dt_s_; }
  const Eigen::Quaterniond& delta_q() const { return delta_q_; }
  const Eigen::Vector3d& delta_v() const { return delta_v_; }
  const Eigen::Vector3d& delta_p() const { return delta_p_; }
  // Covariance of [dphi, dv, dp] (rad, m/s, m) from the white measurement noise.
  const Matrix9d& covariance() const { return covariance_; }
  const Eigen::Vector3d& linearization_gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& linearization_accel_bias() const { return accel_bias_; }

  // Jacobians of the preintegrated terms with respect to the biases at the linearization point.
  const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }

  // The preintegrated terms for other biases, to first order (Forster eq. 44):
  //   dR(bg) = dR Exp(dR_dbg dbg),  dv(b) = dv + dv_dbg dbg + dv_dba dba,  likewise dp.
  Eigen::Quaterniond CorrectedDeltaQ(const Eigen::Vector3d& gyro_bias) const;
  Eigen::Vector3d CorrectedDeltaV(const Eigen::Vector3d& gyro_bias,
                                  const Eigen::Vector3d& accel_bias) const;
  Eigen::Vector3d CorrectedDeltaP(const Eigen::Vector3d& gyro_bias,
                                  const Eigen::Vector3d& accel_bias) const;

  // The state at j predicted from the state at i, with gravity g_M in the mission frame
  // (e.g. (0, 0, -9.81)); biases carried over from i.
  NavState Predict(const NavState& i, const Eigen::Vector3d& g_M) const;

  // The 15-vector residual r = [r_R, r_v, r_p, r_bg, r_ba] between states i and j:
  //   r_R  = Log(dR(bg_i)^T R_i^T R_j)
  //   r_v  = R_i^T (v_j - v_i - g dt) - dv(b_i)
  //   r_p  = R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2) - dp(b_i)
  //   r_bg = bg_j - bg_i,  r_ba = ba_j - ba_i
  // and, when asked for, its Jacobians with respect to the error state of i and of j, ordered
  // [dp, dphi, dv, dbg, dba] and applied as p + dp, R Exp(dphi), v + dv, bg + dbg, ba + dba
  // (a pose block [p, q] with a right-perturbed quaternion, then a speed-and-bias block).
  Vector15d Residual(const NavState& i, const NavState& j, const Eigen::Vector3d& g_M,
                     Matrix15d* J_i = nullptr, Matrix15d* J_j = nullptr) const;

  // Inverse covariance of the residual: the preintegration covariance, and the bias random walk
  // over dt (random_walk^2 * dt per axis).
  Matrix15d Information() const;
  // The upper Cholesky factor U of Information() (U^T U = Sigma^-1): what whitens ImuFactor's
  // residual. Errors when the information is not finite and positive definite: a span covered by
  // a single IMU sample (one Euler step drives dv and dp by the same noise, so the covariance has
  // rank 6 of 9; an IMU gap of a frame period or more right after a keyframe gives one), an empty
  // preintegration, or non-finite samples or biases.
  core::Expected<Matrix15d> SqrtInformation() const;

 private:
  sensors::ImuNoise noise_;
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;

  double dt_s_ = 0.0;
  Eigen::Quaterniond delta_q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d delta_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_p_ = Eigen::Vector3d::Zero();
  Matrix9d covariance_ = Matrix9d::Zero();

  Eigen::Matrix3d dR_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dba_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dba_ = Eigen::Matrix3d::Zero();
};

}  // namespace longmap::vio

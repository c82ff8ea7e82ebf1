#pragma once

// Initialization of the VIO state in the gravity-aligned mission frame M (z up,
// g_M = (0, 0, -|g|)), two ways:
//
// Static (a still start). At rest the accelerometer measures the specific force -g in the body
// frame, a = R_M_I^T (0, 0, |g|) + ba, so R_M_I is the rotation taking the mean accel onto +z,
// with its yaw set to 0 (yaw is unobservable); the gyro bias is the mean gyro. The accel bias
// is left at 0: at rest it is indistinguishable from a tilt of ~|ba| / |g| rad.
//
// Dynamic (visual-inertial alignment, VINS-Mono's scheme, Qin et al. 2018, sec. V-B). Given the
// camera poses T_V_Ck of N frames from vision alone, in a visual frame V and up to a scale s
// (metric positions are s c_k; s = 1 with stereo), and the preintegrated IMU between them:
//   1. Gyro bias: R_V_Ik = R_V_Ck R_C_I must match the preintegrated rotations,
//        min_dbg sum |Log(dR_ij(bg + dbg)^T R_V_Ii^T R_V_Ij)|^2,  dR(bg + d) ~= dR Exp(dR_dbg d)
//      linear in dbg to first order (two Gauss-Newton passes).
//   2. Velocity, gravity, scale: the body positions p_k = s c_k - R_V_Ik t_I_C, and
//        R_i^T (p_j - p_i - v_i dt - 1/2 g_V dt^2) = dp_ij,   R_i^T (v_j - v_i - g_V dt) = dv_ij
//      are linear in x = [v_0 .. v_N-1, g_V, s]: one dense least squares.
//   3. Gravity refinement with |g_V| = |g| known: g_V = |g| n + B w with B a tangent basis of
//      the unit sphere at n, re-solved for w (2 dof) a few times.
// The accel bias is estimated in step 3 only, under a prior (AlignmentOptions). R_M_V then rotates
// g_V onto -z with the yaw of the first body frame set to 0.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "shared/core/se3.h"
#include "shared/sensors/imu.h"
#include "shared/vio/imu_preintegration.h"

namespace longmap::vio {

struct StaticInitOptions {
  double max_accel_std_mps2 = 0.1;      // per-axis std of the accel over the window at rest (m/s^2)
  double max_gyro_std_radps = 0.02;     // per-axis std of the gyro at rest (rad/s)
  double max_gravity_error_mps2 = 0.5;  // | |mean accel| - |g| | at rest (m/s^2)
  int min_samples = 50;                 // samples in the window (count)
};

struct StaticInitResult {
  bool still = false;  // the window looked still and the result is valid
  Eigen::Quaterniond q_M_I = Eigen::Quaterniond::Identity();  // roll and pitch; yaw 0
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();        // rad/s
  double accel_std_mps2 = 0.0;                                // the largest per-axis std seen
  double gyro_std_radps = 0.0;
};

StaticInitResult InitializeStatic(const std::vector<sensors::ImuSample>& samples,
                                  double gravity_mps2, const StaticInitOptions& options = {});

// The rotation with R * a = |a| e_z and yaw(R) = 0: the attitude of a body whose specific force
// is a (m/s^2, body frame).
Eigen::Quaterniond GravityAlignedAttitude(const Eigen::Vector3d& accel_I);

struct AlignmentOptions {
  bool estimate_scale = true;      // false with stereo: s = 1
  double max_gravity_error = 0.3;  // reject when | |g_V| - |g| | / |g| exceeds this before
                                   // refinement (a bad visual solution), fraction
  double min_scale = 1e-3;         // reject s below this (a degenerate solution)
  // Reject when the scale is this uncertain (relative 1 sigma, from the least squares'
  // covariance with the residual variance): a start without enough acceleration for the
  // visual noise. Rotation alone moves the specific force too, so an excitation threshold on
  // the IMU cannot tell; this can.
  double max_scale_relative_sigma = 0.5;
  int gravity_refinement_iterations = 4;
  // With |g| fixed (step 3) the accel bias is estimated too, as a correction d to the
  // preintegrations' linearization bias (dp(ba + d) = dp + dp_dba d, likewise dv), held by the
  // prior rows accel_bias_weight * d = 0 (at 0.1, 1 m/s^2 of bias costs as much as 0.1 m or
  // 0.1 m/s of mismatch; the rows of 0.25 s intervals change by ~0.02 m/s per 0.1 m/s^2, so a
  // stronger prior would pin the bias at 0). Left unmodelled, a bias of ~0.1 m/s^2 against a smooth
  // start's ~0.5 m/s^2 of excitation becomes a scale error of tens of percent. 0 disables.
  double accel_bias_weight = 0.1;
};

struct AlignmentResult {
  bool ok = false;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // m/s^2
  double scale = 1.0;                                    // metric = scale * visual
  double scale_relative_sigma = 0.0;                     // 1 sigma / scale (mono)
  Eigen::Vector3d g_V = Eigen::Vector3d::Zero();         // gravity in V (m/s^2), |g_V| = |g|
  std::vector<Eigen::Vector3d> v_V;                      // body velocities in V (m/s)
  // The frames' states in the gravity-aligned mission frame M (first body at the origin, yaw 0).
  std::vector<NavState> states_M;
  core::SE3 T_M_V;  // rotation R_M_V and the translation that puts the first body at the origin
};

// The gyro bias alone (step 1), from the body rotations R_V_Ik and the preintegrations
// preintegrations[k] from frame k to k + 1 (integrated about any bias: their Jacobians correct).
Eigen::Vector3d EstimateGyroBias(const std::vector<Eigen::Quaterniond>& q_V_I,
                                 const std::vector<ImuPreintegration>& preintegrations);

// All steps. T_V_C[k]: the camera poses of vision, positions up to the scale s; T_I_C: the
// extrinsics of that camera. preintegrations.size() == T_V_C.size() - 1 >= 2. The
// preintegrations are re-corrected to the estimated gyro bias (first order).
AlignmentResult AlignVisualInertial(const std::vector<core::SE3>& T_V_C, const core::SE3& T_I_C,
                                    const std::vector<ImuPreintegration>& preintegrations,
                                    double gravity_mps2, const AlignmentOptions& options = {});

}  // namespace longmap::vio

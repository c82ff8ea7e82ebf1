#include "shared/vio/initialization.h"

#include <cmath>

#include <Eigen/Dense>

#include "shared/core/check.h"
#include "shared/core/so3.h"

namespace longmap::vio {

Eigen::Quaterniond GravityAlignedAttitude(const Eigen::Vector3d& accel_I) {
  const Eigen::Quaterniond q =
      Eigen::Quaterniond::FromTwoVectors(accel_I, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix3d R = q.toRotationMatrix();
  // A rotation about z keeps R a on the z axis and removes the yaw.
  return Eigen::Quaterniond(core::RotationZ(-core::YawOf(R)) * R).normalized();
}

StaticInitResult InitializeStatic(const std::vector<sensors::ImuSample>& samples,
                                  double gravity_mps2, const StaticInitOptions& options) {
  StaticInitResult result;
  if (static_cast<int>(samples.size()) < options.min_samples) return result;
  Eigen::Vector3d mean_a = Eigen::Vector3d::Zero(), mean_g = Eigen::Vector3d::Zero();
  for (const auto& s : samples) {
    mean_a += s.accel_mps2;
    mean_g += s.gyro_radps;
  }
  const double n = static_cast<double>(samples.size());
  mean_a /= n;
  mean_g /= n;
  Eigen::Vector3d var_a = Eigen::Vector3d::Zero(), var_g = Eigen::Vector3d::Zero();
  for (const auto& s : samples) {
    var_a += (s.accel_mps2 - mean_a).cwiseAbs2();
    var_g += (s.gyro_radps - mean_g).cwiseAbs2();
  }
  result.accel_std_mps2 = std::sqrt(var_a.maxCoeff() / n);
  result.gyro_std_radps = std::sqrt(var_g.maxCoeff() / n);
  result.q_M_I = GravityAlignedAttitude(mean_a);
  result.gyro_bias = mean_g;
  result.still = result.accel_std_mps2 <= options.max_accel_std_mps2 &&
                 result.gyro_std_radps <= options.max_gyro_std_radps &&
                 std::abs(mean_a.norm() - gravity_mps2) <= options.max_gravity_error_mps2;
  return result;
}

Eigen::Vector3d EstimateGyroBias(const std::vector<Eigen::Quaterniond>& q_V_I,
                                 const std::vector<ImuPreintegration>& preintegrations) {
  LONGMAP_CHECK(q_V_I.size() == preintegrations.size() + 1 && !preintegrations.empty(),
                "EstimateGyroBias: one preintegration per consecutive pair of rotations");
  Eigen::Vector3d bg = preintegrations.front().linearization_gyro_bias();
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Atr = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < preintegrations.size(); ++k) {
      const ImuPreintegration& pre = preintegrations[k];
      // r(d) = Log(Exp(-dR_dbg d) E) ~= r - Jr^-1(r) E^T dR_dbg d, E = dR(bg)^T R_i^T R_j.
      const Eigen::Quaterniond E =
          pre.CorrectedDeltaQ(bg).conjugate() * q_V_I[k].conjugate() * q_V_I[k + 1];
      const Eigen::Vector3d r = core::LogSO3(E);
      const Eigen::Matrix3d A =
          core::RightJacobianInverseSO3(r) * E.toRotationMatrix().transpose() * pre.dR_dbg();
      AtA += A.transpose() * A;
      Atr += A.transpose() * r;
    }
    bg += AtA.ldlt().solve(Atr);
  }
  return bg;
}

namespace {

struct LinearSolution {
  Eigen::VectorXd x;
  Eigen::MatrixXd covariance;  // (A^T A)^-1 times the residual variance per row
};

// Solves the velocity / gravity / scale system. Columns: v_0..v_{N-1} (3 each), then either g
// (3) or the gravity tangent w (2) when `gravity_basis` is given (g = g0 + B w), then s if
// estimated, then the accel bias correction if weighted.
LinearSolution SolveVelocityGravityScale(
    const std::vector<Eigen::Matrix3d>& R, const std::vector<Eigen::Vector3d>& c,
    const Eigen::Vector3d& t_I_C, const std::vector<ImuPreintegration>& pre,
    const Eigen::Vector3d& bg, bool estimate_scale, const Eigen::Vector3d* g0,
    const Eigen::Matrix<double, 3, 2>* gravity_basis, double accel_bias_weight) {
  const int N = static_cast<int>(R.size());
  const int n_g = gravity_basis != nullptr ? 2 : 3;
  const int col_g = 3 * N;
  const int col_s = col_g + n_g;
  const int col_ba = col_s + (estimate_scale ? 1 : 0);
  const bool with_ba = accel_bias_weight > 0.0;
  const int cols = col_ba + (with_ba ? 3 : 0);
  const int rows = 6 * (N - 1) + (with_ba ? 3 : 0);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, cols);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
  for (int i = 0; i + 1 < N; ++i) {
    const int j = i + 1;
    const ImuPreintegration& p = pre[i];
    const double dt = p.dt_s();
    const Eigen::Vector3d ba = p.linearization_accel_bias();
    const Eigen::Matrix3d Rt = R[i].transpose();
    const Eigen::Vector3d dc = c[j] - c[i];
    // Position rows: R_i^T (s dc - v_i dt - 1/2 g dt^2) = dp + R_i^T (R_j - R_i) t_I_C.
    const int rp = 6 * i;
    Eigen::Vector3d rhs_p = p.CorrectedDeltaP(bg, ba) + Rt * (R[j] - R[i]) * t_I_C;
    A.block<3, 3>(rp, 3 * i) = -Rt * dt;
    const Eigen::Matrix3d G_p = -0.5 * Rt * dt * dt;
    // Velocity rows: R_i^T (v_j - v_i - g dt) = dv.
    const int rv = rp + 3;
    Eigen::Vector3d rhs_v = p.CorrectedDeltaV(bg, ba);
    A.block<3, 3>(rv, 3 * i) = -Rt;
    A.block<3, 3>(rv, 3 * j) = Rt;
    const Eigen::Matrix3d G_v = -Rt * dt;
    if (gravity_basis != nullptr) {
      A.block<3, 2>(rp, col_g) = G_p * *gravity_basis;
      A.block<3, 2>(rv, col_g) = G_v * *gravity_basis;
      rhs_p -= G_p * *g0;
      rhs_v -= G_v * *g0;
    } else {
      A.block<3, 3>(rp, col_g) = G_p;
      A.block<3, 3>(rv, col_g) = G_v;
    }
    if (estimate_scale) {
      A.block<3, 1>(rp, col_s) = Rt * dc;
    } else {
      rhs_p -= Rt * dc;
    }
    if (with_ba) {
      // dp(ba + d) = dp + dp_dba d: the bias correction moves to the left-hand side.
      A.block<3, 3>(rp, col_ba) = -p.dp_dba();
      A.block<3, 3>(rv, col_ba) = -p.dv_dba();
    }
    b.segment<3>(rp) = rhs_p;
    b.segment<3>(rv) = rhs_v;
  }
  if (with_ba) {
    // A zero-mean prior keeps the bias from absorbing what the short window cannot separate.
    A.block<3, 3>(rows - 3, col_ba) = accel_bias_weight * Eigen::Matrix3d::Identity();
  }
  LinearSolution out;
  out.x = A.colPivHouseholderQr().solve(b);
  const double dof = std::max(1, rows - cols);
  const double variance = (A * out.x - b).squaredNorm() / dof;
  out.covariance =
      (A.transpose() * A).ldlt().solve(Eigen::MatrixXd::Identity(cols, cols)) * variance;
  return out;
}

}  // namespace

AlignmentResult AlignVisualInertial(const std::vector<core::SE3>& T_V_C, const core::SE3& T_I_C,
                                    const std::vector<ImuPreintegration>& preintegrations,
                                    double gravity_mps2, const AlignmentOptions& options) {
  AlignmentResult result;
  const int N = static_cast<int>(T_V_C.size());
  LONGMAP_CHECK(N >= 3 && static_cast<int>(preintegrations.size()) == N - 1,
                "AlignVisualInertial: needs >= 3 frames and one preintegration per pair");
  const core::SE3 T_C_I = T_I_C.Inverse();
  std::vector<Eigen::Quaterniond> q_V_I(N);
  std::vector<Eigen::Matrix3d> R(N);
  std::vector<Eigen::Vector3d> c(N);
  for (int k = 0; k < N; ++k) {
    q_V_I[k] = (T_V_C[k].q() * T_C_I.q()).normalized();
    R[k] = q_V_I[k].toRotationMatrix();
    c[k] = T_V_C[k].t();
  }
  result.gyro_bias = EstimateGyroBias(q_V_I, preintegrations);
  const Eigen::Vector3d& bg = result.gyro_bias;

  LinearSolution solution = SolveVelocityGravityScale(
      R, c, T_I_C.t(), preintegrations, bg, options.estimate_scale, nullptr, nullptr, 0.0);
  Eigen::VectorXd x = solution.x;
  Eigen::Vector3d g = x.segment<3>(3 * N);
  double s = options.estimate_scale ? x[3 * N + 3] : 1.0;
  if (!g.allFinite() ||
      std::abs(g.norm() - gravity_mps2) > options.max_gravity_error * gravity_mps2 ||
      !(s > options.min_scale)) {
    return result;
  }
  for (int it = 0; it < options.gravity_refinement_iterations; ++it) {
    const Eigen::Vector3d n = g.normalized();
    // Any two unit vectors orthogonal to n span the sphere's tangent plane there.
    const Eigen::Vector3d helper =
        std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    Eigen::Matrix<double, 3, 2> B;
    B.col(0) = n.cross(helper).normalized();
    B.col(1) = n.cross(B.col(0));
    const Eigen::Vector3d g0 = gravity_mps2 * n;
    solution =
        SolveVelocityGravityScale(R, c, T_I_C.t(), preintegrations, bg, options.estimate_scale, &g0,
                                  &B, options.accel_bias_weight);
    x = solution.x;
    g = (g0 + B * x.segment<2>(3 * N)).normalized() * gravity_mps2;
    s = options.estimate_scale ? x[3 * N + 2] : 1.0;
  }
  if (!(s > options.min_scale) || !x.allFinite()) return result;
  const Eigen::Vector3d ba =
      preintegrations.front().linearization_accel_bias() +
      (options.accel_bias_weight > 0.0 && options.gravity_refinement_iterations > 0
           ? Eigen::Vector3d(x.tail<3>())
           : Eigen::Vector3d::Zero());
  result.accel_bias = ba;
  result.scale = s;
  if (options.estimate_scale) {
    const int col_s = 3 * N + (options.gravity_refinement_iterations > 0 ? 2 : 3);
    result.scale_relative_sigma = std::sqrt(std::max(0.0, solution.covariance(col_s, col_s))) / s;
    if (result.scale_relative_sigma > options.max_scale_relative_sigma) return result;
  }
  result.g_V = g;
  result.v_V.resize(N);
  for (int k = 0; k < N; ++k) result.v_V[k] = x.segment<3>(3 * k);

  // R_M_V takes g_V onto -z; then the yaw of the first body is removed.
  const Eigen::Quaterniond q_tilt =
      Eigen::Quaterniond::FromTwoVectors(g, -Eigen::Vector3d::UnitZ());
  const double yaw0 = core::YawOf((q_tilt * q_V_I[0]).toRotationMatrix());
  const Eigen::Quaterniond q_M_V =
      (Eigen::Quaterniond(core::RotationZ(-yaw0)) * q_tilt).normalized();
  std::vector<Eigen::Vector3d> p_V(N);
  for (int k = 0; k < N; ++k) p_V[k] = s * c[k] - R[k] * T_I_C.t();
  result.T_M_V = core::SE3(q_M_V, -(q_M_V * p_V[0]));
  result.states_M.resize(N);
  for (int k = 0; k < N; ++k) {
    NavState& st = result.states_M[k];
    st.T_M_I = core::SE3(q_M_V * q_V_I[k], result.T_M_V * p_V[k]);
    st.v_M = q_M_V * result.v_V[k];
    st.gyro_bias = bg;
    st.accel_bias = ba;
  }
  result.ok = true;
  return result;
}

}  // namespace longmap::vio

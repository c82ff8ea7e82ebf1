#include "shared/vio/imu_preintegration.h"

#include <string>

#include <Eigen/Cholesky>

#include "shared/core/check.h"
#include "shared/core/so3.h"

namespace longmap::vio {

using core::ExpSO3;
using core::Hat;
using core::LogSO3;
using core::RightJacobianInverseSO3;
using core::RightJacobianSO3;

ImuPreintegration::ImuPreintegration(const Eigen::Vector3d& gyro_bias,
                                     const Eigen::Vector3d& accel_bias,
                                     const sensors::ImuNoise& noise)
    : noise_(noise), gyro_bias_(gyro_bias), accel_bias_(accel_bias) {}

void ImuPreintegration::Integrate(const sensors::ImuSample& sample, double dt) {
  LONGMAP_CHECK(dt >= 0.0, "negative IMU integration step");
  if (dt == 0.0) return;
  const Eigen::Vector3d w = sample.gyro_radps - gyro_bias_;
  const Eigen::Vector3d a = sample.accel_mps2 - accel_bias_;
  const Eigen::Matrix3d dR = delta_q_.toRotationMatrix();  // dR_ik, before this step
  const Eigen::Matrix3d a_hat = Hat(a);
  const Eigen::Vector3d phi = w * dt;
  const Eigen::Quaterniond step_q = ExpSO3(phi);
  const Eigen::Matrix3d step_R = step_q.toRotationMatrix();
  const Eigen::Matrix3d Jr = RightJacobianSO3(phi);

  // Covariance of [dphi, dv, dp]: Sigma <- A Sigma A^T + B_g Q_g B_g^T + B_a Q_a B_a^T, with the
  // discrete noise Q = density^2 / dt (Forster eq. 62-63).
  Matrix9d A = Matrix9d::Identity();
  A.block<3, 3>(0, 0) = step_R.transpose();
  A.block<3, 3>(3, 0) = -dR * a_hat * dt;
  A.block<3, 3>(6, 0) = -0.5 * dR * a_hat * dt * dt;
  A.block<3, 3>(6, 3) = Eigen::Matrix3d::Identity() * dt;
  Eigen::Matrix<double, 9, 3> B_g = Eigen::Matrix<double, 9, 3>::Zero();
  B_g.block<3, 3>(0, 0) = Jr * dt;
  Eigen::Matrix<double, 9, 3> B_a = Eigen::Matrix<double, 9, 3>::Zero();
  B_a.block<3, 3>(3, 0) = dR * dt;
  B_a.block<3, 3>(6, 0) = 0.5 * dR * dt * dt;
  const double q_g = noise_.gyro_noise_density * noise_.gyro_noise_density / dt;
  const double q_a = noise_.accel_noise_density * noise_.accel_noise_density / dt;
  covariance_ = A * covariance_ * A.transpose() + q_g * B_g * B_g.transpose() +
                q_a * B_a * B_a.transpose();

  // Bias Jacobians (Forster appendix B), from the values before this step.
  dp_dba_ += dv_dba_ * dt - 0.5 * dR * dt * dt;
  dp_dbg_ += dv_dbg_ * dt - 0.5 * dR * a_hat * dR_dbg_ * dt * dt;
  dv_dba_ -= dR * dt;
  dv_dbg_ -= dR * a_hat * dR_dbg_ * dt;
  dR_dbg_ = step_R.transpose() * dR_dbg_ - Jr * dt;

  // The preintegrated terms themselves.
  delta_p_ += delta_v_ * dt + 0.5 * dR * a * dt * dt;
  delta_v_ += dR * a * dt;
  delta_q_ = (delta_q_ * step_q).normalized();
  dt_s_ += dt;
}

void ImuPreintegration::IntegrateRange(const std::vector<sensors::ImuSample>& samples,
                                       core::TimeNs t_start_ns, core::TimeNs t_end_ns) {
  LONGMAP_CHECK(t_end_ns >= t_start_ns, "IntegrateRange: end before start");
  for (size_t k = 0; k < samples.size(); ++k) {
    const core::TimeNs begin = k == 0 ? t_start_ns : std::max(samples[k].t_ns, t_start_ns);
    const core::TimeNs end =
        k + 1 < samples.size() ? std::min(samples[k + 1].t_ns, t_end_ns) : t_end_ns;
    if (end > begin) Integrate(samples[k], core::NsToSeconds(end - begin));
  }
}

Eigen::Quaterniond ImuPreintegration::CorrectedDeltaQ(const Eigen::Vector3d& gyro_bias) const {
  return (delta_q_ * ExpSO3(dR_dbg_ * (gyro_bias - gyro_bias_))).normalized();
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaV(const Eigen::Vector3d& gyro_bias,
                                                   const Eigen::Vector3d& accel_bias) const {
  return delta_v_ + dv_dbg_ * (gyro_bias - gyro_bias_) + dv_dba_ * (accel_bias - accel_bias_);
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaP(const Eigen::Vector3d& gyro_bias,
                                                   const Eigen::Vector3d& accel_bias) const {
  return delta_p_ + dp_dbg_ * (gyro_bias - gyro_bias_) + dp_dba_ * (accel_bias - accel_bias_);
}

NavState ImuPreintegration::Predict(const NavState& i, const Eigen::Vector3d& g_M) const {
  const double dt = dt_s_;
  const Eigen::Quaterniond& q_i = i.T_M_I.q();
  NavState j = i;
  const Eigen::Vector3d p_j = i.T_M_I.t() + i.v_M * dt + 0.5 * g_M * dt * dt +
                              q_i * CorrectedDeltaP(i.gyro_bias, i.accel_bias);
  j.v_M = i.v_M + g_M * dt + q_i * CorrectedDeltaV(i.gyro_bias, i.accel_bias);
  j.T_M_I = core::SE3(q_i * CorrectedDeltaQ(i.gyro_bias), p_j);
  return j;
}

Vector15d ImuPreintegration::Residual(const NavState& i, const NavState& j,
                                      const Eigen::Vector3d& g_M, Matrix15d* J_i,
                                      Matrix15d* J_j) const {
  // Residual rows: R 0, v 3, p 6, bg 9, ba 12. Error-state columns: p 0, phi 3, v 6, bg 9, ba 12.
  const double dt = dt_s_;
  const Eigen::Matrix3d R_i = i.T_M_I.R();
  const Eigen::Matrix3d R_j = j.T_M_I.R();
  const Eigen::Matrix3d Rt_i = R_i.transpose();
  const Eigen::Vector3d dbg = i.gyro_bias - gyro_bias_;
  const Eigen::Quaterniond dq_corrected = CorrectedDeltaQ(i.gyro_bias);
  const Eigen::Vector3d v_term = j.v_M - i.v_M - g_M * dt;
  const Eigen::Vector3d p_term = j.T_M_I.t() - i.T_M_I.t() - i.v_M * dt - 0.5 * g_M * dt * dt;

  Vector15d r;
  const Eigen::Quaterniond q_error = dq_corrected.conjugate() * i.T_M_I.q().conjugate() * j.T_M_I.q();
  const Eigen::Vector3d r_R = LogSO3(q_error);
  r.segment<3>(0) = r_R;
  r.segment<3>(3) = Rt_i * v_term - CorrectedDeltaV(i.gyro_bias, i.accel_bias);
  r.segment<3>(6) = Rt_i * p_term - CorrectedDeltaP(i.gyro_bias, i.accel_bias);
  r.segment<3>(9) = j.gyro_bias - i.gyro_bias;
  r.segment<3>(12) = j.accel_bias - i.accel_bias;

  if (J_i == nullptr && J_j == nullptr) return r;
  const Eigen::Matrix3d Jr_inv = RightJacobianInverseSO3(r_R);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  if (J_i != nullptr) {
    Matrix15d& J = *J_i;
    J.setZero();
    // r_R: Log(dRc^T Exp(-dphi) R_i^T R_j) ~= r_R - Jr^-1(r_R) R_j^T R_i dphi, and the bias
    // correction Exp(dR_dbg (dbg + d)) ~= Exp(dR_dbg dbg) Exp(Jr(dR_dbg dbg) dR_dbg d).
    J.block<3, 3>(0, 3) = -Jr_inv * R_j.transpose() * R_i;
    J.block<3, 3>(0, 9) = -Jr_inv * q_error.toRotationMatrix().transpose() *
                          RightJacobianSO3(dR_dbg_ * dbg) * dR_dbg_;
    // (R_i Exp(dphi))^T x ~= R_i^T x + Hat(R_i^T x) dphi.
    J.block<3, 3>(3, 3) = Hat(Rt_i * v_term);
    J.block<3, 3>(3, 6) = -Rt_i;
    J.block<3, 3>(3, 9) = -dv_dbg_;
    J.block<3, 3>(3, 12) = -dv_dba_;
    J.block<3, 3>(6, 0) = -Rt_i;
    J.block<3, 3>(6, 3) = Hat(Rt_i * p_term);
    J.block<3, 3>(6, 6) = -Rt_i * dt;
    J.block<3, 3>(6, 9) = -dp_dbg_;
    J.block<3, 3>(6, 12) = -dp_dba_;
    J.block<3, 3>(9, 9) = -I;
    J.block<3, 3>(12, 12) = -I;
  }
  if (J_j != nullptr) {
    Matrix15d& J = *J_j;
    J.setZero();
    J.block<3, 3>(0, 3) = Jr_inv;  // Log(E Exp(dphi)) ~= r_R + Jr^-1(r_R) dphi
    J.block<3, 3>(3, 6) = Rt_i;
    J.block<3, 3>(6, 0) = Rt_i;
    J.block<3, 3>(9, 9) = I;
    J.block<3, 3>(12, 12) = I;
  }
  return r;
}

Matrix15d ImuPreintegration::Information() const {
  LONGMAP_CHECK(dt_s_ > 0.0, "Information() of an empty preintegration");
  Matrix15d covariance = Matrix15d::Zero();
  covariance.topLeftCorner<9, 9>() = covariance_;
  const double rw_g = noise_.gyro_random_walk * noise_.gyro_random_walk * dt_s_;
  const double rw_a = noise_.accel_random_walk * noise_.accel_random_walk * dt_s_;
  covariance.block<3, 3>(9, 9) = Eigen::Matrix3d::Identity() * rw_g;
  covariance.block<3, 3>(12, 12) = Eigen::Matrix3d::Identity() * rw_a;
  return covariance.ldlt().solve(Matrix15d::Identity());
}

core::Expected<Matrix15d> ImuPreintegration::SqrtInformation() const {
  const auto unusable = [&](const std::string& why) {
    return core::InvalidArgument("IMU preintegration over " + std::to_string(dt_s_) +
                                    " s: " + why);
  };
  if (!(dt_s_ > 0.0)) return unusable("empty");
  const Matrix15d information = Information();
  if (!information.allFinite()) return unusable("non-finite information");
  // Symmetrize first: the LDLT inverse is symmetric only to round-off.
  const Eigen::LLT<Matrix15d> llt(0.5 * (information + information.transpose()));
  const Matrix15d U = llt.matrixU();
  if (llt.info() != Eigen::Success || !U.allFinite()) {
    return unusable("information not positive definite (a single IMU sample over the span?)");
  }
  return U;
}

}  // namespace longmap::vio

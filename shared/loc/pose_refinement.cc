#include "shared/loc/pose_refinement.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "shared/core/so3.h"

namespace longmap::loc {

Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& f) {
  const Eigen::Vector3d helper =
      std::abs(f.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> basis;
  basis.col(0) = f.cross(helper).normalized();
  basis.col(1) = f.cross(basis.col(0));
  return basis;
}

bool BearingResidual(const core::SE3& T_G_C, const Eigen::Matrix<double, 3, 2>& basis,
                     const Eigen::Vector3d& p_G, Eigen::Vector2d* r,
                     Eigen::Matrix<double, 2, 6>* J) {
  const Eigen::Vector3d p_C = T_G_C.Inverse() * p_G;
  const double norm = p_C.norm();
  if (!(norm > 0.0)) return false;
  const Eigen::Vector3d n = p_C / norm;
  *r = basis.transpose() * n;
  if (J != nullptr) {
    const Eigen::Matrix<double, 2, 3> d_r_d_p =
        basis.transpose() * (Eigen::Matrix3d::Identity() - n * n.transpose()) / norm;
    J->leftCols<3>() = -d_r_d_p;
    J->rightCols<3>() = d_r_d_p * core::Hat(p_C);
  }
  return true;
}

PoseRefinementResult RefinePose(const core::SE3& T_G_C_init,
                                std::span<const Eigen::Vector3d> bearings_C,
                                std::span<const Eigen::Vector3d> points_G,
                                std::span<const uint32_t> indices,
                                const PoseRefinementOptions& options) {
  std::vector<Eigen::Matrix<double, 3, 2>> bases;
  bases.reserve(indices.size());
  for (uint32_t i : indices) bases.push_back(TangentBasis(bearings_C[i]));

  // Normal equations at pose T; returns the cost.
  auto linearize = [&](const core::SE3& T, core::Matrix6d* H, core::Vector6d* g) {
    double cost = 0.0;
    if (H != nullptr) H->setZero();
    if (g != nullptr) g->setZero();
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 6> J;
    for (size_t k = 0; k < indices.size(); ++k) {
      if (!BearingResidual(T, bases[k], points_G[indices[k]], &r, H != nullptr ? &J : nullptr)) continue;
      cost += r.squaredNorm();
      if (H != nullptr) {
        H->noalias() += J.transpose() * J;
        g->noalias() += J.transpose() * r;
      }
    }
    return cost;
  };

  PoseRefinementResult result;
  result.T_G_C = T_G_C_init;
  core::Matrix6d H;
  core::Vector6d g;
  double cost = linearize(result.T_G_C, &H, &g);
  result.initial_cost = cost;
  double mu = 1e-4 * std::max(1e-12, H.diagonal().maxCoeff());
  for (int it = 0; it < options.max_iterations; ++it) {
    result.iterations = it + 1;
    core::Matrix6d damped = H;
    damped.diagonal().array() += mu;
    const core::Vector6d xi = damped.ldlt().solve(-g);
    if (!xi.allFinite()) break;
    const core::SE3 candidate = result.T_G_C * core::SE3::Exp(xi);
    const double new_cost = linearize(candidate, nullptr, nullptr);
    if (new_cost < cost) {
      result.T_G_C = candidate;
      cost = linearize(result.T_G_C, &H, &g);
      mu = std::max(mu * 0.3, 1e-12);
      if (xi.norm() < options.min_step) break;
    } else {
      mu *= 10.0;
      if (xi.norm() < options.min_step) break;
    }
  }
  result.final_cost = cost;
  const Eigen::LDLT<core::Matrix6d> ldlt(H);
  if (ldlt.info() == Eigen::Success && ldlt.isPositive() && ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff()) {
    const double sigma2 = options.bearing_sigma_rad * options.bearing_sigma_rad;
    result.covariance = sigma2 * ldlt.solve(core::Matrix6d::Identity());
    result.covariance_valid = result.covariance.allFinite();
  }
  return result;
}

}  // namespace longmap::loc

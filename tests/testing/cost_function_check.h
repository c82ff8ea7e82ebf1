#pragma once

// JacobianMatches (jacobian_check.h) for a whole ceres::CostFunction whose parameter blocks are
// poses (shared/vio/pose_manifold.h) or plain vectors: each block's tangent Jacobian, the ambient
// one from Evaluate times PosePlusJacobian for a pose (as Ceres' solver forms it), against central
// differences of the residual with that block moved by PoseManifold::Plus (poses) or + (vectors),
// so the right-perturbation convention is tested as well as the formula.
//
// Header-only on purpose: longmap_testing links core only, and the tests that include this
// already link vio and Ceres.

#include <vector>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>
#include <Eigen/Core>

#include "shared/vio/pose_manifold.h"
#include "tests/testing/jacobian_check.h"

namespace longmap::testing {

inline std::vector<double> ToVector(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

// Adds a gtest failure per block whose Jacobian disagrees (naming the block), or when Evaluate
// fails. Returns the ambient (row-major) Jacobians it evaluated, one per block, for further
// checks; empty when Evaluate failed.
inline std::vector<vio::RowMajorJacobian> ExpectCostFunctionJacobiansMatch(
    const ceres::CostFunction& cost, const std::vector<std::vector<double>>& params,
    const std::vector<bool>& is_pose, double abs_tol, double rel_tol) {
  const vio::PoseManifold pose_manifold;
  const int rows = cost.num_residuals();
  const size_t nb = params.size();
  std::vector<const double*> ptrs(nb);
  for (size_t i = 0; i < nb; ++i) ptrs[i] = params[i].data();
  std::vector<vio::RowMajorJacobian> J(nb);
  std::vector<double*> jac_ptrs(nb);
  for (size_t i = 0; i < nb; ++i) {
    J[i].resize(rows, static_cast<int>(params[i].size()));
    jac_ptrs[i] = J[i].data();
  }
  Eigen::VectorXd r(rows);
  if (!cost.Evaluate(ptrs.data(), r.data(), jac_ptrs.data())) {
    ADD_FAILURE() << "the cost function refused to evaluate at the given parameters";
    return {};
  }
  for (size_t i = 0; i < nb; ++i) {
    const Eigen::MatrixXd J_tangent =
        is_pose[i] ? Eigen::MatrixXd(J[i] * vio::PosePlusJacobian(params[i].data()))
                   : Eigen::MatrixXd(J[i]);
    const VectorFunction f = [&, i](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      std::vector<double> moved = params[i];
      if (is_pose[i]) {
        pose_manifold.Plus(params[i].data(), d.data(), moved.data());
      } else {
        for (int k = 0; k < d.size(); ++k) moved[k] += d[k];
      }
      std::vector<const double*> p = ptrs;
      p[i] = moved.data();
      Eigen::VectorXd out(rows);
      EXPECT_TRUE(cost.Evaluate(p.data(), out.data(), nullptr));
      return out;
    };
    EXPECT_TRUE(
        JacobianMatches(J_tangent, f, Eigen::VectorXd::Zero(J_tangent.cols()), abs_tol, rel_tol))
        << "parameter block " << i;
  }
  return J;
}

}  // namespace longmap::testing

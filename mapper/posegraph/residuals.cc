#include "mapper/posegraph/residuals.h"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace longmap::posegraph {

core::Vector6d Residual3d(const core::SE3& T_i, const core::SE3& T_j, const core::SE3& Z_i_j,
                          core::Matrix6d* J_i, core::Matrix6d* J_j) {
  const core::SE3 T_i_j = T_i.Inverse() * T_j;
  const core::Vector6d r = (Z_i_j.Inverse() * T_i_j).Log();
  if (J_i == nullptr && J_j == nullptr) return r;
  const core::Matrix6d Jr_inv = core::RightJacobianInverseSE3(r);
  if (J_j != nullptr) {
    *J_j = Jr_inv;
    J_j->leftCols<3>() = Jr_inv.leftCols<3>() * T_j.R().transpose();
  }
  if (J_i != nullptr) {
    core::Matrix6d M = -Jr_inv * T_i_j.Inverse().Adjoint();
    M.leftCols<3>() = M.leftCols<3>() * T_i.R().transpose();
    *J_i = M;
  }
  return r;
}

Eigen::Vector3d Residual2d(const Eigen::Vector3d& x_i, const Eigen::Vector3d& x_j,
                           const Pose2& Z_i_j, Eigen::Matrix3d* J_i, Eigen::Matrix3d* J_j) {
  const Eigen::Matrix2d Rz_T = Z_i_j.R().transpose();
  const Eigen::Matrix2d Ri_T = Pose2::Rotation(x_i.z()).transpose();
  const Eigen::Vector2d dt = x_j.head<2>() - x_i.head<2>();
  Eigen::Vector3d r;
  r.head<2>() = Rz_T * (Ri_T * dt - Z_i_j.t);
  r.z() = WrapAngle(x_j.z() - x_i.z() - Z_i_j.theta_rad);
  const Eigen::Matrix2d D = Rz_T * Ri_T;
  if (J_i != nullptr) {
    const double s = std::sin(x_i.z()), c = std::cos(x_i.z());
    const Eigen::Matrix2d dRi_T = (Eigen::Matrix2d() << -s, c, -c, -s).finished();
    J_i->setZero();
    J_i->topLeftCorner<2, 2>() = -D;
    J_i->block<2, 1>(0, 2) = Rz_T * dRi_T * dt;
    (*J_i)(2, 2) = -1.0;
  }
  if (J_j != nullptr) {
    J_j->setZero();
    J_j->topLeftCorner<2, 2>() = D;
    (*J_j)(2, 2) = 1.0;
  }
  return r;
}

Eigen::VectorXd EdgeResidual(const PoseGraph& graph, const PoseGraphEdge& edge) {
  const core::SE3& T_i = graph.Pose(edge.from);
  const core::SE3& T_j = graph.Pose(edge.to);
  if (graph.dimension == GraphDimension::k3d) return Residual3d(T_i, T_j, edge.T_from_to);
  return Residual2d(Pose2::FromSE3(T_i).Vector(), Pose2::FromSE3(T_j).Vector(),
                    Pose2::FromSE3(edge.T_from_to));
}

double EdgeCost(const PoseGraph& graph, const PoseGraphEdge& edge) {
  const Eigen::VectorXd r = EdgeResidual(graph, edge);
  if (graph.dimension == GraphDimension::k3d) return 0.5 * r.dot(edge.information * r);
  return 0.5 * r.dot(PlanarBlock(edge.information) * r);
}

double PoseGraphCost(const PoseGraph& graph) {
  double cost = 0.0;
  for (const PoseGraphEdge& edge : graph.edges) cost += EdgeCost(graph, edge);
  return cost;
}

Eigen::MatrixXd SquareRootInformation(const Eigen::MatrixXd& information) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(information);
  const Eigen::VectorXd sqrt_values = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return sqrt_values.asDiagonal() * eigen.eigenvectors().transpose();
}

}  // namespace longmap::posegraph

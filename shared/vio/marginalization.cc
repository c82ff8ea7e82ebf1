#include "shared/vio/marginalization.h"

#include <algorithm>
#include <map>
#include <set>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "shared/core/check.h"
#include "shared/core/so3.h"
#include "shared/vio/pose_manifold.h"

namespace longmap::vio {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// (x (-) x0) for one block and d(x (-) x0) / d(tangent perturbation of x): I for Euclidean
// blocks; for poses [p - p0, Log(q0^-1 q)] with d Log(q0^-1 q Exp(d)) / d d = Jr^-1(Log(q0^-1 q)).
void BlockDifference(const StateBlock& block, const double* x, const Eigen::VectorXd& x0,
                     Eigen::Ref<Eigen::VectorXd> dx, Eigen::MatrixXd* J_minus) {
  if (!block.is_pose) {
    dx = Eigen::Map<const Eigen::VectorXd>(x, block.size) - x0;
    if (J_minus != nullptr) J_minus->setIdentity(block.size, block.size);
    return;
  }
  const Eigen::Map<const Eigen::Quaterniond> q(x + 3);
  const Eigen::Map<const Eigen::Quaterniond> q0(x0.data() + 3);
  dx.head<3>() = Eigen::Map<const Eigen::Vector3d>(x) - x0.head<3>();
  const Eigen::Vector3d dphi = core::LogSO3(q0.conjugate() * q);
  dx.tail<3>() = dphi;
  if (J_minus != nullptr) {
    J_minus->setIdentity(6, 6);
    J_minus->bottomRightCorner<3, 3>() = core::RightJacobianInverseSO3(dphi);
  }
}

// Pseudo-inverse of a symmetric positive semi-definite matrix, eigenvalues below
// relative_threshold * max dropped.
Eigen::MatrixXd SymmetricPseudoInverse(const Eigen::MatrixXd& A, double relative_threshold) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (A + A.transpose()));
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double threshold = relative_threshold * std::max(lambda.maxCoeff(), 0.0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(lambda.size());
  for (int k = 0; k < lambda.size(); ++k) {
    if (lambda[k] > threshold && lambda[k] > 0.0) inv[k] = 1.0 / lambda[k];
  }
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

LinearPrior::LinearPrior(std::vector<StateBlock> blocks, Eigen::MatrixXd sqrt_information,
                         Eigen::VectorXd r0)
    : blocks_(std::move(blocks)),
      sqrt_information_(std::move(sqrt_information)),
      r0_(std::move(r0)) {
  int tangent = 0;
  for (const StateBlock& b : blocks_) {
    LONGMAP_CHECK(b.data != nullptr && b.size == (b.is_pose ? 7 : b.size) && b.size > 0,
                  "LinearPrior: bad block");
    x0_.push_back(Eigen::Map<const Eigen::VectorXd>(b.data, b.size));
    mutable_parameter_block_sizes()->push_back(b.size);
    tangent += b.tangent_size();
  }
  LONGMAP_CHECK(sqrt_information_.cols() == tangent, "LinearPrior: Jacobian columns");
  LONGMAP_CHECK(sqrt_information_.rows() == r0_.size() && r0_.size() > 0,
                "LinearPrior: residual size");
  set_num_residuals(static_cast<int>(r0_.size()));
}

std::vector<double*> LinearPrior::BlockPointers() const {
  std::vector<double*> out;
  for (const StateBlock& b : blocks_) out.push_back(b.data);
  return out;
}

bool LinearPrior::Evaluate(double const* const* parameters, double* residuals,
                           double** jacobians) const {
  const int rows = static_cast<int>(r0_.size());
  Eigen::VectorXd dx(sqrt_information_.cols());
  std::vector<Eigen::MatrixXd> J_minus(blocks_.size());
  int offset = 0;
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const int t = blocks_[i].tangent_size();
    BlockDifference(blocks_[i], parameters[i], x0_[i], dx.segment(offset, t),
                    jacobians != nullptr ? &J_minus[i] : nullptr);
    offset += t;
  }
  Eigen::Map<Eigen::VectorXd>{residuals, rows} = r0_ + sqrt_information_ * dx;
  if (jacobians == nullptr) return true;
  offset = 0;
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const StateBlock& b = blocks_[i];
    const int t = b.tangent_size();
    if (jacobians[i] != nullptr) {
      const Eigen::MatrixXd J_tangent = sqrt_information_.middleCols(offset, t) * J_minus[i];
      Eigen::Map<RowMajorMatrix> out(jacobians[i], rows, b.size);
      out = b.is_pose ? Eigen::MatrixXd(J_tangent * PosePlusJacobianPseudoInverse(parameters[i]))
                      : J_tangent;
    }
    offset += t;
  }
  return true;
}

void Marginalizer::AddTerm(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                           std::vector<StateBlock> blocks) {
  LONGMAP_CHECK(cost != nullptr, "Marginalizer: null cost");
  LONGMAP_CHECK(blocks.size() == cost->parameter_block_sizes().size(),
                "Marginalizer: block count differs from the cost function's");
  terms_.push_back({cost, loss, std::move(blocks)});
}

std::unique_ptr<LinearPrior> Marginalizer::Marginalize(
    const std::vector<double*>& to_marginalize) const {
  const std::set<double*> marginalized(to_marginalize.begin(), to_marginalize.end());
  // Order: scalar marginalized blocks, other marginalized blocks, kept blocks (first seen first).
  std::vector<StateBlock> scalar, dense, kept;
  std::set<double*> seen;
  for (const Term& term : terms_) {
    for (const StateBlock& b : term.blocks) {
      if (!seen.insert(b.data).second) continue;
      if (!marginalized.count(b.data)) {
        kept.push_back(b);
      } else if (b.tangent_size() == 1) {
        scalar.push_back(b);
      } else {
        dense.push_back(b);
      }
    }
  }
  if (kept.empty()) return nullptr;
  std::map<double*, int> offset;
  int n = 0;
  for (const auto* group : {&scalar, &dense, &kept}) {
    for (const StateBlock& b : *group) {
      offset[b.data] = n;
      n += b.tangent_size();
    }
  }
  const int n_scalar = static_cast<int>(scalar.size());
  int n_dense = 0;
  for (const StateBlock& b : dense) n_dense += b.tangent_size();
  const int n_kept = n - n_scalar - n_dense;

  // H = sum J^T J and b = sum J^T r over the terms, in tangent coordinates, with the robust loss
  // applied as Ceres does for rho'' <= 0 (Huber, Cauchy): r and J scaled by sqrt(rho'(|r|^2)).
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (const Term& term : terms_) {
    const int rows = term.cost->num_residuals();
    const size_t nb = term.blocks.size();
    Eigen::VectorXd r(rows);
    std::vector<RowMajorMatrix> J_ambient(nb);
    std::vector<double*> jac_ptrs(nb);
    std::vector<const double*> params(nb);
    for (size_t i = 0; i < nb; ++i) {
      J_ambient[i].resize(rows, term.blocks[i].size);
      jac_ptrs[i] = J_ambient[i].data();
      params[i] = term.blocks[i].data;
    }
    LONGMAP_CHECK(term.cost->Evaluate(params.data(), r.data(), jac_ptrs.data()),
                  "Marginalizer: a term failed to evaluate at the current estimate");
    std::vector<Eigen::MatrixXd> J(nb);
    double scale = 1.0;
    if (term.loss != nullptr) {
      double rho[3];
      term.loss->Evaluate(r.squaredNorm(), rho);
      scale = std::sqrt(std::max(rho[1], 0.0));
    }
    r *= scale;
    for (size_t i = 0; i < nb; ++i) {
      J[i] = term.blocks[i].is_pose ? Eigen::MatrixXd(J_ambient[i] * PosePlusJacobian(params[i]))
                                    : Eigen::MatrixXd(J_ambient[i]);
      J[i] *= scale;
    }
    for (size_t i = 0; i < nb; ++i) {
      const int oi = offset.at(term.blocks[i].data);
      const int ti = term.blocks[i].tangent_size();
      g.segment(oi, ti) += J[i].transpose() * r;
      for (size_t j = 0; j < nb; ++j) {
        const int oj = offset.at(term.blocks[j].data);
        H.block(oi, oj, ti, term.blocks[j].tangent_size()) += J[i].transpose() * J[j];
      }
    }
  }

  // Step 1: the scalar blocks. If two of them share a term after all, H_ss is not diagonal and
  // they join the dense elimination instead.
  int n_diag = n_scalar;
  const Eigen::MatrixXd H_ss = H.topLeftCorner(n_scalar, n_scalar);
  if (n_scalar > 0 &&
      (H_ss - Eigen::MatrixXd(H_ss.diagonal().asDiagonal())).cwiseAbs().maxCoeff() > 0.0) {
    n_diag = 0;
  }
  const int n_rest = n - n_diag;
  Eigen::MatrixXd H_rest = H.bottomRightCorner(n_rest, n_rest);
  Eigen::VectorXd g_rest = g.tail(n_rest);
  if (n_diag > 0) {
    const double max_diag = H.diagonal().head(n_diag).maxCoeff();
    Eigen::VectorXd d_inv = Eigen::VectorXd::Zero(n_diag);
    for (int k = 0; k < n_diag; ++k) {
      const double d = H(k, k);
      if (d > options_.min_eigenvalue * max_diag && d > 0.0) d_inv[k] = 1.0 / d;
    }
    const Eigen::MatrixXd H_rs = H.bottomLeftCorner(n_rest, n_diag);
    const Eigen::MatrixXd H_rs_Dinv = H_rs * d_inv.asDiagonal();
    H_rest.noalias() -= H_rs_Dinv * H_rs.transpose();
    g_rest.noalias() -= H_rs_Dinv * g.head(n_diag);
  }
  // Step 2: the remaining marginalized blocks, densely.
  const int n_m = n_rest - n_kept;
  Eigen::MatrixXd H_kk = H_rest.bottomRightCorner(n_kept, n_kept);
  Eigen::VectorXd g_k = g_rest.tail(n_kept);
  if (n_m > 0) {
    const Eigen::MatrixXd H_mm_inv =
        SymmetricPseudoInverse(H_rest.topLeftCorner(n_m, n_m), options_.min_eigenvalue);
    const Eigen::MatrixXd H_km = H_rest.bottomLeftCorner(n_kept, n_m);
    const Eigen::MatrixXd H_km_inv = H_km * H_mm_inv;
    H_kk.noalias() -= H_km_inv * H_km.transpose();
    g_k.noalias() -= H_km_inv * g_rest.head(n_m);
  }

  // H* = V S V^T -> J0 = S^1/2 V^T, r0 = S^-1/2 V^T b*, over the informative directions only.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (H_kk + H_kk.transpose()));
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double threshold = options_.min_eigenvalue * std::max(lambda.maxCoeff(), 0.0);
  std::vector<int> informative;
  for (int k = 0; k < lambda.size(); ++k) {
    if (lambda[k] > threshold && lambda[k] > 0.0) informative.push_back(k);
  }
  if (informative.empty()) return nullptr;
  const int m = static_cast<int>(informative.size());
  Eigen::MatrixXd J0(m, n_kept);
  Eigen::VectorXd r0(m);
  for (int row = 0; row < m; ++row) {
    const int k = informative[row];
    const double s = std::sqrt(lambda[k]);
    J0.row(row) = s * eig.eigenvectors().col(k).transpose();
    r0[row] = eig.eigenvectors().col(k).dot(g_k) / s;
  }
  return std::make_unique<LinearPrior>(std::move(kept), std::move(J0), std::move(r0));
}

}  // namespace longmap::vio

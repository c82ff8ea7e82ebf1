#pragma once

// Marginalization of window states into a linear prior (the theory, and why the prior's
// Jacobian stays at its first estimate, is in marginalization.md). The one type that owns it:
// the estimator hands the Marginalizer every residual term touching the states to remove, and
// gets back a LinearPrior on the states those terms also touch, to keep as a Ceres cost.
//
// With the terms' whitened residuals r and tangent Jacobians J stacked at the current estimate
// x0 and ordered [m (to marginalize), k (to keep)],
//   H = J^T J,  b = J^T r,
//   H* = H_kk - H_km H_mm^-1 H_mk,   b* = b_k - H_km H_mm^-1 b_m          (Schur complement)
// and the prior is the cost 1/2 |r0 + J0 (x (-) x0)|^2 with J0^T J0 = H*, J0^T r0 = b*:
//   H* = V S V^T,  J0 = S^1/2 V^T,  r0 = S^-1/2 V^T b*   (eigenvalues below a threshold dropped).
// (-) is the manifold difference: p - p0 and Log(q0^-1 q) for poses (pose_manifold.h).

#include <memory>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <Eigen/Core>

namespace longmap::vio {

// A parameter block as the marginalization sees it: its address and whether it lives on
// PoseManifold (ambient 7, tangent 6) or is Euclidean of `size`.
struct StateBlock {
  double* data = nullptr;
  bool is_pose = false;
  int size = 0;  // ambient size

  int tangent_size() const { return is_pose ? 6 : size; }
};

class LinearPrior final : public ceres::CostFunction {
 public:
  // sqrt_information: rows x (sum of tangent sizes); r0: rows. x0 is read from the blocks now.
  LinearPrior(std::vector<StateBlock> blocks, Eigen::MatrixXd sqrt_information, Eigen::VectorXd r0);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const std::vector<StateBlock>& blocks() const { return blocks_; }
  std::vector<double*> BlockPointers() const;
  const std::vector<Eigen::VectorXd>& linearization_point() const { return x0_; }
  const Eigen::MatrixXd& sqrt_information() const { return sqrt_information_; }
  const Eigen::VectorXd& r0() const { return r0_; }
  // The quadratic the prior stands for about x0: H = J0^T J0, b = J0^T r0.
  Eigen::MatrixXd Hessian() const { return sqrt_information_.transpose() * sqrt_information_; }
  Eigen::VectorXd Gradient() const { return sqrt_information_.transpose() * r0_; }

 private:
  std::vector<StateBlock> blocks_;
  std::vector<Eigen::VectorXd> x0_;
  Eigen::MatrixXd sqrt_information_;
  Eigen::VectorXd r0_;
};

struct MarginalizationOptions {
  double min_eigenvalue = 1e-8;  // eigenvalues of H* below this (relative to the largest one)
                                 // carry no information and are dropped
};

class Marginalizer {
 public:
  explicit Marginalizer(const MarginalizationOptions& options = {}) : options_(options) {}

  // A residual term and its parameter blocks, in the cost function's order. `cost` and `loss`
  // (nullable) are not owned and must outlive Marginalize().
  void AddTerm(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
               std::vector<StateBlock> blocks);

  // Linearizes every term at the blocks' current values and marginalizes `to_marginalize` (block
  // addresses). Marginalized blocks of tangent size 1 that share no term with each other (the
  // inverse distances of landmarks) are eliminated first, by a diagonal solve; the rest densely.
  // Returns nullptr when no block is kept. False from a term's Evaluate is a broken invariant.
  std::unique_ptr<LinearPrior> Marginalize(const std::vector<double*>& to_marginalize) const;

 private:
  struct Term {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    std::vector<StateBlock> blocks;
  };
  MarginalizationOptions options_;
  std::vector<Term> terms_;
};

}  // namespace longmap::vio

#include "shared/vio/marginalization.h"

#include <random>

#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "shared/vio/imu_factor.h"
#include "shared/vio/pose_manifold.h"
#include "shared/vio/reprojection_factor.h"
#include "tests/unit/vio/synthetic_vio_scene.h"
#include "tests/testing/jacobian_check.h"

namespace longmap::vio {
namespace {

using testing::RandomGaussianMatrix;

// r = sum_k A_k x_k - c over Euclidean blocks: a linear-Gaussian problem, where marginalization
// is exact.
class LinearCost final : public ceres::CostFunction {
 public:
  LinearCost(std::vector<Eigen::MatrixXd> A, Eigen::VectorXd c)
      : A_(std::move(A)), c_(std::move(c)) {
    set_num_residuals(static_cast<int>(c_.size()));
    for (const auto& a : A_) mutable_parameter_block_sizes()->push_back(static_cast<int>(a.cols()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd> r(residuals, c_.size());
    r = -c_;
    for (size_t k = 0; k < A_.size(); ++k) {
      r += A_[k] * Eigen::Map<const Eigen::VectorXd>(x[k], A_[k].cols());
      if (jacobians != nullptr && jacobians[k] != nullptr) {
        Eigen::Map<RowMajorJacobian>(jacobians[k], A_[k].rows(), A_[k].cols()) = A_[k];
      }
    }
    return true;
  }

 private:
  std::vector<Eigen::MatrixXd> A_;
  Eigen::VectorXd c_;
};

TEST(Marginalizer, LinearProblemKeepsTheFullSolution) {
  // Blocks a (3), b (2), c (4), d (1), e (1): marginalize a, d and e (scalars, eliminated by the
  // diagonal path: no term joins d and e). For a linear problem the prior is exact, so solving
  // the reduced problem (prior + terms on b, c only) must give the full problem's b and c.
  std::mt19937 rng(21);
  std::vector<double> a(3, 0.3), b(2, -0.2), c(4, 0.1), d(1, 0.5), e(1, -0.5);
  const Eigen::VectorXd r3 = RandomGaussianMatrix(3, 1, &rng), r4 = RandomGaussianMatrix(4, 1, &rng);
  std::vector<std::unique_ptr<LinearCost>> costs;
  costs.push_back(std::make_unique<LinearCost>(
      std::vector<Eigen::MatrixXd>{RandomGaussianMatrix(4, 3, &rng), RandomGaussianMatrix(4, 2, &rng)}, r4));
  costs.push_back(std::make_unique<LinearCost>(
      std::vector<Eigen::MatrixXd>{RandomGaussianMatrix(3, 3, &rng), RandomGaussianMatrix(3, 1, &rng),
                                   RandomGaussianMatrix(3, 4, &rng)},
      r3));
  costs.push_back(std::make_unique<LinearCost>(
      std::vector<Eigen::MatrixXd>{RandomGaussianMatrix(3, 1, &rng), RandomGaussianMatrix(3, 2, &rng)}, r3));
  costs.push_back(std::make_unique<LinearCost>(
      std::vector<Eigen::MatrixXd>{RandomGaussianMatrix(4, 2, &rng), RandomGaussianMatrix(4, 4, &rng)}, r4));
  costs.push_back(
      std::make_unique<LinearCost>(std::vector<Eigen::MatrixXd>{RandomGaussianMatrix(4, 4, &rng)}, r4));
  const std::vector<std::vector<StateBlock>> blocks = {
      {{a.data(), false, 3}, {b.data(), false, 2}},
      {{a.data(), false, 3}, {d.data(), false, 1}, {c.data(), false, 4}},
      {{e.data(), false, 1}, {b.data(), false, 2}},
      {{b.data(), false, 2}, {c.data(), false, 4}},
      {{c.data(), false, 4}}};
  const auto solve =
      [](const std::vector<std::pair<const ceres::CostFunction*, std::vector<StateBlock>>>& terms) {
        ceres::Problem::Options po;
        po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
        ceres::Problem problem(po);
        for (const auto& [cost, bl] : terms) {
          std::vector<double*> ptrs;
          for (const auto& s : bl) ptrs.push_back(s.data);
          problem.AddResidualBlock(const_cast<ceres::CostFunction*>(cost), nullptr, ptrs);
        }
        ceres::Solver::Options options;
        options.linear_solver_type = ceres::DENSE_QR;
        options.function_tolerance = 1e-16;
        options.gradient_tolerance = 1e-16;
        options.parameter_tolerance = 1e-16;
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem, &summary);
      };
  // Linearize at the starting point (any point: the problem is linear).
  Marginalizer marginalizer;
  for (size_t k = 0; k < 3; ++k) marginalizer.AddTerm(costs[k].get(), nullptr, blocks[k]);
  const std::unique_ptr<LinearPrior> prior =
      marginalizer.Marginalize({a.data(), d.data(), e.data()});
  ASSERT_NE(prior, nullptr);
  EXPECT_EQ(prior->blocks().size(), 2u);  // b and c

  std::vector<double> b_reduced = b, c_reduced = c;
  {
    // The reduced problem on copies of b and c: rebuild the prior's blocks onto them.
    std::vector<StateBlock> moved = {{b_reduced.data(), false, 2}, {c_reduced.data(), false, 4}};
    if (prior->blocks()[0].data == c.data()) std::swap(moved[0], moved[1]);
    const LinearPrior prior_on_copies(moved, prior->sqrt_information(), prior->r0());
    solve({{&prior_on_copies, moved},
           {costs[3].get(), {{b_reduced.data(), false, 2}, {c_reduced.data(), false, 4}}},
           {costs[4].get(), {{c_reduced.data(), false, 4}}}});
  }
  std::vector<std::pair<const ceres::CostFunction*, std::vector<StateBlock>>> full;
  for (size_t k = 0; k < costs.size(); ++k) full.push_back({costs[k].get(), blocks[k]});
  solve(full);
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(b_reduced[k], b[k], 1e-8) << "b " << k;
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(c_reduced[k], c[k], 1e-8) << "c " << k;
}

// A small visual-inertial problem: poses 0 and 1 with speed-biases, an IMU term between them, a
// prior on pose 0, and three landmarks anchored in pose 0 seen from pose 1 (one also in stereo).
TEST(Marginalizer, PriorIsTheDenseSchurComplementOfANonlinearProblem) {
  std::mt19937 rng(22);
  std::normal_distribution<double> n(0.0, 1.0);
  const sensors::Camera camera =
      sensors::Camera::Create(sensors::CameraModelType::kPinholeRadtan, 752, 480,
                              {458.654, 457.296, 367.215, 248.375, -0.28, 0.07, 0.0002, 0.00002})
          .value();
  ImuPreintegration pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), sensors::ImuNoise{});
  for (int k = 0; k < 20; ++k) {
    sensors::ImuSample s;
    s.gyro_radps = Eigen::Vector3d(0.1, 0.2, -0.1);
    s.accel_mps2 = Eigen::Vector3d(0.3, 0.1, 9.9);
    pre.Integrate(s, 0.005);
  }
  NavState s0;
  s0.T_M_I = core::SE3(core::ExpSO3(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d(1, 2, 3));
  s0.v_M = Eigen::Vector3d(0.5, 0.0, 0.1);
  NavState s1 = pre.Predict(s0, Eigen::Vector3d(0, 0, -9.81));
  s1.T_M_I = s1.T_M_I *
             core::SE3::Exp((core::Vector6d() << 0.01, 0.02, -0.01, 0.005, 0.0, 0.01).finished());
  PoseBlock p0 = ToPoseBlock(s0.T_M_I), p1 = ToPoseBlock(s1.T_M_I);
  SpeedBiasBlock sb0 = ToSpeedBiasBlock(s0), sb1 = ToSpeedBiasBlock(s1);
  std::vector<double> rho = {0.2, 0.1, 0.3};

  Eigen::Matrix3d R_I_C;
  R_I_C << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::vector<StateBlock>> blocks;
  const StateBlock P0{p0.data(), true, 7}, P1{p1.data(), true, 7}, S0{sb0.data(), false, 9},
      S1{sb1.data(), false, 9};
  costs.push_back(std::make_unique<ImuFactor>(pre, Eigen::Vector3d(0, 0, -9.81)));
  blocks.push_back({P0, S0, P1, S1});
  costs.push_back(std::make_unique<LinearPrior>(std::vector<StateBlock>{P0, S0},
                                                Eigen::MatrixXd(RandomGaussianMatrix(15, 15, &rng)),
                                                Eigen::VectorXd(RandomGaussianMatrix(15, 1, &rng))));
  blocks.push_back({P0, S0});
  for (int l = 0; l < 3; ++l) {
    AnchoredObservation obs;
    obs.camera = &camera;
    obs.T_I_Ca = obs.T_I_Ct = core::SE3(R_I_C, Eigen::Vector3d(0.05, 0, 0));
    obs.bearing_Ca = Eigen::Vector3d(0.1 * n(rng), 0.1 * n(rng), 1.0).normalized();
    obs.uv_px = Eigen::Vector2d(370 + 40 * n(rng), 250 + 40 * n(rng));
    obs.sigma_px = 1.0;
    costs.push_back(std::make_unique<ReprojectionFactor>(obs));
    blocks.push_back({P0, P1, {&rho[l], false, 1}});
    if (l == 0) {
      obs.T_I_Ct = core::SE3(R_I_C, Eigen::Vector3d(0.05, -0.11, 0));
      costs.push_back(std::make_unique<SameFrameReprojectionFactor>(obs));
      blocks.push_back({{&rho[l], false, 1}});
    }
  }
  const ceres::HuberLoss huber(1.0);
  Marginalizer marginalizer;
  for (size_t k = 0; k < costs.size(); ++k) {
    marginalizer.AddTerm(costs[k].get(), k >= 2 ? &huber : nullptr, blocks[k]);
  }
  const std::vector<double*> marginalized = {p0.data(), sb0.data(), &rho[0], &rho[1], &rho[2]};
  const std::unique_ptr<LinearPrior> prior = marginalizer.Marginalize(marginalized);
  ASSERT_NE(prior, nullptr);
  ASSERT_EQ(prior->blocks().size(), 2u);

  // Reference: the stacked Jacobian by central differences of each term under the manifold's
  // Plus, in the order [p0 (6), sb0 (9), rho (3), p1 (6), sb1 (9)], the loss applied as
  // sqrt(rho'), H = J^T J, b = J^T r, and the Schur complement with a dense inverse.
  const std::vector<StateBlock> order = {
      P0, S0, {&rho[0], false, 1}, {&rho[1], false, 1}, {&rho[2], false, 1}, P1, S1};
  std::vector<int> offsets;
  int n_total = 0;
  for (const auto& b : order) {
    offsets.push_back(n_total);
    n_total += b.tangent_size();
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n_total, n_total);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n_total);
  const PoseManifold manifold;
  for (size_t k = 0; k < costs.size(); ++k) {
    const int rows = costs[k]->num_residuals();
    const auto evaluate = [&](const std::vector<const double*>& p) {
      Eigen::VectorXd r(rows);
      EXPECT_TRUE(costs[k]->Evaluate(p.data(), r.data(), nullptr));
      return r;
    };
    std::vector<const double*> params;
    for (const auto& b : blocks[k]) params.push_back(b.data);
    Eigen::VectorXd r = evaluate(params);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, n_total);
    for (size_t i = 0; i < blocks[k].size(); ++i) {
      const StateBlock& blk = blocks[k][i];
      size_t o = 0;
      while (order[o].data != blk.data) ++o;
      const longmap::testing::VectorFunction f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
        std::vector<double> moved(blk.data, blk.data + blk.size);
        if (blk.is_pose) {
          manifold.Plus(blk.data, d.data(), moved.data());
        } else {
          for (int j = 0; j < d.size(); ++j) moved[j] += d[j];
        }
        std::vector<const double*> p = params;
        p[i] = moved.data();
        return evaluate(p);
      };
      J.middleCols(offsets[o], blk.tangent_size()) =
          longmap::testing::NumericJacobian(f, Eigen::VectorXd::Zero(blk.tangent_size()));
    }
    if (k >= 2) {
      double rho3[3];
      huber.Evaluate(r.squaredNorm(), rho3);
      J *= std::sqrt(rho3[1]);
      r *= std::sqrt(rho3[1]);
    }
    H += J.transpose() * J;
    g += J.transpose() * r;
  }
  const int m = 18;
  const Eigen::MatrixXd H_mm_inv = H.topLeftCorner(m, m).inverse();
  const Eigen::MatrixXd H_schur =
      H.bottomRightCorner(15, 15) - H.bottomLeftCorner(15, m) * H_mm_inv * H.topRightCorner(m, 15);
  const Eigen::VectorXd g_schur = g.tail(15) - H.bottomLeftCorner(15, m) * H_mm_inv * g.head(m);
  // The prior's blocks come in the order it first saw them: p1, then sb1.
  ASSERT_EQ(prior->blocks()[0].data, p1.data());
  const Eigen::MatrixXd H_prior = prior->Hessian();
  const Eigen::VectorXd g_prior = prior->Gradient();
  EXPECT_LT((H_prior - H_schur).norm(), 1e-5 * H_schur.norm()) << "\n" << H_prior - H_schur;
  EXPECT_LT((g_prior - g_schur).norm(), 1e-5 * std::max(1.0, g_schur.norm()));
}

}  // namespace
}  // namespace longmap::vio

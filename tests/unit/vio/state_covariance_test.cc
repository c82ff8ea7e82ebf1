#include "shared/vio/state_covariance.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "shared/core/so3.h"
#include "shared/vio/pose_manifold.h"
#include "tests/testing/jacobian_check.h"
#include "tests/unit/vio/synthetic_vio_scene.h"
#include "tests/unit/vio/vio_run.h"

namespace longmap::vio {
namespace {

using testing::RandomGaussianMatrix;

// A linear-Gaussian term over some blocks: a LinearPrior evaluated at its own linearization
// point has the tangent Jacobian J exactly (Log of the identity rotation has Jr^-1 = I).
struct LinearTerm {
  std::unique_ptr<LinearPrior> cost;
  std::vector<int> block_indices;
};

TEST(MarginalCovariance, EqualsTheBlockOfTheFullHessiansInverse) {
  // Blocks: a pose (tangent 6), three landmark-like scalars, a 9-vector and a 4-vector. Keep the
  // 9-vector and the pose (in that order: the result follows `keep`, not the terms' order).
  std::mt19937 rng(5);
  PoseBlock pose = ToPoseBlock(core::SE3(Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized(),
                                         Eigen::Vector3d(1.0, -2.0, 0.5)));
  std::vector<double> s0(1, 0.4), s1(1, 0.2), s2(1, 0.3), v9(9, 0.1), v4(4, -0.7);
  const std::vector<StateBlock> blocks = {{pose.data(), true, 7}, {s0.data(), false, 1},
                                          {s1.data(), false, 1},  {s2.data(), false, 1},
                                          {v9.data(), false, 9},  {v4.data(), false, 4}};
  std::vector<int> offset;  // of each block in the full tangent vector
  int n = 0;
  for (const StateBlock& b : blocks) {
    offset.push_back(n);
    n += b.tangent_size();
  }
  // Each scalar with the pose (as a landmark with its observer); the rest couple the others.
  const std::vector<std::vector<int>> term_blocks = {{0, 1}, {0, 2}, {4, 3, 0},
                                                     {4, 5}, {5, 0}, {4}};
  std::vector<LinearTerm> terms;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (const auto& indices : term_blocks) {
    int cols = 0;
    std::vector<StateBlock> term_block_list;
    for (int i : indices) {
      cols += blocks[i].tangent_size();
      term_block_list.push_back(blocks[i]);
    }
    const int rows = cols + 2;  // each term alone of full rank on its blocks
    const Eigen::MatrixXd J = RandomGaussianMatrix(rows, cols, &rng);
    int c = 0;
    for (int i : indices) {
      int d = 0;
      for (int k : indices) {
        H.block(offset[i], offset[k], blocks[i].tangent_size(), blocks[k].tangent_size()) +=
            J.middleCols(c, blocks[i].tangent_size()).transpose() *
            J.middleCols(d, blocks[k].tangent_size());
        d += blocks[k].tangent_size();
      }
      c += blocks[i].tangent_size();
    }
    terms.push_back(
        {std::make_unique<LinearPrior>(term_block_list, J, RandomGaussianMatrix(rows, 1, &rng)), indices});
  }
  Marginalizer marginalizer;
  for (const LinearTerm& t : terms) {
    marginalizer.AddTerm(t.cost.get(), nullptr, t.cost->blocks());
  }
  const std::optional<Eigen::MatrixXd> covariance = MarginalCovariance(
      marginalizer, {s0.data(), s1.data(), s2.data(), v4.data()}, {blocks[4], blocks[0]});
  ASSERT_TRUE(covariance.has_value());

  const Eigen::MatrixXd full_inverse = H.inverse();
  Eigen::MatrixXd expected(15, 15);
  const int o9 = offset[4], op = offset[0];
  expected << full_inverse.block(o9, o9, 9, 9), full_inverse.block(o9, op, 9, 6),
      full_inverse.block(op, o9, 6, 9), full_inverse.block(op, op, 6, 6);
  EXPECT_LT((*covariance - expected).norm(), 1e-9 * expected.norm())
      << "marginal:\n"
      << *covariance << "\nexpected:\n"
      << expected;
}

TEST(MarginalCovariance, NoneForAKeptDirectionWithoutInformation) {
  // A 3-vector whose third coordinate no term sees: its variance is unbounded.
  std::vector<double> a(3, 0.0), b(2, 0.0);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(4, 5);
  J.block<2, 2>(0, 0) = Eigen::Matrix2d::Identity();
  J.block<2, 2>(2, 3) = 2.0 * Eigen::Matrix2d::Identity();
  LinearPrior term({{a.data(), false, 3}, {b.data(), false, 2}}, J, Eigen::VectorXd::Zero(4));
  Marginalizer marginalizer;
  marginalizer.AddTerm(&term, nullptr, term.blocks());
  EXPECT_FALSE(MarginalCovariance(marginalizer, {b.data()}, {{a.data(), false, 3}}).has_value());
  // With the third coordinate informed the same call has an answer: diag(1, 1, 1/9).
  Eigen::MatrixXd J_informed = Eigen::MatrixXd::Zero(5, 5);
  J_informed.topRows<4>() = J;
  J_informed(4, 2) = 3.0;
  LinearPrior informed({{a.data(), false, 3}, {b.data(), false, 2}}, J_informed,
                       Eigen::VectorXd::Zero(5));
  Marginalizer again;
  again.AddTerm(&informed, nullptr, informed.blocks());
  const auto covariance = MarginalCovariance(again, {b.data()}, {{a.data(), false, 3}});
  ASSERT_TRUE(covariance.has_value());
  EXPECT_NEAR((*covariance)(0, 0), 1.0, 1e-12);
  EXPECT_NEAR((*covariance)(2, 2), 1.0 / 9.0, 1e-12);
}

TEST(StackedReprojection, CarriesTheSameInformationAsItsTermsOneByOne) {
  // A landmark anchored in camera 0 of frame a, seen from frame t by both cameras, one view 6 px
  // off (beyond Huber's 1.5 px): one stacked term must give the Marginalizer the Hessian of the
  // two terms with their own losses.
  testing::SceneOptions scene_options;
  scene_options.duration_s = 0.2;
  const sensors::Rig rig = testing::MakeScene(scene_options).rig;
  PoseBlock anchor = ToPoseBlock(core::SE3());
  PoseBlock target = ToPoseBlock(core::SE3(core::ExpSO3(Eigen::Vector3d(0.02, -0.05, 0.01)),
                                           Eigen::Vector3d(0.3, 0.05, -0.1)));
  double rho = 0.25;
  std::vector<std::unique_ptr<ReprojectionFactor>> factors;
  for (int c = 0; c < 2; ++c) {
    AnchoredObservation obs;
    obs.camera = &rig.cameras[c].camera;
    obs.T_I_Ca = rig.cameras[0].T_I_C;
    obs.T_I_Ct = rig.cameras[c].T_I_C;
    obs.bearing_Ca = Eigen::Vector3d(0.1, -0.05, 1.0).normalized();
    Eigen::Vector2d r;
    ASSERT_TRUE(AnchoredReprojectionResidual(obs, FromPoseBlock(anchor.data()),
                                             FromPoseBlock(target.data()), rho, &r));
    obs.uv_px = -r + Eigen::Vector2d(c == 0 ? 0.4 : 6.0, -0.3);  // residual: that offset
    factors.push_back(std::make_unique<ReprojectionFactor>(obs));
  }
  const ceres::HuberLoss huber(1.5);
  const std::vector<StateBlock> blocks = {
      {anchor.data(), true, 7}, {target.data(), true, 7}, {&rho, false, 1}};
  Marginalizer one_by_one;
  StackedReprojection stacked;
  for (const auto& f : factors) {
    one_by_one.AddTerm(f.get(), &huber, blocks);
    stacked.Add(f.get(), &huber);
  }
  Marginalizer together;
  together.AddTerm(&stacked, nullptr, blocks);
  const auto a = one_by_one.Marginalize({&rho});
  const auto b = together.Marginalize({&rho});
  ASSERT_TRUE(a != nullptr && b != nullptr);
  EXPECT_LT((a->Hessian() - b->Hessian()).norm(), 1e-9 * a->Hessian().norm());
  EXPECT_LT((a->Gradient() - b->Gradient()).norm(), 1e-9 * a->Gradient().norm());
}

// One second of rotating, accelerating IMU samples at 200 Hz.
ImuPreintegration MakePreintegration(const NavState& from) {
  sensors::ImuNoise noise;
  ImuPreintegration pre(from.gyro_bias, from.accel_bias, noise);
  for (int k = 0; k < 200; ++k) {
    sensors::ImuSample s;
    s.t_ns = k * 5'000'000;
    s.gyro_radps = Eigen::Vector3d(0.3 * std::sin(0.05 * k), -0.2, 0.4);
    s.accel_mps2 = Eigen::Vector3d(0.5, 9.81 + 0.3 * std::cos(0.03 * k), -0.4);
    pre.Integrate(s, 0.005);
  }
  return pre;
}

NavState SomeState() {
  NavState i;
  i.T_M_I = core::SE3(Eigen::Quaterniond(0.8, 0.2, -0.1, 0.55).normalized(),
                      Eigen::Vector3d(3.0, -1.0, 0.7));
  i.v_M = Eigen::Vector3d(0.8, -0.3, 0.1);
  i.gyro_bias = Eigen::Vector3d(0.01, -0.02, 0.005);
  i.accel_bias = Eigen::Vector3d(0.05, 0.02, -0.03);
  return i;
}

// x (+) d in the 15-dim error state of state_covariance.h.
NavState Perturb(const NavState& x, const Eigen::VectorXd& d) {
  NavState y = x;
  y.T_M_I = core::SE3(x.T_M_I.q() * core::ExpSO3(d.segment<3>(3)), x.T_M_I.t() + d.head<3>());
  y.v_M += d.segment<3>(6);
  y.gyro_bias += d.segment<3>(9);
  y.accel_bias += d.segment<3>(12);
  return y;
}

// y (-) x, the inverse of Perturb.
Eigen::VectorXd Difference(const NavState& y, const NavState& x) {
  Eigen::VectorXd d(15);
  d << y.T_M_I.t() - x.T_M_I.t(), core::LogSO3(x.T_M_I.q().conjugate() * y.T_M_I.q()),
      y.v_M - x.v_M, y.gyro_bias - x.gyro_bias, y.accel_bias - x.accel_bias;
  return d;
}

TEST(PropagateStateCovariance, MeasurementNoiseAloneIsThePreintegrationCovarianceInTheNewFrame) {
  // With an exact state i (P_i = 0) and j = Predict(i): r_R = Log(Exp(dphi_j)) = dphi_j and
  // r_v = R_i^T dv_j, r_p = R_i^T dp_j, so the preintegration covariance over [dphi, dv, dp]
  // (imu_preintegration.h) reappears as dphi_j, R_i dv_j, R_i dp_j; the biases walk rw^2 dt.
  const NavState i = SomeState();
  const ImuPreintegration pre = MakePreintegration(i);
  const Eigen::Vector3d g(0.0, 0.0, -9.81);
  const NavState j = pre.Predict(i, g);
  const Matrix15d P = PropagateStateCovariance(Matrix15d::Zero(), pre, i, j, g);
  const Eigen::Matrix3d R = i.T_M_I.R();
  const Matrix9d& S = pre.covariance();  // [dphi, dv, dp]
  const double tol = 1e-9 * S.norm();
  EXPECT_LT((P.block<3, 3>(3, 3) - S.block<3, 3>(0, 0)).norm(), tol);
  EXPECT_LT((P.block<3, 3>(6, 6) - R * S.block<3, 3>(3, 3) * R.transpose()).norm(), tol);
  EXPECT_LT((P.block<3, 3>(0, 0) - R * S.block<3, 3>(6, 6) * R.transpose()).norm(), tol);
  EXPECT_LT((P.block<3, 3>(0, 3) - R * S.block<3, 3>(6, 0)).norm(), tol);
  const sensors::ImuNoise noise;
  EXPECT_NEAR(P(9, 9), noise.gyro_random_walk * noise.gyro_random_walk * pre.dt_s(), 1e-15);
  EXPECT_NEAR(P(12, 12), noise.accel_random_walk * noise.accel_random_walk * pre.dt_s(), 1e-12);
}

TEST(PropagateStateCovariance, StateUncertaintyFollowsTheLinearizedPrediction) {
  // P_j - P_j(P_i = 0) = F P_i F^T, F = d (Predict(i (+) d) (-) Predict(i)) / d d, numerically.
  const NavState i = SomeState();
  const ImuPreintegration pre = MakePreintegration(i);
  const Eigen::Vector3d g(0.0, 0.0, -9.81);
  const NavState j = pre.Predict(i, g);
  const auto predict = [&](const Eigen::VectorXd& d) {
    // The preintegration's first-order bias correction is what Predict and Residual share.
    return Eigen::VectorXd(Difference(pre.Predict(Perturb(i, d), g), j));
  };
  const Eigen::MatrixXd F =
      longmap::testing::NumericJacobian(predict, Eigen::VectorXd::Zero(15), 1e-6);
  std::mt19937 rng(11);
  const Eigen::MatrixXd A = RandomGaussianMatrix(15, 15, &rng);
  const Matrix15d P_i = 1e-3 * A * A.transpose() + 1e-4 * Matrix15d::Identity();
  const Matrix15d delta = PropagateStateCovariance(P_i, pre, i, j, g) -
                          PropagateStateCovariance(Matrix15d::Zero(), pre, i, j, g);
  const Eigen::MatrixXd expected = F * P_i * F.transpose();
  EXPECT_LT((delta - expected).norm(), 1e-5 * expected.norm()) << delta - expected;
}

// Position and yaw of the first tracked estimate define M; roll and pitch are the estimator's.
// Returns T_M_W for the truth's world W (both gravity aligned): a rotation about z and a shift.
core::SE3 MissionFromTruth(const NavState& estimate, const NavState& truth) {
  const double yaw = core::YawOf(estimate.T_M_I.R()) - core::YawOf(truth.T_M_I.R());
  const Eigen::Matrix3d R = core::RotationZ(yaw);
  return core::SE3(R, estimate.T_M_I.t() - R * truth.T_M_I.t());
}

bool IsSymmetricPositiveDefinite(const Matrix9d& P) {
  if (!P.allFinite() || (P - P.transpose()).norm() > 1e-9 * P.norm()) return false;
  return Eigen::SelfAdjointEigenSolver<Matrix9d>(P).eigenvalues().minCoeff() > 0.0;
}

TEST(StateCovarianceTracker, StereoRunIsConsistentAndGrowsOnlyInTheUnobservableDirections) {
  testing::SceneOptions scene_options;
  scene_options.duration_s = 20.0;
  scene_options.seed = 3;
  const testing::Scene scene = testing::MakeScene(scene_options);
  const testing::RunResult run = testing::RunEstimator(scene, VioEstimatorOptions{});
  ASSERT_GE(run.first_tracking_frame, 0);
  ASSERT_EQ(run.num_lost, 0);
  const size_t first = static_cast<size_t>(run.first_tracking_frame);
  const core::SE3 T_M_W = MissionFromTruth(run.results[first].state, scene.frames[first].truth);

  double nees_sum = 0.0;
  int scored = 0;
  struct Spread {
    double position_m2, yaw_rad2, tilt_rad2;
  };
  std::vector<Spread> spreads;
  for (size_t f = first; f < run.results.size(); ++f) {
    const VioResult& r = run.results[f];
    ASSERT_EQ(r.status, VioStatus::kTracking);
    ASSERT_TRUE(r.covariance.has_value()) << "frame " << f;
    ASSERT_TRUE(IsSymmetricPositiveDefinite(*r.covariance)) << "frame " << f << "\n"
                                                            << *r.covariance;
    const Eigen::Vector3d p_M_true = T_M_W * scene.frames[f].truth.T_M_I.t();
    const Eigen::Vector3d e = r.state.T_M_I.t() - p_M_true;
    const Eigen::Matrix3d P_pp = r.covariance->topLeftCorner<3, 3>();
    nees_sum += e.dot(P_pp.ldlt().solve(e));
    ++scored;
    // The rotation error in M: R dphi, whose z is yaw and x, y the tilt.
    const Eigen::Matrix3d R = r.state.T_M_I.R();
    const Eigen::Matrix3d P_rot_M = R * r.covariance->block<3, 3>(3, 3) * R.transpose();
    spreads.push_back({P_pp.trace(), P_rot_M(2, 2), P_rot_M(0, 0) + P_rot_M(1, 1)});
  }
  const double mean_nees = nees_sum / scored;
  const Spread& early = spreads[spreads.size() / 10];
  const Spread& late = spreads.back();
  std::printf(
      "position NEES mean %.2f over %d frames (3 dof); sigma position %.4f -> %.4f m, yaw %.5f "
      "-> %.5f rad, tilt %.5f -> %.5f rad\n",
      mean_nees, scored, std::sqrt(early.position_m2), std::sqrt(late.position_m2),
      std::sqrt(early.yaw_rad2), std::sqrt(late.yaw_rad2), std::sqrt(early.tilt_rad2),
      std::sqrt(late.tilt_rad2));
  // The covariance is the window's information, so it is as consistent as the estimator: the
  // estimator assumes 1 px where the scene has 0.7 px (NEES ~0.5 per dof if all else were
  // exact), and its marginalization prior keeps first-estimate Jacobians while the other terms
  // relinearize, which gives the unobservable directions spurious information (no FEJ): with
  // the window's landmark rules of window_landmarks.h this run measured a mean of ~29 (~10 per
  // dof; 1.4 before its budget and handover rules). The band flags a covariance that is off by
  // more than that, in either direction.
  EXPECT_GT(mean_nees, /*min_mean_nees=*/0.2 * 3);
  EXPECT_LT(mean_nees, /*max_mean_nees=*/15.0 * 3);
  // Unobservable in VIO: position and yaw grow; observable through gravity: roll and pitch.
  EXPECT_GT(late.position_m2, 1.1 * early.position_m2);
  EXPECT_GT(late.yaw_rad2, 2.0 * early.yaw_rad2);
  const double max_tilt_sigma_rad = 0.03;  // InitialPriorOptions::tilt_sigma_rad, the start's
  for (const Spread& s : spreads) EXPECT_LT(std::sqrt(s.tilt_rad2), max_tilt_sigma_rad);
}

TEST(StateCovarianceTracker, OffWhenNotAskedFor) {
  testing::SceneOptions scene_options;
  scene_options.duration_s = 3.0;
  const testing::Scene scene = testing::MakeScene(scene_options);
  VioEstimatorOptions options;
  options.compute_covariance = false;
  const testing::RunResult run = testing::RunEstimator(scene, options);
  ASSERT_GE(run.first_tracking_frame, 0);
  for (const VioResult& r : run.results) EXPECT_FALSE(r.covariance.has_value());
}

}  // namespace
}  // namespace longmap::vio

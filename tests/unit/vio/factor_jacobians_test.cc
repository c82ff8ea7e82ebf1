// Every factor's analytic Jacobian against central differences, twice: in tangent space through
// our JacobianMatches (the perturbation applied through PoseManifold::Plus, so the convention is
// tested too), and through Ceres' own numeric differentiation of the
// cost in ambient coordinates (DynamicNumericDiffCostFunction, central differences), both Jacobians
// mapped to the tangent space through the manifold's PlusJacobian.

#include <cmath>
#include <random>

#include <ceres/dynamic_numeric_diff_cost_function.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "shared/vio/imu_factor.h"
#include "shared/vio/marginalization.h"
#include "shared/vio/pose_manifold.h"
#include "shared/vio/reprojection_factor.h"
#include "tests/testing/cost_function_check.h"
#include "tests/testing/jacobian_check.h"

namespace longmap::vio {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

core::SE3 RandomPose(std::mt19937* rng, double translation_m = 1.0) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d phi(n(*rng), n(*rng), n(*rng));
  const Eigen::Vector3d t(n(*rng), n(*rng), n(*rng));
  return core::SE3(core::ExpSO3(phi), translation_m * t);
}

// Checks each block's tangent Jacobian (ambient Jacobian x PlusJacobian for poses) against the
// numeric derivative of the residual under Plus, and against Ceres' numeric differentiation.
void CheckCostFunction(const ceres::CostFunction& cost, std::vector<std::vector<double>> params,
                       const std::vector<bool>& is_pose, double abs_tol = 1e-6,
                       double rel_tol = 1e-5) {
  const std::vector<RowMajorJacobian> J =
      testing::ExpectCostFunctionJacobiansMatch(cost, params, is_pose, abs_tol, rel_tol);
  if (J.empty()) return;  // Evaluate failed, reported above
  const int rows = cost.num_residuals();
  const size_t nb = params.size();
  std::vector<const double*> ptrs(nb);
  for (size_t i = 0; i < nb; ++i) ptrs[i] = params[i].data();
  // Ceres' own numeric differentiation (central differences) of the residual in ambient
  // coordinates, mapped to the tangent space by the manifold's PlusJacobian as Ceres' solver does;
  // the analytic ambient Jacobian mapped the same way must agree.
  struct ResidualOnly {
    const ceres::CostFunction* cost;
    bool operator()(double const* const* p, double* residuals) const {
      return cost->Evaluate(p, residuals, nullptr);
    }
  };
  ceres::DynamicNumericDiffCostFunction<ResidualOnly, ceres::CENTRAL> numeric(
      new ResidualOnly{&cost});
  for (size_t i = 0; i < nb; ++i) numeric.AddParameterBlock(static_cast<int>(params[i].size()));
  numeric.SetNumResiduals(rows);
  std::vector<RowMajorJacobian> J_num(nb);
  std::vector<double*> num_ptrs(nb);
  for (size_t i = 0; i < nb; ++i) {
    J_num[i].resize(rows, params[i].size());
    num_ptrs[i] = J_num[i].data();
  }
  Eigen::VectorXd r_num(rows);
  ASSERT_TRUE(numeric.Evaluate(ptrs.data(), r_num.data(), num_ptrs.data()));
  for (size_t i = 0; i < nb; ++i) {
    const Eigen::MatrixXd P = is_pose[i]
                                  ? Eigen::MatrixXd(PosePlusJacobian(params[i].data()))
                                  : Eigen::MatrixXd::Identity(params[i].size(), params[i].size());
    const Eigen::MatrixXd analytic = J[i] * P;
    const Eigen::MatrixXd from_ceres = J_num[i] * P;
    for (int r = 0; r < analytic.rows(); ++r) {
      for (int c = 0; c < analytic.cols(); ++c) {
        // Ceres steps by 1e-6 of each parameter's value, noisier than our fixed step on small
        // values (biases), hence the looser tolerance.
        EXPECT_NEAR(analytic(r, c), from_ceres(r, c),
                    10.0 * (abs_tol + rel_tol * std::abs(from_ceres(r, c))))
            << "Ceres numeric differentiation, block " << i << " entry (" << r << ", " << c << ")";
      }
    }
  }
}

using testing::ToVector;

TEST(PoseManifold, PlusMinusAndJacobiansAreConsistent) {
  std::mt19937 rng(1);
  const PoseManifold m;
  const PoseBlock x = ToPoseBlock(RandomPose(&rng));
  const Eigen::Matrix<double, 6, 1> delta =
      (Eigen::Matrix<double, 6, 1>() << 0.1, -0.2, 0.3, 0.05, -0.1, 0.2).finished();
  PoseBlock y;
  ASSERT_TRUE(m.Plus(x.data(), delta.data(), y.data()));
  Eigen::Matrix<double, 6, 1> back;
  ASSERT_TRUE(m.Minus(y.data(), x.data(), back.data()));
  EXPECT_LT((back - delta).norm(), 1e-12);
  // PlusJacobian against differences of Plus; P^+ P = I exactly (what the lifting relies on).
  const testing::VectorFunction plus = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    PoseBlock out;
    m.Plus(x.data(), d.data(), out.data());
    return out;
  };
  EXPECT_TRUE(testing::JacobianMatches(PosePlusJacobian(x.data()), plus, Eigen::VectorXd::Zero(6)));
  const Eigen::Matrix<double, 6, 6> PpP =
      PosePlusJacobianPseudoInverse(x.data()) * PosePlusJacobian(x.data());
  EXPECT_LT((PpP - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 1e-12);
  // SE3 round trip of the block layout.
  const core::SE3 T = RandomPose(&rng);
  const core::SE3 T2 = FromPoseBlock(ToPoseBlock(T).data());
  EXPECT_LT((T.Matrix() - T2.Matrix()).norm(), 1e-12);
}

TEST(PoseManifold, LiftPoseJacobianIsTheTangentJacobianTimesThePseudoInverse) {
  // The closed form of the lift against the product it replaces, and Ceres' view of it: the
  // lifted Jacobian times PlusJacobian gives back the tangent Jacobian.
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const PoseBlock x = ToPoseBlock(RandomPose(&rng));
    Eigen::Matrix<double, 2, 6> J_t;
    for (int i = 0; i < J_t.size(); ++i) J_t.data()[i] = n(rng);
    Eigen::Matrix<double, 2, 7, Eigen::RowMajor> J_a;
    LiftPoseJacobian<2>(x.data(), J_t, J_a.data());
    const Eigen::Matrix<double, 2, 7> expected = J_t * PosePlusJacobianPseudoInverse(x.data());
    EXPECT_LT((J_a - expected).norm(), 1e-12) << "trial " << trial;
    EXPECT_LT((J_a * PosePlusJacobian(x.data()) - J_t).norm(), 1e-12) << "trial " << trial;
  }
}

ImuPreintegration MakePreintegration(std::mt19937* rng, const Eigen::Vector3d& bg,
                                     const Eigen::Vector3d& ba) {
  std::normal_distribution<double> n(0.0, 1.0);
  ImuPreintegration pre(bg, ba, sensors::ImuNoise{});
  for (int k = 0; k < 40; ++k) {
    sensors::ImuSample s;
    s.gyro_radps = Eigen::Vector3d(0.3 + 0.1 * n(*rng), -0.2 + 0.1 * n(*rng), 0.5);
    s.accel_mps2 = Eigen::Vector3d(0.5 * n(*rng), 0.5 * n(*rng), 9.81 + 0.5 * n(*rng));
    pre.Integrate(s, 0.005);
  }
  return pre;
}

TEST(ImuFactor, AnalyticJacobiansMatchNumeric) {
  std::mt19937 rng(2);
  const Eigen::Vector3d bg(0.01, -0.02, 0.005), ba(0.1, 0.05, -0.08);
  const ImuPreintegration pre = MakePreintegration(&rng, bg, ba);
  NavState i;
  i.T_M_I = RandomPose(&rng);
  i.v_M = Eigen::Vector3d(1.0, -0.5, 0.2);
  // Biases away from the linearization point exercise the bias-correction Jacobians.
  i.gyro_bias = bg + Eigen::Vector3d(0.003, -0.002, 0.001);
  i.accel_bias = ba + Eigen::Vector3d(0.02, 0.01, -0.03);
  NavState j = pre.Predict(i, kGravity);
  j.T_M_I = j.T_M_I *
            core::SE3::Exp((core::Vector6d() << 0.05, -0.03, 0.02, 0.02, 0.01, -0.03).finished());
  j.v_M += Eigen::Vector3d(0.1, 0.0, -0.1);
  j.gyro_bias += Eigen::Vector3d(0.001, 0.0, 0.0);
  const ImuFactor factor(pre, kGravity);
  CheckCostFunction(factor,
                    {ToVector(ToPoseBlock(i.T_M_I)), ToVector(ToSpeedBiasBlock(i)),
                     ToVector(ToPoseBlock(j.T_M_I)), ToVector(ToSpeedBiasBlock(j))},
                    {true, false, true, false}, 1e-5, 1e-5);
}

TEST(ImuFactor, ResidualIsTheWhitenedPreintegrationResidual) {
  std::mt19937 rng(3);
  const ImuPreintegration pre =
      MakePreintegration(&rng, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  NavState i;
  i.T_M_I = RandomPose(&rng);
  NavState j = pre.Predict(i, kGravity);
  j.v_M += Eigen::Vector3d(0.01, 0.02, 0.0);
  const ImuFactor factor(pre, kGravity);
  const Eigen::Matrix<double, 7, 1> pi = ToPoseBlock(i.T_M_I), pj = ToPoseBlock(j.T_M_I);
  const SpeedBiasBlock si = ToSpeedBiasBlock(i), sj = ToSpeedBiasBlock(j);
  const double* params[] = {pi.data(), si.data(), pj.data(), sj.data()};
  Vector15d e;
  ASSERT_TRUE(factor.Evaluate(params, e.data(), nullptr));
  const Vector15d r = pre.Residual(i, j, kGravity);
  // |e|^2 = r^T Sigma^-1 r: the Mahalanobis norm.
  EXPECT_NEAR(e.squaredNorm(), r.dot(pre.Information() * r), 1e-6 * e.squaredNorm());
}

AnchoredObservation MakeObservation(const sensors::Camera* camera, std::mt19937* rng,
                                    const core::SE3& T_M_Ia, const core::SE3& T_M_It, double rho,
                                    bool same_frame) {
  AnchoredObservation obs;
  obs.camera = camera;
  Eigen::Matrix3d R_I_C;
  R_I_C << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  obs.T_I_Ca = core::SE3(R_I_C, Eigen::Vector3d(0.05, 0.0, 0.0));
  obs.T_I_Ct = same_frame ? core::SE3(R_I_C, Eigen::Vector3d(0.05, -0.11, 0.0)) : obs.T_I_Ca;
  obs.bearing_Ca = Eigen::Vector3d(0.1, -0.05, 1.0).normalized();
  obs.sigma_px = 0.7;
  // The observed pixel is the true projection plus an offset, so the residual is not zero.
  Eigen::Vector2d e;
  obs.uv_px.setZero();
  obs.sigma_px = 1.0;
  EXPECT_TRUE(AnchoredReprojectionResidual(obs, T_M_Ia, T_M_It, rho, &e));
  std::normal_distribution<double> n(0.0, 1.0);
  obs.uv_px = e + Eigen::Vector2d(2.0 * n(*rng), 2.0 * n(*rng));
  obs.sigma_px = 0.7;
  return obs;
}

sensors::Camera EurocCamera() {
  return sensors::Camera::Create(sensors::CameraModelType::kPinholeRadtan, 752, 480,
                                 {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907,
                                  0.00019359, 1.76187114e-05})
      .value();
}

TEST(ReprojectionFactor, AnalyticJacobiansMatchNumeric) {
  std::mt19937 rng(4);
  const sensors::Camera camera = EurocCamera();
  const core::SE3 T_M_Ia = RandomPose(&rng, 0.2);
  // A target pose near the anchor so the point projects into its image.
  const core::SE3 T_M_It =
      T_M_Ia * core::SE3::Exp((core::Vector6d() << 0.3, 0.2, -0.1, 0.03, -0.02, 0.05).finished());
  for (double rho : {0.5, 0.05, 1e-4}) {  // near, far, and almost at infinity
    const AnchoredObservation obs = MakeObservation(&camera, &rng, T_M_Ia, T_M_It, rho, false);
    const ReprojectionFactor factor(obs);
    CheckCostFunction(factor, {ToVector(ToPoseBlock(T_M_Ia)), ToVector(ToPoseBlock(T_M_It)), {rho}},
                      {true, true, false}, 1e-5, 1e-5);
  }
}

TEST(ReprojectionFactor, SameFrameJacobianMatchesNumeric) {
  std::mt19937 rng(5);
  const sensors::Camera camera = EurocCamera();
  const core::SE3 identity;
  const AnchoredObservation obs = MakeObservation(&camera, &rng, identity, identity, 0.3, true);
  const SameFrameReprojectionFactor factor(obs);
  CheckCostFunction(factor, {{0.3}}, {false});
}

TEST(ReprojectionFactor, ZeroForTheTruePointAndHomogeneousAtInfinity) {
  std::mt19937 rng(6);
  const sensors::Camera camera = EurocCamera();
  const core::SE3 T_M_Ia = RandomPose(&rng, 0.2);
  const core::SE3 T_M_It =
      T_M_Ia * core::SE3::Exp((core::Vector6d() << 0.3, 0.2, -0.1, 0.03, -0.02, 0.05).finished());
  AnchoredObservation obs = MakeObservation(&camera, &rng, T_M_Ia, T_M_It, 0.25, false);
  // Project the 3-D point by hand: the residual of that pixel is zero.
  const Eigen::Vector3d p_M = T_M_Ia * (obs.T_I_Ca * (obs.bearing_Ca / 0.25));
  Eigen::Vector2d uv;
  ASSERT_TRUE(camera.Project((T_M_It * obs.T_I_Ct).Inverse() * p_M, &uv));
  obs.uv_px = uv;
  Eigen::Vector2d e;
  ASSERT_TRUE(AnchoredReprojectionResidual(obs, T_M_Ia, T_M_It, 0.25, &e));
  EXPECT_LT(e.norm(), 1e-9);
  // At rho = 0 the point is the direction R_M_Ca f: its pixel is the rotated bearing's.
  ASSERT_TRUE(camera.Project(
      (T_M_It * obs.T_I_Ct).q().conjugate() * ((T_M_Ia * obs.T_I_Ca).q() * obs.bearing_Ca), &uv));
  obs.uv_px = uv;
  ASSERT_TRUE(AnchoredReprojectionResidual(obs, T_M_Ia, T_M_It, 0.0, &e));
  EXPECT_LT(e.norm(), 1e-9);
}

TEST(LinearPrior, AnalyticJacobiansMatchNumeric) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  PoseBlock pose = ToPoseBlock(RandomPose(&rng));
  Eigen::Matrix<double, 3, 1> v(1.0, 2.0, 3.0);
  Eigen::MatrixXd J(5, 9);
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 9; ++c) J(r, c) = n(rng);
  }
  const Eigen::VectorXd r0 = Eigen::VectorXd::Constant(5, 0.3);
  const LinearPrior prior({{pose.data(), true, 7}, {v.data(), false, 3}}, J, r0);
  // Away from the linearization point, where d Log(q0^-1 q) is not the identity.
  const core::SE3 moved =
      FromPoseBlock(pose.data()) *
      core::SE3::Exp((core::Vector6d() << 0.2, 0.1, -0.3, 0.3, -0.2, 0.4).finished());
  CheckCostFunction(prior, {ToVector(ToPoseBlock(moved)), {1.5, 1.0, 2.0}}, {true, false});
  // At x0 the residual is r0.
  const double* params[] = {pose.data(), v.data()};
  Eigen::VectorXd e(5);
  ASSERT_TRUE(prior.Evaluate(params, e.data(), nullptr));
  EXPECT_LT((e - r0).norm(), 1e-12);
}

}  // namespace
}  // namespace longmap::vio

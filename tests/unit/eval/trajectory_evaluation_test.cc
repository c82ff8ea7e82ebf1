#include "shared/eval/trajectory_evaluation.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/QR>

#include "shared/core/so3.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::eval {
namespace {

// A smooth 3D path at 100 Hz with a changing orientation (a Lissajous curve with a climb).
io::Trajectory Lissajous(int n) {
  io::Trajectory trajectory;
  for (int i = 0; i < n; ++i) {
    const double s = 0.01 * i;
    io::StampedPose pose;
    pose.t_ns = 1'000'000'000 + i * 10 * core::kNsPerMillisecond;
    pose.T_W_B = core::SE3(core::ExpSO3(Eigen::Vector3d(0.2 * std::sin(s), 0.1 * s, 0.7 * s)),
                           Eigen::Vector3d(4 * std::sin(0.7 * s), 3 * std::sin(1.1 * s), 0.2 * s));
    trajectory.poses.push_back(pose);
  }
  return trajectory;
}

// Every pose of `trajectory` mapped by S (orientation R * R_i, position s R t_i + t).
io::Trajectory Transformed(const io::Trajectory& trajectory, const Sim3Transform& S) {
  io::Trajectory out = trajectory;
  for (io::StampedPose& pose : out.poses) pose.T_W_B = S.Apply(pose.T_W_B);
  return out;
}

Sim3Transform Inverse(const Sim3Transform& S) {
  Sim3Transform inverse;
  inverse.scale = 1.0 / S.scale;
  const Eigen::Quaterniond q_inv = S.T_G_E.q().conjugate();
  inverse.T_G_E = core::SE3(q_inv, -(q_inv * S.T_G_E.t()) / S.scale);
  return inverse;
}

// Zero-mean noise m_i for positions z_i whose least-squares alignment onto z_i - m_i is exactly
// the identity for every method: m is orthogonal to the columns [1, z - mean(z)], so sum m = 0 and
// sum m (z - mean z)^T = 0, which makes the Umeyama cross-covariance the (symmetric, positive)
// covariance of z: R = I, s = 1, t = 0. Scaled so that sqrt(mean |m_i|^2) = rmse_m exactly.
std::vector<Eigen::Vector3d> AlignmentNeutralNoise(const std::vector<Eigen::Vector3d>& z,
                                                   double rmse_m, std::mt19937& rng) {
  const Eigen::Index n = static_cast<Eigen::Index>(z.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : z) mean += p / double(n);
  Eigen::MatrixXd basis(n, 4);
  Eigen::MatrixXd noise(n, 3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    basis.row(i) << 1.0, (z[i] - mean).transpose();
    noise.row(i) << normal(rng), normal(rng), normal(rng);
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(basis);
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, 4);
  noise -= q * (q.transpose() * noise);
  noise *= rmse_m / std::sqrt(noise.squaredNorm() / double(n));
  std::vector<Eigen::Vector3d> m;
  for (Eigen::Index i = 0; i < n; ++i) m.push_back(noise.row(i).transpose());
  return m;
}

Sim3Transform KnownSim3(double scale) {
  Sim3Transform S;
  S.scale = scale;
  S.T_G_E = core::SE3(core::ExpSO3(Eigen::Vector3d(0.4, -0.9, 1.7)), Eigen::Vector3d(12, -3, 5));
  return S;
}

TEST(TrajectoryEvaluationTest, Sim3CopyGivesScaleInverseAndZeroError) {
  const io::Trajectory gt = Lissajous(1000);
  const Sim3Transform S_E_G = KnownSim3(2.5);
  TrajectoryEvaluationOptions options;
  options.alignment = AlignmentMethod::kSim3;
  options.rpe_delta_m = 1.0;
  const TrajectoryEvaluation result =
      EvaluateTrajectory(gt, Transformed(gt, S_E_G), options).value();
  EXPECT_EQ(result.association, AssociationMethod::kTimestamp);
  EXPECT_EQ(result.pairs.size(), 1000u);
  EXPECT_NEAR(result.S_G_E.scale, 1.0 / 2.5, 1e-12);
  EXPECT_TRUE(testing::PosesNear(result.S_G_E.T_G_E, Inverse(S_E_G).T_G_E, 1e-10, 1e-12));
  EXPECT_LT(result.ate.stats_m.rmse, 1e-9);
  ASSERT_TRUE(result.rpe.has_value());
  EXPECT_GT(result.rpe->pairs.size(), 5u);
  EXPECT_LT(result.rpe->translation_m.rmse, 1e-9);  // the scale is applied before RPE
  EXPECT_LT(result.rpe->rotation_deg.rmse, 1e-6);
  // SE3 alignment cannot undo the scale: large errors.
  options.alignment = AlignmentMethod::kSe3;
  EXPECT_GT(EvaluateTrajectory(gt, Transformed(gt, S_E_G), options)->ate.stats_m.rmse, 1.0);
}

TEST(TrajectoryEvaluationTest, AteEqualsTheRmseOfAlignmentNeutralNoise) {
  std::mt19937 rng(11);
  const io::Trajectory clean = Lissajous(800);
  std::vector<Eigen::Vector3d> z;
  for (const io::StampedPose& pose : clean.poses) z.push_back(pose.T_W_B.t());
  const std::vector<Eigen::Vector3d> m = AlignmentNeutralNoise(z, 0.05, rng);
  io::Trajectory gt = clean;
  for (size_t i = 0; i < m.size(); ++i) {
    gt.poses[i].T_W_B = core::SE3(clean.poses[i].T_W_B.q(), z[i] - m[i]);
  }
  // Expected statistics straight from the noise: e_i = |m_i|.
  double sum = 0.0, max = 0.0;
  for (const Eigen::Vector3d& v : m) {
    sum += v.norm();
    max = std::max(max, v.norm());
  }
  for (AlignmentMethod method : {AlignmentMethod::kSe3, AlignmentMethod::kSim3,
                                 AlignmentMethod::kYaw, AlignmentMethod::kNone}) {
    const Sim3Transform S_E_G =
        method == AlignmentMethod::kSim3  ? KnownSim3(2.5)
        : method == AlignmentMethod::kSe3 ? KnownSim3(1.0)
        : method == AlignmentMethod::kYaw
            ? Sim3Transform{1.0, core::SE3(core::RotationZ(0.8), Eigen::Vector3d(1, 2, 3))}
            : Sim3Transform{};
    TrajectoryEvaluationOptions options;
    options.alignment = method;
    const TrajectoryEvaluation result =
        EvaluateTrajectory(gt, Transformed(clean, S_E_G), options).value();
    const char* name = AlignmentMethodName(method);
    EXPECT_NEAR(result.ate.stats_m.rmse, 0.05, 1e-9) << name;
    EXPECT_NEAR(result.ate.stats_m.mean, sum / double(m.size()), 1e-9) << name;
    EXPECT_NEAR(result.ate.stats_m.max, max, 1e-9) << name;
    EXPECT_NEAR(result.S_G_E.scale, 1.0 / S_E_G.scale, 1e-12) << name;
    EXPECT_TRUE(testing::PosesNear(result.S_G_E.T_G_E, Inverse(S_E_G).T_G_E, 1e-9, 1e-10)) << name;
  }
}

TEST(TrajectoryEvaluationTest, YawAlignmentIgnoresRollAndPitchNoiseOfTheOrientations) {
  // The estimate is the ground truth in a frame yawed by 1.2 rad and shifted, with its
  // orientations perturbed by up to ~3 degrees of roll and pitch. The alignment uses positions
  // only, so it recovers the yaw and translation exactly; the orientation noise shows in the RPE.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> tilt(-0.05, 0.05);
  const io::Trajectory gt = Lissajous(500);
  const Sim3Transform S_E_G{1.0, core::SE3(core::RotationZ(1.2), Eigen::Vector3d(-4, 9, 0.5))};
  io::Trajectory est = Transformed(gt, S_E_G);
  for (io::StampedPose& pose : est.poses) {
    pose.T_W_B = core::SE3(pose.T_W_B.q() * core::ExpSO3(Eigen::Vector3d(tilt(rng), tilt(rng), 0)),
                           pose.T_W_B.t());
  }
  TrajectoryEvaluationOptions options;
  options.alignment = AlignmentMethod::kYaw;
  options.rpe_delta_m = 0.5;
  const TrajectoryEvaluation result = EvaluateTrajectory(gt, est, options).value();
  EXPECT_TRUE(testing::PosesNear(result.S_G_E.T_G_E, Inverse(S_E_G).T_G_E, 1e-10, 1e-12));
  EXPECT_LT(result.ate.stats_m.max, 1e-10);
  EXPECT_GT(result.rpe->rotation_deg.rmse, 0.5);
}

TEST(TrajectoryEvaluationTest, KittiAssociatesByIndex) {
  io::Trajectory gt = Lissajous(50);
  io::Trajectory est = gt;
  for (size_t i = 0; i < gt.poses.size(); ++i) gt.poses[i].t_ns = static_cast<core::TimeNs>(i);
  gt.source_format = io::TrajectoryFormat::kKitti;
  const TrajectoryEvaluation result = EvaluateTrajectory(gt, est, {}).value();
  EXPECT_EQ(result.association, AssociationMethod::kIndex);
  EXPECT_EQ(result.pairs.size(), 50u);
  EXPECT_LT(result.ate.stats_m.rmse, 1e-12);
  est.poses.pop_back();
  EXPECT_EQ(EvaluateTrajectory(gt, est, {}).status().message(),
            "association by index needs equal pose counts: ground truth has 50 poses, the "
            "estimate 49");
}

TEST(TrajectoryEvaluationTest, DisjointTimesAreAnError) {
  const io::Trajectory gt = Lissajous(101);
  io::Trajectory est = gt;
  for (io::StampedPose& pose : est.poses) pose.t_ns += 10 * core::kNsPerSecond;
  EXPECT_EQ(EvaluateTrajectory(gt, est, {}).status().message(),
            "no estimated pose within 10.000 ms of a ground-truth pose (ground truth 1.000 s .. "
            "2.000 s, estimate 11.000 s .. 12.000 s)");
}

TEST(TrajectoryEvaluationTest, InvalidOptions) {
  TrajectoryEvaluationOptions options;
  options.rpe_delta_m = -1.0;
  EXPECT_EQ(options.Validate().message(),
            "rpe_delta_m must be a positive number of metres, got -1.000000");
}

}  // namespace
}  // namespace longmap::eval

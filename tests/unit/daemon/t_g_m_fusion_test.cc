#include "daemon/t_g_m_fusion.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::daemon {
namespace {

constexpr double kDeg = M_PI / 180.0;

core::SE3 Yaw(double yaw_rad, const Eigen::Vector3d& t) {
  return core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())), t);
}

class TGmFusionTest : public ::testing::Test {
 protected:
  // The robot walks along x in M, turning slowly; a result every 0.25 s.
  core::SE3 T_M_I(int k) const {
    return Yaw(0.02 * k, Eigen::Vector3d(0.5 * k, 0.1 * std::sin(0.1 * k), 0.0));
  }
  core::TimeNs T(int k) const { return core::SecondsToNs(0.25 * k); }

  LocalizationMeasurement Measure(int k, const core::SE3& T_G_M, double sigma_m = 0.03,
                                  double sigma_rad = 0.2 * kDeg) {
    core::Vector6d xi;
    for (int i = 0; i < 3; ++i) xi[i] = sigma_m * normal_(rng_);
    for (int i = 3; i < 6; ++i) xi[i] = sigma_rad * normal_(rng_);
    LocalizationMeasurement m;
    m.t_ns = T(k);
    m.T_M_I = T_M_I(k);
    m.T_G_I = T_G_M * T_M_I(k) * core::SE3::Exp(xi);
    m.covariance_I.setZero();
    m.covariance_I.diagonal() << core::Vector6d::Constant(sigma_m * sigma_m).head<3>(),
        core::Vector6d::Constant(sigma_rad * sigma_rad).head<3>();
    m.num_inliers = 80;
    return m;
  }

  // Feeds `n` good results from k0 on; returns the last decision.
  FusionDecision FeedGood(TGmFusion* fusion, int k0, int n, const core::SE3& T_G_M) {
    FusionDecision d = FusionDecision::kPendingBootstrap;
    for (int k = k0; k < k0 + n; ++k) d = fusion->Add(Measure(k, T_G_M));
    return d;
  }

  const core::SE3 truth_ = Yaw(30.0 * kDeg, Eigen::Vector3d(10.0, -5.0, 0.2));
  std::mt19937 rng_{7};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

TEST_F(TGmFusionTest, ConvergesOnTheTrueTransformFromNoisyResults) {
  TGmFusion fusion{FusionOptions{}};
  EXPECT_FALSE(fusion.has_estimate());
  EXPECT_EQ(fusion.State(0), LocalizationState::kNotLocalized);
  FeedGood(&fusion, 0, 60, truth_);
  ASSERT_TRUE(fusion.has_estimate());
  // 60 results of 3 cm / 0.2 deg noise: the filtered estimate is much better than one result.
  EXPECT_TRUE(testing::PosesNear(fusion.T_G_M(), truth_, /*max_translation_m=*/0.02,
                                 /*max_rotation_rad=*/0.15 * kDeg));
  EXPECT_EQ(fusion.counters().bootstraps, 1u);
  EXPECT_EQ(fusion.counters().accepted, 58u);  // 2 went into the bootstrap
  EXPECT_EQ(fusion.State(T(59)), LocalizationState::kLocalized);
  // The covariance shrank below a single result's floor (5 cm).
  EXPECT_LT(std::sqrt(fusion.covariance()(0, 0)), 0.05);
}

TEST_F(TGmFusionTest, BootstrapNeedsTwoAgreeingResults) {
  TGmFusion fusion{FusionOptions{}};
  // A wrong first result (3 m off) is not trusted alone ...
  LocalizationMeasurement wrong = Measure(0, Yaw(30.0 * kDeg, Eigen::Vector3d(13.0, -5.0, 0.2)));
  EXPECT_EQ(fusion.Add(wrong), FusionDecision::kPendingBootstrap);
  // ... nor is the first good one, which disagrees with it ...
  EXPECT_EQ(fusion.Add(Measure(1, truth_)), FusionDecision::kPendingBootstrap);
  EXPECT_FALSE(fusion.has_estimate());
  // ... the second good one agrees with the first good one.
  EXPECT_EQ(fusion.Add(Measure(2, truth_)), FusionDecision::kBootstrapped);
  EXPECT_TRUE(testing::PosesNear(fusion.T_G_M(), truth_, 0.15, 1.0 * kDeg));
}

TEST_F(TGmFusionTest, PlantedBadResultsAreRejectedAndLeaveTheEstimate) {
  TGmFusion fusion{FusionOptions{}};
  FeedGood(&fusion, 0, 20, truth_);
  ASSERT_TRUE(fusion.has_estimate());
  const core::SE3 before = fusion.T_G_M();

  LocalizationMeasurement few = Measure(20, truth_);
  few.num_inliers = 12;  // < min_inliers 20
  EXPECT_EQ(fusion.Add(few), FusionDecision::kRejectedInliers);

  // Gravity: a map pose whose T_G_M rolls by 8 degrees.
  LocalizationMeasurement tilted = Measure(21, truth_);
  tilted.T_G_I =
      core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(8.0 * kDeg, Eigen::Vector3d::UnitX())),
                Eigen::Vector3d::Zero()) *
      tilted.T_G_I;
  EXPECT_EQ(fusion.Add(tilted), FusionDecision::kRejectedTilt);

  // A 5 m jump (beyond max_translation_jump_m = 2 m).
  LocalizationMeasurement jump = Measure(22, Yaw(30.0 * kDeg, Eigen::Vector3d(15.0, -5.0, 0.2)));
  EXPECT_EQ(fusion.Add(jump), FusionDecision::kRejectedJump);

  // 0.5 m off: within the hard limits but far outside the covariance.
  LocalizationMeasurement off = Measure(23, Yaw(30.0 * kDeg, Eigen::Vector3d(10.5, -5.0, 0.2)));
  EXPECT_EQ(fusion.Add(off), FusionDecision::kRejectedGate);

  EXPECT_TRUE(testing::PosesNear(fusion.T_G_M(), before, 1e-12, 1e-12));
  EXPECT_EQ(fusion.counters().rejected_inliers, 1u);
  EXPECT_EQ(fusion.counters().rejected_tilt, 1u);
  EXPECT_EQ(fusion.counters().rejected_jump, 1u);
  EXPECT_EQ(fusion.counters().rejected_gate, 1u);
  // Good results are accepted again right after.
  EXPECT_EQ(fusion.Add(Measure(24, truth_)), FusionDecision::kAccepted);
}

TEST_F(TGmFusionTest, ConsistentContradictionReplacesTheEstimate) {
  FusionOptions options;
  TGmFusion fusion{options};
  FeedGood(&fusion, 0, 20, truth_);
  // The VIO frame jumped 3 m (e.g. a reset): every later result contradicts the estimate, and
  // they agree with each other.
  const core::SE3 moved = Yaw(31.0 * kDeg, Eigen::Vector3d(13.0, -5.0, 0.2));
  for (int i = 0; i < options.max_consecutive_rejections - 1; ++i) {
    EXPECT_TRUE(IsRejection(fusion.Add(Measure(20 + i, moved)))) << i;
  }
  EXPECT_EQ(fusion.Add(Measure(20 + options.max_consecutive_rejections, moved)),
            FusionDecision::kBootstrapped);
  EXPECT_TRUE(testing::PosesNear(fusion.T_G_M(), moved, 0.15, 1.0 * kDeg));
  EXPECT_EQ(fusion.counters().bootstraps, 2u);
}

TEST_F(TGmFusionTest, IsolatedOutliersNeverReplaceTheEstimate) {
  TGmFusion fusion{FusionOptions{}};
  FeedGood(&fusion, 0, 10, truth_);
  // Alternate outliers (each somewhere else) with good results for a long time.
  for (int i = 0; i < 30; ++i) {
    const core::SE3 outlier =
        Yaw(30.0 * kDeg, Eigen::Vector3d(10.0 + 3.0 * (i % 5 + 1), -5.0, 0.2));
    EXPECT_TRUE(IsRejection(fusion.Add(Measure(10 + 2 * i, outlier))));
    EXPECT_EQ(fusion.Add(Measure(11 + 2 * i, truth_)), FusionDecision::kAccepted);
  }
  EXPECT_EQ(fusion.counters().bootstraps, 1u);
  EXPECT_TRUE(testing::PosesNear(fusion.T_G_M(), truth_, 0.03, 0.2 * kDeg));
}

TEST_F(TGmFusionTest, StaleAfterTheTimeoutAndResetForgets) {
  FusionOptions options;
  options.localized_timeout_s = 5.0;
  TGmFusion fusion{options};
  FeedGood(&fusion, 0, 4, truth_);
  EXPECT_EQ(fusion.State(T(3) + core::SecondsToNs(4.9)), LocalizationState::kLocalized);
  EXPECT_EQ(fusion.State(T(3) + core::SecondsToNs(5.1)), LocalizationState::kStale);
  EXPECT_NEAR(fusion.AgeS(T(3) + core::SecondsToNs(2.0)), 2.0, 1e-9);
  const core::SE3 last = fusion.T_G_M();
  fusion.Reset();
  EXPECT_FALSE(fusion.has_estimate());
  EXPECT_EQ(fusion.State(T(3)), LocalizationState::kNotLocalized);
  EXPECT_TRUE(testing::PosesNear(fusion.T_G_M(), last, 0.0, 0.0));  // held until re-bootstrap
  EXPECT_EQ(fusion.Add(Measure(4, truth_)), FusionDecision::kPendingBootstrap);
}

TEST(TiltTest, YawHasNoTiltAndRollHasItsAngle) {
  EXPECT_NEAR(TiltRad(Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()))), 0.0,
              1e-12);
  EXPECT_NEAR(TiltRad(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))), 0.1,
              1e-12);
}

}  // namespace
}  // namespace longmap::daemon

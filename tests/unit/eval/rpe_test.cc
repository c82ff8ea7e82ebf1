#include "shared/eval/rpe.h"

#include <cmath>

#include <gtest/gtest.h>

#include "shared/core/so3.h"

namespace longmap::eval {
namespace {

core::SE3 At(double x, double y = 0.0, double z = 0.0, double yaw_rad = 0.0) {
  return core::SE3(core::RotationZ(yaw_rad), Eigen::Vector3d(x, y, z));
}

std::vector<std::pair<size_t, size_t>> Pairs(const std::vector<PoseIndexPair>& pairs) {
  std::vector<std::pair<size_t, size_t>> out;
  for (const PoseIndexPair& p : pairs) out.emplace_back(p.i, p.j);
  return out;
}

using P = std::vector<std::pair<size_t, size_t>>;

TEST(RpeTest, PairsFollowEvosPathRule) {
  // Steps 0.5 0.5 0.75 0.25 0.25 0.75 0.5 0.75 (exact in binary). With delta 1 the path reaches
  // 1 at poses 2, 4, 6 and 8 (1.25); evo pairs consecutive marks and skips pose 0 -> 2.
  const std::vector<core::SE3> gt = {At(0),    At(0.5), At(1),   At(1.75), At(2),
                                     At(2.25), At(3),   At(3.5), At(4.25)};
  EXPECT_EQ(Pairs(PairsByPathLength(gt, 1.0)), (P{{2, 4}, {4, 6}, {6, 8}}));
  // Path length, not displacement: out and back counts twice. 3-4-5 steps of 1.25 m.
  const std::vector<core::SE3> back_and_forth = {At(0), At(0.75, 1), At(0), At(0.75, 1), At(0)};
  EXPECT_EQ(Pairs(PairsByPathLength(back_and_forth, 1.25)), (P{{1, 2}, {2, 3}, {3, 4}}));
  EXPECT_EQ(Pairs(PairsByPathLength(back_and_forth, 2.5)), (P{{2, 4}}));
  EXPECT_TRUE(PairsByPathLength(back_and_forth, 2.6).empty());
}

TEST(RpeTest, ErrorsByHand) {
  // Ground truth: unit steps along x, delta 1 -> pairs (1,2), (2,3), (3,4).
  const std::vector<core::SE3> gt = {At(0), At(1), At(2), At(3), At(4)};
  // Estimate: exact up to pose 2, then pose 3 is 0.5 m off in y and pose 4 yawed by 30 degrees.
  const double yaw = 30.0 * M_PI / 180.0;
  const std::vector<core::SE3> est = {At(0), At(1), At(2), At(3, 0.5), At(4, 0, 0, yaw)};
  const RpeResult rpe = ComputeRpe(gt, est, 1.0).value();
  ASSERT_EQ(Pairs(rpe.pairs), (P{{1, 2}, {2, 3}, {3, 4}}));
  // (1,2): both relatives are (I, (1,0,0)): error 0.
  // (2,3): gt (I, (1,0,0)), est (I, (1,0.5,0)): E = (I, (0,0.5,0)), 0.5 m, 0 deg.
  // (3,4): est_3^-1 est_4 = (Rz(30), (1,-0.5,0)); E = (I,(-1,0,0)) (Rz(30), (1,-0.5,0))
  //        = (Rz(30), (0,-0.5,0)): 0.5 m, 30 deg.
  ASSERT_EQ(rpe.translation_errors_m.size(), 3u);
  EXPECT_NEAR(rpe.translation_errors_m[0], 0.0, 1e-15);
  EXPECT_NEAR(rpe.translation_errors_m[1], 0.5, 1e-15);
  EXPECT_NEAR(rpe.translation_errors_m[2], 0.5, 1e-15);
  EXPECT_NEAR(rpe.rotation_errors_deg[0], 0.0, 1e-12);
  EXPECT_NEAR(rpe.rotation_errors_deg[1], 0.0, 1e-12);
  EXPECT_NEAR(rpe.rotation_errors_deg[2], 30.0, 1e-12);
  EXPECT_NEAR(rpe.translation_m.rmse, std::sqrt((0.25 + 0.25) / 3.0), 1e-15);
  EXPECT_NEAR(rpe.rotation_deg.rmse, std::sqrt(900.0 / 3.0), 1e-12);
  EXPECT_NEAR(rpe.translation_m.mean, 1.0 / 3.0, 1e-15);
  EXPECT_EQ(rpe.translation_m.count, 3u);
}

TEST(RpeTest, RelativeMotionIsInTheFirstPosesFrame) {
  // Ground truth heading +y (yaw 90 deg) moves 1 m along world y, i.e. 1 m forward (body x). The
  // estimate heads +x and moves 1 m along world y, i.e. 1 m to its left (body y). Positions alone
  // agree, yet E = (I, (-1,0,0)) (I, (0,1,0)) = (I, (-1,1,0)): sqrt(2) m.
  const std::vector<core::SE3> gt = {At(0, 0, 0, M_PI / 2), At(0, 1, 0, M_PI / 2),
                                     At(0, 2, 0, M_PI / 2)};
  const std::vector<core::SE3> est = {At(0, 0), At(0, 1), At(0, 2)};
  const RpeResult rpe = ComputeRpe(gt, est, 1.0).value();
  ASSERT_EQ(Pairs(rpe.pairs), (P{{1, 2}}));
  EXPECT_NEAR(rpe.translation_errors_m[0], std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(rpe.rotation_errors_deg[0], 0.0, 1e-12);
}

TEST(RpeTest, InvariantToARigidTransformOfTheEstimateNotToItsScale) {
  std::vector<core::SE3> gt, est;
  for (int i = 0; i < 20; ++i) {
    const double s = 0.3 * i;
    gt.push_back(core::SE3(core::ExpSO3(Eigen::Vector3d(0.1 * s, 0.2, s)),
                           Eigen::Vector3d(std::cos(s), std::sin(s), 0.1 * s)));
    est.push_back(gt.back() * core::SE3::Exp((core::Vector6d() << 0.01 * std::sin(7 * s), 0.02, 0.0,
                                              0.003 * i, 0.0, 0.01)
                                                 .finished()));
  }
  const core::SE3 T(core::ExpSO3(Eigen::Vector3d(1, -2, 0.5)), Eigen::Vector3d(10, 20, 30));
  std::vector<core::SE3> moved, scaled;
  for (const core::SE3& e : est) {
    moved.push_back(T * e);
    scaled.push_back(core::SE3(e.q(), 2.0 * e.t()));
  }
  const RpeResult a = ComputeRpe(gt, est, 0.5).value();
  const RpeResult b = ComputeRpe(gt, moved, 0.5).value();
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  ASSERT_GT(a.pairs.size(), 2u);
  EXPECT_NEAR(a.translation_m.rmse, b.translation_m.rmse, 1e-12);
  EXPECT_NEAR(a.rotation_deg.rmse, b.rotation_deg.rmse, 1e-9);
  EXPECT_GT(ComputeRpe(gt, scaled, 0.5).value().translation_m.rmse, a.translation_m.rmse + 0.1);
}

TEST(RpeTest, TooShortOrInvalidDeltaIsAnError) {
  const std::vector<core::SE3> gt = {At(0), At(1), At(2)};
  EXPECT_EQ(ComputeRpe(gt, gt, 1.5).status().message(),
            "RPE delta 1.5 m gives no pose pair: a pair needs two stretches of at least delta on "
            "the ground-truth path, which is 2 m long");
  EXPECT_EQ(ComputeRpe(gt, gt, 0.0).status().message(),
            "RPE delta must be a positive number of metres, got 0.000000");
}

}  // namespace
}  // namespace longmap::eval

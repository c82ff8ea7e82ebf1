#include "shared/eval/map_alignment.h"

#include <cmath>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::eval {
namespace {

// A map whose keyframes' estimated poses T_G_I are their true poses T_W_I seen from G, with
// T_W_G known; the first `with_ground_truth` of them carry the truth, and the others are 5 m off
// (what they are does not matter: without truth they take no part).
loc::LocalizationMap MapWithKeyframes(const core::SE3& T_W_G, int keyframes,
                                      int with_ground_truth) {
  std::vector<loc::LocalizationKeyframe> frames;
  for (int i = 0; i < keyframes; ++i) {
    const double s = 0.2 * i;
    const core::SE3 T_W_I(core::ExpSO3(Eigen::Vector3d(0.0, 0.0, 0.4 * s)),
                          Eigen::Vector3d(8.0 * std::sin(0.3 * s), 3.0 * s, 0.2 * std::cos(s)));
    loc::LocalizationKeyframe k;
    k.t_ns = i * core::kNsPerSecond;
    k.T_G_I = T_W_G.Inverse() * T_W_I;
    if (i < with_ground_truth) {
      k.T_W_I_ground_truth = T_W_I;
    } else {
      k.T_G_I = core::SE3(k.T_G_I.q(), k.T_G_I.t() + Eigen::Vector3d(5.0, 0.0, 0.0));
    }
    frames.push_back(k);
  }
  auto map = loc::LocalizationMap::FromParts({}, {}, {}, std::move(frames));
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  return std::move(map).value();
}

const core::SE3 kTrueT_W_G(core::ExpSO3(Eigen::Vector3d(0.0, 0.0, 1.1)),
                           Eigen::Vector3d(12.0, -4.0, 0.5));

TEST(MapAlignmentTest, RecoversTheMapsFrameFromItsKeyframesGroundTruth) {
  for (const AlignmentMethod method : {AlignmentMethod::kSe3, AlignmentMethod::kYaw}) {
    const auto T_W_G = AlignMapToGroundTruth(MapWithKeyframes(kTrueT_W_G, 30, 30), method);
    ASSERT_TRUE(T_W_G.ok()) << T_W_G.status().ToString();
    EXPECT_EQ(T_W_G->scale, 1.0);
    EXPECT_TRUE(testing::PosesNear(T_W_G->T_G_E, kTrueT_W_G, 1e-9, 1e-9))
        << AlignmentMethodName(method);
  }
}

TEST(MapAlignmentTest, UsesOnlyTheKeyframesWithGroundTruth) {
  const auto T_W_G =
      AlignMapToGroundTruth(MapWithKeyframes(kTrueT_W_G, 40, 25), AlignmentMethod::kSe3);
  ASSERT_TRUE(T_W_G.ok()) << T_W_G.status().ToString();
  EXPECT_TRUE(testing::PosesNear(T_W_G->T_G_E, kTrueT_W_G, 1e-9, 1e-9));
}

TEST(MapAlignmentTest, TooFewKeyframesWithGroundTruthIsAnErrorSayingHowMany) {
  const auto T_W_G =
      AlignMapToGroundTruth(MapWithKeyframes(kTrueT_W_G, 10, 2), AlignmentMethod::kSe3);
  ASSERT_FALSE(T_W_G.ok());
  EXPECT_EQ(T_W_G.status().message(),
            "the map's ground-truth alignment needs 3 keyframes with ground truth, the map has 2 "
            "(of 10)");
}

}  // namespace
}  // namespace longmap::eval

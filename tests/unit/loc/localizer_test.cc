#include "shared/loc/localizer.h"

#include <vector>

#include <gtest/gtest.h>

#include "shared/core/time.h"
#include "shared/sim/synthetic_map.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::loc {
namespace {

class LocalizerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new sim::AppearanceModel(sim::AppearanceModelOptions{});
    sim::SyntheticMapOptions options;
    options.num_keyframes = 400;
    options.num_landmarks = 5000;
    map_ = new sim::SyntheticMap(sim::GenerateSyntheticMap(options, *model_));
    const LocalizationDatabase& db = map_->database;
    auto projection = DescriptorProjection::Train(db.descriptors, db.landmark_of, ProjectionTrainingOptions{});
    ASSERT_TRUE(projection.ok()) << projection.status().ToString();
    MultiIndexBuildOptions build;
    build.num_words = 128;
    build.max_training_points = 20000;
    auto index = InvertedMultiIndex::Build(std::move(projection).value(), db, build);
    ASSERT_TRUE(index.ok()) << index.status().ToString();
    index_ = new InvertedMultiIndex(std::move(index).value());
  }
  static void TearDownTestSuite() {
    delete index_;
    delete map_;
    delete model_;
  }
  static sim::AppearanceModel* model_;
  static sim::SyntheticMap* map_;
  static InvertedMultiIndex* index_;
};
sim::AppearanceModel* LocalizerTest::model_ = nullptr;
sim::SyntheticMap* LocalizerTest::map_ = nullptr;
InvertedMultiIndex* LocalizerTest::index_ = nullptr;

TEST_F(LocalizerTest, LocalizesQueriesNearTheMapAndReportsEveryStage) {
  core::ManualClock clock;  // timings are not asserted; a manual clock keeps them exactly 0
  auto localizer = Localizer::Create(index_, map_->database.p_G_landmarks, LocalizerOptions{}, &clock);
  ASSERT_TRUE(localizer.ok()) << localizer.status().ToString();
  sim::FastNormalSampler rng(77);
  const core::SE3 T_I_C = core::SE3::Exp((core::Vector6d() << 0.05, 0.0, -0.02, 0.0, 0.0, 1.5707).finished());
  int localized = 0;
  for (uint32_t keyframe : {40u, 150u, 260u, 350u}) {
    const sim::SyntheticQuery q = sim::GenerateSyntheticQuery(*map_, *model_, keyframe, sim::SyntheticQueryOptions{}, &rng);
    LocalizationQuery query;
    query.bearings_C = q.bearings_C;
    query.descriptors = q.descriptors;
    query.focal_length_px = map_->options.focal_length_px;
    query.T_I_C = T_I_C;
    const LocalizationResult result = localizer->Localize(query);
    ASSERT_TRUE(result.localized()) << "keyframe " << keyframe << ": "
                                    << LocalizationStatusName(result.status) << " / "
                                    << PoseOutcomeName(result.pose_outcome);
    ++localized;
    EXPECT_TRUE(testing::PosesNear(result.T_G_C, q.T_G_C, 0.05, 0.005)) << "keyframe " << keyframe;
    ASSERT_TRUE(result.T_G_I.has_value());
    EXPECT_TRUE(testing::PosesNear(*result.T_G_I, q.T_G_C * T_I_C.Inverse(), 0.05, 0.005));
    ASSERT_TRUE(result.covariance_I.has_value());
    EXPECT_GT(result.covariance_C.diagonal().minCoeff(), 0.0);
    EXPECT_GE(result.inliers.size(), 10u);
    for (const Correspondence& c : result.inliers) {
      EXPECT_EQ(q.true_landmark[c.query], static_cast<int64_t>(c.landmark))
          << "an inlier matched a keypoint to the wrong landmark";
    }
    EXPECT_GT(result.num_matches, result.num_correspondences);
    EXPECT_EQ(result.timings.total_ms, 0.0);
  }
  EXPECT_EQ(localized, 4);
}

TEST_F(LocalizerTest, RejectsAFrameOfUnmappedStructure) {
  auto localizer = Localizer::Create(index_, map_->database.p_G_landmarks, LocalizerOptions{});
  ASSERT_TRUE(localizer.ok());
  sim::FastNormalSampler rng(78);
  sim::SyntheticQueryOptions unmapped;
  unmapped.num_map_keypoints = 0;
  unmapped.num_distractors = 700;
  for (int i = 0; i < 5; ++i) {
    const sim::SyntheticQuery q = sim::GenerateSyntheticQuery(*map_, *model_, 100 + 50 * i, unmapped, &rng);
    LocalizationQuery query;
    query.bearings_C = q.bearings_C;
    query.descriptors = q.descriptors;
    query.focal_length_px = map_->options.focal_length_px;
    const LocalizationResult result = localizer->Localize(query);
    EXPECT_FALSE(result.localized()) << "a frame with no mapped landmark was localized";
    EXPECT_NE(result.status, LocalizationStatus::kLocalized);
  }
}

TEST_F(LocalizerTest, RefusesALandmarkTableShorterThanTheIndexNeeds) {
  const std::vector<Eigen::Vector3d> too_few(10, Eigen::Vector3d::Zero());
  auto localizer = Localizer::Create(index_, too_few, LocalizerOptions{});
  ASSERT_FALSE(localizer.ok());
  EXPECT_EQ(localizer.status().message(),
            "localizer: the index refers to landmark 4999 but only 10 landmark positions were given");
}

TEST(LocalizerOptionsTest, CreateValidatesOptions) {
  LocalizerOptions options;
  options.ransac.min_inlier_ratio = 2.0;
  InvertedMultiIndex index;
  auto localizer = Localizer::Create(&index, {}, options);
  ASSERT_FALSE(localizer.ok());
  EXPECT_EQ(localizer.status().message(),
            "pose RANSAC: min_inliers must be >= 3 and min_inlier_ratio in [0, 1]");
}

}  // namespace
}  // namespace longmap::loc

#include "daemon/localization_stage.h"

#include <gtest/gtest.h>

#include "shared/sim/synthetic_map.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::daemon {
namespace {

// A small synthetic localization map (shared/sim/synthetic_map.h) and a rig whose camera 0 has
// the map's pinhole intrinsics.
class LocalizationStageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new sim::AppearanceModel(sim::AppearanceModelOptions{});
    sim::SyntheticMapOptions options;
    options.num_keyframes = 300;
    options.num_landmarks = 4000;
    map_ = new sim::SyntheticMap(sim::GenerateSyntheticMap(options, *model_));
    const loc::LocalizationDatabase& db = map_->database;
    auto projection = loc::DescriptorProjection::Train(db.descriptors, db.landmark_of,
                                                       loc::ProjectionTrainingOptions{});
    ASSERT_TRUE(projection.ok()) << projection.status().ToString();
    loc::MultiIndexBuildOptions build;
    build.num_words = 64;
    build.max_training_points = 20000;
    auto index = loc::InvertedMultiIndex::Build(std::move(projection).value(), db, build);
    ASSERT_TRUE(index.ok()) << index.status().ToString();
    index_ = new loc::InvertedMultiIndex(std::move(index).value());
  }
  static void TearDownTestSuite() {
    delete index_;
    delete map_;
    delete model_;
  }

  static sensors::Rig Rig(const core::SE3& T_I_C) {
    sensors::Rig rig;
    const sim::SyntheticMapOptions& o = map_->options;
    rig.cameras.push_back(sensors::RigCamera{
        "cam0",
        sensors::Camera::Create(sensors::CameraModelType::kPinholeRadtan, o.width_px, o.height_px,
                                {o.focal_length_px, o.focal_length_px, o.width_px / 2.0,
                                 o.height_px / 2.0, 0.0, 0.0, 0.0, 0.0})
            .value(),
        T_I_C, 20.0});
    return rig;
  }

  static LocalizationMapHandle Handle(const std::string& name) {
    LocalizationMapHandle h;
    h.index = index_;
    h.p_G_landmarks = map_->database.p_G_landmarks;
    h.description = name;
    return h;
  }

  static sim::AppearanceModel* model_;
  static sim::SyntheticMap* map_;
  static loc::InvertedMultiIndex* index_;
  const core::SE3 T_I_C_ = core::SE3::Exp(
      (core::Vector6d() << 0.05, 0.0, -0.02, -1.5707963, 0.0, -1.5707963).finished());
  core::ManualClock clock_;
};
sim::AppearanceModel* LocalizationStageTest::model_ = nullptr;
sim::SyntheticMap* LocalizationStageTest::map_ = nullptr;
loc::InvertedMultiIndex* LocalizationStageTest::index_ = nullptr;

TEST_F(LocalizationStageTest, QueriesGiveTheBodyPoseInTheMap) {
  auto stage = LocalizationStage::Create(Rig(T_I_C_), LocalizationStage::Options{}, &clock_);
  ASSERT_TRUE(stage.ok()) << stage.status().ToString();
  EXPECT_FALSE((*stage)->has_map());
  ASSERT_TRUE((*stage)->Install(Handle("synthetic")).ok());
  EXPECT_TRUE((*stage)->has_map());
  sim::FastNormalSampler rng(5);
  for (uint32_t keyframe : {30u, 120u, 250u}) {
    const sim::SyntheticQuery q =
        sim::GenerateSyntheticQuery(*map_, *model_, keyframe, sim::SyntheticQueryOptions{}, &rng);
    const LocalizationQueryOutcome out = (*stage)->QueryDescriptors(q.bearings_C, q.descriptors);
    ASSERT_TRUE(out.queried);
    EXPECT_EQ(out.map_generation, 1u);
    ASSERT_TRUE(out.result.localized()) << loc::LocalizationStatusName(out.result.status);
    ASSERT_TRUE(out.result.T_G_I.has_value());
    EXPECT_TRUE(testing::PosesNear(*out.result.T_G_I, q.T_G_C * T_I_C_.Inverse(),
                                   /*max_translation_m=*/0.05, /*max_rotation_rad=*/0.005));
  }
}

TEST_F(LocalizationStageTest, BadMapsAreRejectedAndTheOldOneStays) {
  auto stage = LocalizationStage::Create(Rig(T_I_C_), LocalizationStage::Options{}, &clock_);
  ASSERT_TRUE(stage.ok());
  ASSERT_EQ((*stage)->Install(Handle("good")).value(), 1u);

  LocalizationMapHandle empty;
  empty.description = "empty.loc";
  const auto no_index = (*stage)->Install(empty);
  ASSERT_FALSE(no_index.ok());
  EXPECT_EQ(no_index.status().message(), "empty.loc: the map has no localization index");

  LocalizationMapHandle truncated = Handle("truncated.loc");
  truncated.p_G_landmarks = truncated.p_G_landmarks.first(100);
  const auto short_table = (*stage)->Install(truncated);
  ASSERT_FALSE(short_table.ok());
  EXPECT_EQ(short_table.status().message(),
            "truncated.loc: 100 landmark positions, the index refers to " +
                std::to_string(index_->landmark_bound()));

  // The good map is still the one used.
  sim::FastNormalSampler rng(9);
  const sim::SyntheticQuery q =
      sim::GenerateSyntheticQuery(*map_, *model_, 100, sim::SyntheticQueryOptions{}, &rng);
  const LocalizationQueryOutcome out = (*stage)->QueryDescriptors(q.bearings_C, q.descriptors);
  EXPECT_EQ(out.map_generation, 1u);
  EXPECT_TRUE(out.result.localized());
}

TEST_F(LocalizationStageTest, AReloadIsSwappedInAtTheNextQuery) {
  auto stage = LocalizationStage::Create(Rig(T_I_C_), LocalizationStage::Options{}, &clock_);
  ASSERT_TRUE(stage.ok());
  ASSERT_TRUE((*stage)->Install(Handle("first")).ok());
  sim::FastNormalSampler rng(3);
  const sim::SyntheticQuery q =
      sim::GenerateSyntheticQuery(*map_, *model_, 60, sim::SyntheticQueryOptions{}, &rng);
  EXPECT_EQ((*stage)->QueryDescriptors(q.bearings_C, q.descriptors).map_generation, 1u);
  ASSERT_EQ((*stage)->Install(Handle("second")).value(), 2u);
  const LocalizationQueryOutcome out = (*stage)->QueryDescriptors(q.bearings_C, q.descriptors);
  EXPECT_EQ(out.map_generation, 2u);
  EXPECT_TRUE(out.result.localized());
}

TEST_F(LocalizationStageTest, TooFewKeypointsOrNoMapIsNotAQuery) {
  auto stage = LocalizationStage::Create(Rig(T_I_C_), LocalizationStage::Options{}, &clock_);
  ASSERT_TRUE(stage.ok());
  sim::FastNormalSampler rng(4);
  const sim::SyntheticQuery q =
      sim::GenerateSyntheticQuery(*map_, *model_, 60, sim::SyntheticQueryOptions{}, &rng);
  EXPECT_FALSE((*stage)->QueryDescriptors(q.bearings_C, q.descriptors).queried);  // no map yet
  ASSERT_TRUE((*stage)->Install(Handle("m")).ok());
  const auto few = (*stage)->QueryDescriptors(std::span(q.bearings_C).first(10),
                                              std::span(q.descriptors).first(10));
  EXPECT_FALSE(few.queried);
  EXPECT_EQ(few.num_keypoints, 10);
}

TEST_F(LocalizationStageTest, CameraOutsideTheRigIsAnError) {
  LocalizationStage::Options options;
  options.camera_index = 1;
  const auto stage = LocalizationStage::Create(Rig(T_I_C_), options, &clock_);
  ASSERT_FALSE(stage.ok());
  EXPECT_EQ(stage.status().message(), "localization camera 1 is not in the rig (1 cameras)");
}

}  // namespace
}  // namespace longmap::daemon

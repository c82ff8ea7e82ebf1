#include "shared/loc/frame_localizer.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "shared/sim/synthetic_map.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::loc {
namespace {

// A small synthetic localization map (shared/sim/synthetic_map.h) and a rig whose camera 0 has
// the map's pinhole intrinsics.
class FrameLocalizerTest : public ::testing::Test {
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
sim::AppearanceModel* FrameLocalizerTest::model_ = nullptr;
sim::SyntheticMap* FrameLocalizerTest::map_ = nullptr;
loc::InvertedMultiIndex* FrameLocalizerTest::index_ = nullptr;

TEST_F(FrameLocalizerTest, QueriesGiveTheBodyPoseInTheMap) {
  auto localizer = FrameLocalizer::Create(Rig(T_I_C_), FrameLocalizerOptions{}, &clock_);
  ASSERT_TRUE(localizer.ok()) << localizer.status().ToString();
  EXPECT_FALSE((*localizer)->has_map());
  ASSERT_TRUE((*localizer)->Install(Handle("synthetic")).ok());
  EXPECT_TRUE((*localizer)->has_map());
  sim::FastNormalSampler rng(5);
  for (uint32_t keyframe : {30u, 120u, 250u}) {
    const sim::SyntheticQuery q =
        sim::GenerateSyntheticQuery(*map_, *model_, keyframe, sim::SyntheticQueryOptions{}, &rng);
    const FrameLocalization out = (*localizer)->LocalizeDescribed(q.bearings_C, q.descriptors);
    ASSERT_TRUE(out.queried);
    EXPECT_EQ(out.map_generation, 1u);
    ASSERT_TRUE(out.result.localized()) << loc::LocalizationStatusName(out.result.status);
    ASSERT_TRUE(out.result.T_G_I.has_value());
    EXPECT_TRUE(testing::PosesNear(*out.result.T_G_I, q.T_G_C * T_I_C_.Inverse(),
                                   /*max_translation_m=*/0.05, /*max_rotation_rad=*/0.005));
  }
}

TEST_F(FrameLocalizerTest, BadMapsAreRejectedAndTheOldOneStays) {
  auto localizer = FrameLocalizer::Create(Rig(T_I_C_), FrameLocalizerOptions{}, &clock_);
  ASSERT_TRUE(localizer.ok());
  ASSERT_EQ((*localizer)->Install(Handle("good")).value(), 1u);

  LocalizationMapHandle empty;
  empty.description = "empty.loc";
  const auto no_index = (*localizer)->Install(empty);
  ASSERT_FALSE(no_index.ok());
  EXPECT_EQ(no_index.status().message(), "empty.loc: the map has no localization index");

  LocalizationMapHandle truncated = Handle("truncated.loc");
  truncated.p_G_landmarks = truncated.p_G_landmarks.first(100);
  const auto short_table = (*localizer)->Install(truncated);
  ASSERT_FALSE(short_table.ok());
  EXPECT_EQ(short_table.status().message(),
            "truncated.loc: 100 landmark positions, the index refers to " +
                std::to_string(index_->landmark_bound()));

  // The good map is still the one used.
  sim::FastNormalSampler rng(9);
  const sim::SyntheticQuery q =
      sim::GenerateSyntheticQuery(*map_, *model_, 100, sim::SyntheticQueryOptions{}, &rng);
  const FrameLocalization out = (*localizer)->LocalizeDescribed(q.bearings_C, q.descriptors);
  EXPECT_EQ(out.map_generation, 1u);
  EXPECT_TRUE(out.result.localized());
}

TEST_F(FrameLocalizerTest, AReloadIsSwappedInAtTheNextQuery) {
  auto localizer = FrameLocalizer::Create(Rig(T_I_C_), FrameLocalizerOptions{}, &clock_);
  ASSERT_TRUE(localizer.ok());
  ASSERT_TRUE((*localizer)->Install(Handle("first")).ok());
  sim::FastNormalSampler rng(3);
  const sim::SyntheticQuery q =
      sim::GenerateSyntheticQuery(*map_, *model_, 60, sim::SyntheticQueryOptions{}, &rng);
  EXPECT_EQ((*localizer)->LocalizeDescribed(q.bearings_C, q.descriptors).map_generation, 1u);
  ASSERT_EQ((*localizer)->Install(Handle("second")).value(), 2u);
  const FrameLocalization out = (*localizer)->LocalizeDescribed(q.bearings_C, q.descriptors);
  EXPECT_EQ(out.map_generation, 2u);
  EXPECT_TRUE(out.result.localized());
}

TEST_F(FrameLocalizerTest, TooFewKeypointsOrNoMapIsNotAQuery) {
  auto localizer = FrameLocalizer::Create(Rig(T_I_C_), FrameLocalizerOptions{}, &clock_);
  ASSERT_TRUE(localizer.ok());
  sim::FastNormalSampler rng(4);
  const sim::SyntheticQuery q =
      sim::GenerateSyntheticQuery(*map_, *model_, 60, sim::SyntheticQueryOptions{}, &rng);
  EXPECT_FALSE((*localizer)->LocalizeDescribed(q.bearings_C, q.descriptors).queried);  // no map yet
  ASSERT_TRUE((*localizer)->Install(Handle("m")).ok());
  const auto few = (*localizer)->LocalizeDescribed(std::span(q.bearings_C).first(10),
                                                   std::span(q.descriptors).first(10));
  EXPECT_FALSE(few.queried);
  EXPECT_EQ(few.num_keypoints, 10);
}

TEST_F(FrameLocalizerTest, CameraOutsideTheRigIsAnError) {
  FrameLocalizerOptions options;
  options.camera_index = 1;
  const auto localizer = FrameLocalizer::Create(Rig(T_I_C_), options, &clock_);
  ASSERT_FALSE(localizer.ok());
  EXPECT_EQ(localizer.status().message(), "localization camera 1 is not in the rig (1 cameras)");
}

TEST(LongestTracksFirstTest, LongestFirstTiesInGivenOrderCappedAtMaxCount) {
  const std::vector<int> lengths = {2, 7, 3, 7, 1, 3};
  EXPECT_EQ(LongestTracksFirst(lengths, 10), (std::vector<uint32_t>{1, 3, 2, 5, 0, 4}));
  EXPECT_EQ(LongestTracksFirst(lengths, 3), (std::vector<uint32_t>{1, 3, 2}));
  EXPECT_TRUE(LongestTracksFirst({}, 5).empty());
}

// Image-level behaviour without a map: which keypoints a frame is queried with.
class FrameLocalizerImageTest : public ::testing::Test {
 protected:
  static sensors::Rig Rig() {
    sensors::Rig rig;
    rig.cameras.push_back(sensors::RigCamera{
        "cam0",
        sensors::Camera::Create(sensors::CameraModelType::kPinholeRadtan, kWidth, kHeight,
                                {400.0, 400.0, kWidth / 2.0, kHeight / 2.0, 0.0, 0.0, 0.0, 0.0})
            .value(),
        core::SE3(), 20.0});
    return rig;
  }
  // Textured enough for FAST and BRISK everywhere.
  static cv::Mat NoiseImage() {
    cv::Mat image(kHeight, kWidth, CV_8UC1);
    cv::RNG rng(7);
    rng.fill(image, cv::RNG::UNIFORM, 0, 256);
    return image;
  }
  // 20 x 15 points, all at least 30 px inside the border (describable), track length 1 + i % 9.
  void MakeTracks() {
    for (int r = 0; r < 15; ++r) {
      for (int c = 0; c < 20; ++c) {
        points_.emplace_back(30.0f + 29.0f * static_cast<float>(c),
                             30.0f + 28.0f * static_cast<float>(r));
        lengths_.push_back(1 + static_cast<int>(lengths_.size()) % 9);
      }
    }
  }

  static constexpr int kWidth = 640;
  static constexpr int kHeight = 480;
  core::ManualClock clock_;
  std::vector<cv::Point2f> points_;
  std::vector<int> lengths_;
};

TEST_F(FrameLocalizerImageTest, TrackedKeypointsAreCappedAtMaxKeypoints) {
  MakeTracks();
  FrameLocalizerOptions options;
  options.max_keypoints = 120;
  auto localizer = FrameLocalizer::Create(Rig(), options, &clock_);
  ASSERT_TRUE(localizer.ok()) << localizer.status().ToString();
  const auto out = (*localizer)->Localize({NoiseImage(), points_, lengths_});
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->keypoints, KeypointSource::kTracked);
  EXPECT_EQ(out->num_keypoints, 120);
  EXPECT_FALSE(out->queried);  // no map
}

TEST_F(FrameLocalizerImageTest, WithoutTracksOrInDetectedModeTheImageIsDetected) {
  MakeTracks();
  auto tracked_mode = FrameLocalizer::Create(Rig(), FrameLocalizerOptions{}, &clock_);
  ASSERT_TRUE(tracked_mode.ok());
  const auto untracked = (*tracked_mode)->Localize({.image = NoiseImage()});
  ASSERT_TRUE(untracked.ok()) << untracked.status().ToString();
  EXPECT_EQ(untracked->keypoints, KeypointSource::kDetected);
  // GridDetector fills its budget on noise; BRISK describes all of them (13 px border).
  EXPECT_EQ(untracked->num_keypoints, features::GridDetectorOptions{}.max_features);

  FrameLocalizerOptions detected;
  detected.keypoints = KeypointSource::kDetected;
  auto detected_mode = FrameLocalizer::Create(Rig(), detected, &clock_);
  ASSERT_TRUE(detected_mode.ok());
  const auto with_tracks = (*detected_mode)->Localize({NoiseImage(), points_, lengths_});
  ASSERT_TRUE(with_tracks.ok());
  EXPECT_EQ(with_tracks->keypoints, KeypointSource::kDetected);
  EXPECT_EQ(with_tracks->num_keypoints, untracked->num_keypoints);
}

TEST_F(FrameLocalizerImageTest, ANonGreyImageIsAnError) {
  auto localizer = FrameLocalizer::Create(Rig(), FrameLocalizerOptions{}, &clock_);
  ASSERT_TRUE(localizer.ok());
  const auto empty = (*localizer)->Localize({});
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().message(),
            "localizer: camera cam0: expected a non-empty 8-bit grey image");
  const auto color = (*localizer)->Localize({.image = cv::Mat(kHeight, kWidth, CV_8UC3)});
  EXPECT_FALSE(color.ok());
}

TEST_F(FrameLocalizerImageTest, InvalidOptionsAreRejectedAtCreate) {
  FrameLocalizerOptions options;
  options.min_keypoints = 600;
  const auto localizer = FrameLocalizer::Create(Rig(), options, &clock_);
  ASSERT_FALSE(localizer.ok());
  EXPECT_EQ(localizer.status().message(),
            "localizer: min_keypoints: must be in [3, max_keypoints = 500], got 600");
}

}  // namespace
}  // namespace longmap::loc

#include "shared/features/feature_tracker.h"

#include <algorithm>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "tests/unit/features/textured_scene.h"

namespace longmap::features {
namespace {

// A 376x240 pinhole camera (f = 300 px) gliding and turning over a textured plane 2 m away.
class FeatureTrackerTest : public ::testing::TestWithParam<bool> {
 protected:
  FeatureTrackerTest() {
    plane_.texture = testing::MakeTexture(1024, 1024, /*seed=*/5);
    plane_.depth_m = 2.0;
    plane_.texels_per_m = 150.0;
    options_.detector.max_features = 200;
  }

  // Frame k: 2 cm right, 1 cm down and 0.4 deg of yaw per frame (~8 px of flow).
  static core::SE3 Pose(int k) {
    return core::SE3(core::ExpSO3(Eigen::Vector3d(0.0, 0.007 * k, 0.002 * k)),
                     Eigen::Vector3d(0.02 * k, 0.01 * k, 0.0));
  }

  testing::TexturedPlane plane_;
  sensors::Camera camera_ = testing::PinholeCamera(376, 240, 300.0);
  FeatureTrackerOptions options_;
};

TEST_P(FeatureTrackerTest, TracksFollowTheTrueMotionWithPersistentUniqueIds) {
  const bool with_rotation = GetParam();
  TrackIdGenerator ids;
  auto tracker = FeatureTracker::Create(camera_, options_, &ids);
  ASSERT_TRUE(tracker.ok()) << tracker.status().ToString();

  struct FirstSeen {
    int frame;
    cv::Point2f uv;
  };
  std::map<TrackId, FirstSeen> first_seen;
  std::set<TrackId> ended;
  uint64_t last_issued = 0;
  std::vector<double> errors;
  constexpr int kFrames = 8;
  for (int k = 0; k < kFrames; ++k) {
    const cv::Mat image = testing::RenderPlane(plane_, camera_, Pose(k));
    const Eigen::Matrix3d R_Ccur_Cprev = k > 0 ? (Pose(k).R().transpose() * Pose(k - 1).R()).eval()
                                               : Eigen::Matrix3d::Identity().eval();
    const auto stats = tracker->Process(image, with_rotation && k > 0 ? &R_Ccur_Cprev : nullptr);
    ASSERT_TRUE(stats.ok()) << stats.status().ToString();
    const FrameFeatures& f = tracker->features();
    ASSERT_EQ(f.points_px.size(), f.size());
    ASSERT_EQ(f.bearings.size(), f.size());
    EXPECT_LE(f.size(), 200u);
    EXPECT_GE(f.size(), 170u) << "frame " << k;
    EXPECT_EQ(stats->num_tracked + stats->num_new, static_cast<int>(f.size()));
    if (k > 0) {
      EXPECT_EQ(stats->rejection,
                with_rotation ? OutlierRejection::kTwoPoint : OutlierRejection::kFivePoint);
      // Nearly every track continues: the rest left the image or was judged unreliable.
      EXPECT_GE(stats->num_tracked, static_cast<int>(0.85 * stats->num_previous)) << "frame " << k;
      EXPECT_LE(stats->num_ransac_rejected, 4) << "frame " << k;
    }

    std::set<TrackId> in_frame;
    for (size_t i = 0; i < f.size(); ++i) {
      const TrackId id = f.track_ids[i];
      ASSERT_TRUE(id.valid());
      EXPECT_TRUE(in_frame.insert(id).second) << "duplicate id in a frame";
      EXPECT_EQ(ended.count(id), 0u) << "an ended track came back";
      auto it = first_seen.find(id);
      if (it == first_seen.end()) {
        EXPECT_GT(id.value(), last_issued) << "a new track reused an id";
        EXPECT_EQ(f.track_lengths[i], 1);
        first_seen[id] = {k, f.points_px[i]};
        continue;
      }
      EXPECT_EQ(f.track_lengths[i], k - it->second.frame + 1);
      // Against the truth from where the track started: KLT drift included.
      Eigen::Vector2d truth;
      ASSERT_TRUE(testing::TransferPixel(plane_, camera_, Pose(it->second.frame),
                                         Eigen::Vector2d(it->second.uv.x, it->second.uv.y), camera_,
                                         Pose(k), &truth));
      errors.push_back((truth - Eigen::Vector2d(f.points_px[i].x, f.points_px[i].y)).norm());
    }
    for (const auto& [id, seen] : first_seen) {
      if (!in_frame.count(id)) ended.insert(id);
    }
    for (const TrackId& id : in_frame) last_issued = std::max(last_issued, id.value());
  }
  EXPECT_EQ(ids.last_issued(), last_issued);
  ASSERT_GT(errors.size(), 800u);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.15);
  EXPECT_LT(errors[errors.size() * 99 / 100], 0.5);
  EXPECT_LT(errors.back(), 1.0);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutImuRotation, FeatureTrackerTest, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "TwoPoint" : "FivePoint"; });

class FeatureTrackerOutlierTest : public FeatureTrackerTest {};

TEST_F(FeatureTrackerOutlierTest, IndependentlyMovingPatchIsRejectedByRansac) {
  // The camera moves 5 cm right (7.5 px of horizontal flow, horizontal epipolar lines); a
  // 120x90 px object in the middle moves 5 px down instead. KLT follows it perfectly, the
  // epipolar constraint does not allow it.
  TrackIdGenerator ids;
  auto tracker = FeatureTracker::Create(camera_, options_, &ids).value();
  const core::SE3 pose0 = core::SE3::Identity();
  const core::SE3 pose1(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.05, 0.0, 0.0));
  const cv::Mat image0 = testing::RenderPlane(plane_, camera_, pose0);
  cv::Mat image1 = testing::RenderPlane(plane_, camera_, pose1);
  const cv::Rect object(128, 75, 120, 90);
  image0(object - cv::Point(0, 5)).copyTo(image1(object));

  ASSERT_TRUE(tracker.Process(image0).ok());
  const FrameFeatures before = tracker.features();
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const auto stats = tracker.Process(image1, &R);
  ASSERT_TRUE(stats.ok());
  std::set<TrackId> survivors(tracker.features().track_ids.begin(),
                              tracker.features().track_ids.end());
  int on_object = 0, background = 0, background_kept = 0;
  for (size_t i = 0; i < before.size(); ++i) {
    const cv::Point2f& p = before.points_px[i];
    // Well inside the object in both images (windows never straddle its edge).
    if (p.x > object.x + 12 && p.x < object.br().x - 12 && p.y > object.y + 12 - 5 &&
        p.y < object.br().y - 12 - 5) {
      ++on_object;
      EXPECT_EQ(survivors.count(before.track_ids[i]), 0u) << "object track kept at " << p;
    } else if ((p.x < object.x - 20 || p.x > object.br().x + 20 || p.y < object.y - 20 ||
                p.y > object.br().y + 20) &&
               p.x > 25 && p.x < 350) {
      ++background;
      background_kept += survivors.count(before.track_ids[i]);
    }
  }
  ASSERT_GT(on_object, 10);
  EXPECT_GE(stats->num_ransac_rejected, on_object);
  EXPECT_GE(background_kept, static_cast<int>(0.95 * background));
}

TEST_F(FeatureTrackerOutlierTest, TrackersOfOneRigShareTheSessionsIdSpace) {
  TrackIdGenerator ids;
  auto left = FeatureTracker::Create(camera_, options_, &ids).value();
  auto right = FeatureTracker::Create(camera_, options_, &ids).value();
  const cv::Mat image = testing::RenderPlane(plane_, camera_, core::SE3::Identity());
  ASSERT_TRUE(left.Process(image).ok());
  ASSERT_TRUE(right.Process(image).ok());
  std::set<TrackId> all(left.features().track_ids.begin(), left.features().track_ids.end());
  for (const TrackId& id : right.features().track_ids) EXPECT_TRUE(all.insert(id).second);
  EXPECT_EQ(all.size(), ids.last_issued());

  // After a reset, the next image starts fresh tracks with fresh ids.
  const uint64_t before_reset = ids.last_issued();
  left.Reset();
  const auto stats = left.Process(image);
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->num_previous, 0);
  EXPECT_EQ(stats->num_tracked, 0);
  for (const TrackId& id : left.features().track_ids) EXPECT_GT(id.value(), before_reset);
}

TEST_F(FeatureTrackerOutlierTest, RejectsImagesOfTheWrongSize) {
  TrackIdGenerator ids;
  auto tracker = FeatureTracker::Create(camera_, options_, &ids).value();
  const auto stats = tracker.Process(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)));
  ASSERT_FALSE(stats.ok());
  EXPECT_EQ(stats.status().message(),
            "FeatureTracker::Process: image is 320x240, the camera 376x240");
  FeatureTrackerOptions bad = options_;
  bad.klt.max_iterations = 0;
  EXPECT_EQ(FeatureTracker::Create(camera_, bad, &ids).status().message(),
            "FeatureTrackerOptions.klt: KltOptions.max_iterations: expected >= 1, got 0");
}

}  // namespace
}  // namespace longmap::features

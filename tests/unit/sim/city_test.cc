// The rendered city as a feature detector and tracker see it: real EuRoC frames give
// 1,400-2,500 OpenCV BRISK keypoints at the default threshold, so rendered frames must average
// at least 800 spread over the image, and consecutive frames must give consistent tracks. Also
// the appearance knob swaps surfaces. (Routes: route_test.cc.)

#include <gtest/gtest.h>

#include <memory>
#include <set>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/video/tracking.hpp>

#include "shared/sim/city.h"
#include "shared/sim/route.h"
#include "shared/sim/session.h"
#include "shared/sim/sim_rig.h"
#include "shared/sim/sun_visibility.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::sim {
namespace {

class CityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    core::Expected<City> city = BuildCity(CityOptions{}, 7);
    ASSERT_TRUE(city.ok()) << city.status().ToString();
    city_ = new City(std::move(city).value());
    renderer_ = new SessionRenderer(&city_->world, DefaultSimRig(false), RenderOptions{});
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete city_;
  }

  static WalkTrajectory Walk(int session, double duration_s) {
    const Route route =
        PlanRoute(*city_, session, RouteMode::kOwn,
                  WalkTrajectory::RequiredRouteLength(duration_s, WalkOptions{}), 1.2, 7);
    return *WalkTrajectory::Create(route.polyline, duration_s, WalkOptions{}, 7);
  }

  // cam0 at trajectory times `times_s`, developed with auto exposure (first frame exact).
  static std::vector<cv::Mat> Frames(const Trajectory& walk, const std::vector<double>& times_s,
                                     double change) {
    SessionInput input;
    input.trajectory = &walk;
    input.appearance = Appearance::FromChange(change, 7);
    const SunVisibility shadows =
        SunVisibility::Compute(city_->world, input.appearance.sun_direction_W, 0.05, 2);
    std::vector<cv::Mat> frames;
    for (size_t k = 0; k < times_s.size(); ++k) {
      AutoExposure exposure{SensorOptions{}};
      frames.push_back(renderer_->RenderFrame(input, core::SecondsToNs(times_s[k]),
                                              SessionOptions{}, &shadows, &exposure,
                                              static_cast<int64_t>(k))[0]);
    }
    return frames;
  }

  static City* city_;
  static SessionRenderer* renderer_;
};

City* CityTest::city_ = nullptr;
SessionRenderer* CityTest::renderer_ = nullptr;

TEST_F(CityTest, BriskFindsAsManyKeypointsAsInRealStreetsSpreadOverTheImage) {
  const WalkTrajectory walk = Walk(0, 30.0);
  const std::vector<cv::Mat> frames = Frames(walk, {3.0, 9.0, 15.0, 21.0, 27.0}, 0.0);
  cv::Ptr<cv::BRISK> brisk = cv::BRISK::create();  // threshold 30, 3 octaves: OpenCV's default
  double total = 0.0;
  for (const cv::Mat& frame : frames) {
    std::vector<cv::KeyPoint> keypoints;
    brisk->detect(frame, keypoints);
    total += static_cast<double>(keypoints.size());
    // Spread: a 4 x 4 grid of cells, most of them with keypoints (the sky may leave a few empty).
    std::set<int> cells;
    for (const cv::KeyPoint& kp : keypoints) {
      cells.insert(static_cast<int>(kp.pt.y * 4 / frame.rows) * 4 +
                   static_cast<int>(kp.pt.x * 4 / frame.cols));
    }
    EXPECT_GE(cells.size(), 12u) << "keypoints in only " << cells.size() << " of 16 cells";
    EXPECT_GT(keypoints.size(), 400u);
  }
  EXPECT_GE(total / static_cast<double>(frames.size()), /*min_mean_keypoints=*/800.0);
}

TEST_F(CityTest, ConsecutiveFramesGiveConsistentKltTracks) {
  const WalkTrajectory walk = Walk(1, 20.0);
  const std::vector<cv::Mat> frames = Frames(walk, {12.0, 12.05}, 0.0);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(frames[0], corners, 600, 0.01, 8.0);
  ASSERT_GT(corners.size(), 300u);
  std::vector<cv::Point2f> forward, backward;
  std::vector<uchar> ok_f, ok_b;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(frames[0], frames[1], corners, forward, ok_f, err);
  cv::calcOpticalFlowPyrLK(frames[1], frames[0], forward, backward, ok_b, err);
  std::vector<cv::Point2f> p0, p1;
  for (size_t k = 0; k < corners.size(); ++k) {
    const cv::Point2f d = backward[k] - corners[k];
    if (ok_f[k] && ok_b[k] && d.dot(d) < 0.25f) {  // forward-backward error < 0.5 px
      p0.push_back(corners[k]);
      p1.push_back(forward[k]);
    }
  }
  EXPECT_GT(p0.size(), /*min_tracks=*/250u);
  // The tracks agree with one rigid motion: most are inliers of one fundamental matrix.
  std::vector<uchar> inliers;
  cv::findFundamentalMat(p0, p1, cv::FM_RANSAC, 1.0, 0.999, inliers);
  const double inlier_ratio =
      static_cast<double>(cv::countNonZero(inliers)) / static_cast<double>(p0.size());
  EXPECT_GT(inlier_ratio, 0.9);
}

TEST_F(CityTest, RenderingIsDeterministic) {
  const WalkTrajectory walk = Walk(0, 10.0);
  const std::vector<cv::Mat> a = Frames(walk, {5.0}, 0.5);
  const std::vector<cv::Mat> b = Frames(walk, {5.0}, 0.5);
  EXPECT_EQ(cv::norm(a[0], b[0], cv::NORM_INF), 0.0);
}

TEST_F(CityTest, AppearanceChangeSwapsSurfacesAndRelightsButKeepsFeatures) {
  int changeable = 0, swapped_half = 0;
  for (const Material& m : city_->world.materials()) {
    if (m.variant_texture < 0) continue;
    ++changeable;
    swapped_half += m.change_key < 0.5f;
  }
  EXPECT_GT(changeable, 6 * city_->num_changeable - 6);  // 6 faces per poster box
  EXPECT_NEAR(static_cast<double>(swapped_half) / changeable, 0.5, 0.2);

  const WalkTrajectory walk = Walk(0, 10.0);
  const cv::Mat before = Frames(walk, {6.0}, 0.0)[0];
  const cv::Mat after = Frames(walk, {6.0}, 1.0)[0];
  cv::Mat diff;
  cv::absdiff(before, after, diff);
  EXPECT_GT(cv::mean(diff)[0], 8.0) << "months later should look different";
  std::vector<cv::KeyPoint> keypoints;
  cv::BRISK::create()->detect(after, keypoints);
  EXPECT_GT(keypoints.size(), 600u);
}

}  // namespace
}  // namespace longmap::sim

// The VIO engine (shared/vio/odometry.h: the real front end with KLT and stereo matching, and the
// estimator) on short rendered sessions of the simulated city with the nuisances a camera brings:
// strong motion blur, and a lighting change in the middle of the session (the scene darkens at once
// to a third, the auto exposure follows over a few frames, like walking into shade). Each must
// degrade gracefully: no loss, finite plausible states, an ATE within a bound. The sim rig at half
// resolution (376x240) and 3.5 s of walking keep the rendering to seconds (rendered_walk.h);
// frames are rendered in memory (SessionRenderer::RenderFrame, what SessionRenderer::Write does
// per frame) so that the illumination can change per frame without a new simulator knob.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "shared/core/resource_usage.h"
#include "shared/sim/session.h"
#include "shared/vio/odometry.h"
#include "tests/unit/vio/rendered_walk.h"
#include "tests/unit/vio/vio_run.h"

namespace longmap::vio {
namespace {

constexpr double kDurationS = 4.5;  // 1 s standing (static start), then walking

struct Nuisance {
  int motion_blur_samples = 1;
  double exposure_time_s = 0.004;
  double dark_from_s = -1.0;  // from here on the illumination is scaled by dark_gain
  double dark_gain = 1.0;
};

struct RunSummary {
  int frames_tracked = 0;
  int lost = 0;
  int resets = 0;
  double ate_rmse_m = 0.0;
  double distance_m = 0.0;
  double max_speed_mps = 0.0;
  bool all_finite = true;
  std::vector<int> tracked;            // per tracking frame, landmarks with a factor
  std::vector<double> mean_intensity;  // per frame, cam0 (to see the lighting change happen)
};

class RenderedNuisanceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing::RenderedWalkOptions options;
    options.duration_s = kDurationS;
    walk_ = std::make_unique<testing::RenderedWalk>(testing::MakeRenderedWalk(options));
  }
  static void TearDownTestSuite() { walk_.reset(); }

  static RunSummary Run(const Nuisance& nuisance) {
    RunSummary summary;
    const testing::RenderedWalk& w = *walk_;
    const sim::SessionRenderer renderer(&w.city->world, w.rig, sim::RenderOptions{});
    sim::SessionInput input = w.input;
    sim::SessionOptions session;
    session.motion_blur_samples = nuisance.motion_blur_samples;
    session.exposure_time_s = nuisance.exposure_time_s;
    const sim::SunVisibility shadows = renderer.Shadows(input, session);
    sim::AutoExposure exposure(session.sensor);
    const double base_gain = input.appearance.gain;

    OdometryOptions options;
    // A quarter of the pixels: the budget that keeps maplab's feature density (as ingest_test).
    options.frontend.tracker.detector.max_features = 300;
    options.frontend.tracker.detector.border_px = 13;
    auto odometry = Odometry::Create(w.rig, options);
    EXPECT_TRUE(odometry.ok()) << odometry.status().ToString();
    if (!odometry.ok()) return summary;

    const std::vector<sim::GroundTruthSample>& truth = w.imu.ground_truth;
    std::vector<Eigen::Vector3d> p_est, p_true;
    size_t next_imu = 0;
    for (size_t k = 0; k < w.frame_times.size(); ++k) {
      const core::TimeNs t_ns = w.frame_times[k];
      const bool dark =
          nuisance.dark_from_s >= 0.0 &&
          core::NsToSeconds(t_ns - testing::RenderedWalk::kT0Ns) >= nuisance.dark_from_s;
      input.appearance.gain = dark ? base_gain * nuisance.dark_gain : base_gain;
      const std::vector<cv::Mat> images =
          renderer.RenderFrame(input, t_ns, session, &shadows, &exposure, static_cast<int64_t>(k));
      summary.mean_intensity.push_back(cv::mean(images[0])[0]);
      while (next_imu < w.imu.samples.size() && w.imu.samples[next_imu].t_ns <= t_ns) {
        EXPECT_TRUE((*odometry)->AddImu(w.imu.samples[next_imu]).ok());
        ++next_imu;
      }
      auto result = (*odometry)->AddFrame(t_ns, images);
      EXPECT_TRUE(result.ok()) << result.status().ToString();
      if (!result.ok()) return summary;
      const VioResult& r = result->vio;
      if (r.status == VioStatus::kLost) ++summary.lost;
      if (r.status != VioStatus::kTracking) continue;
      ++summary.frames_tracked;
      summary.tracked.push_back(r.num_tracked_landmarks);
      summary.all_finite =
          summary.all_finite && r.state.T_M_I.t().allFinite() && r.state.v_M.allFinite();
      summary.max_speed_mps = std::max(summary.max_speed_mps, r.state.v_M.norm());
      // Frames fall on IMU samples, which carry the ground truth.
      const auto gt = std::lower_bound(
          truth.begin(), truth.end(), t_ns,
          [](const sim::GroundTruthSample& s, core::TimeNs t) { return s.t_ns < t; });
      if (gt == truth.end() || gt->t_ns != t_ns) continue;
      p_est.push_back(r.state.T_M_I.t());
      p_true.push_back(gt->T_W_I.t());
    }
    summary.resets = (*odometry)->num_resets();
    if (p_est.size() >= 3) {
      const testing::TrajectoryScore score =
          testing::ScoreTrajectory(p_est, p_true, /*with_scale=*/false);
      summary.ate_rmse_m = score.ate_rmse_m;
      summary.distance_m = score.distance_m;
    }
    return summary;
  }

  static void Print(const char* name, const RunSummary& s) {
    std::vector<double> tracked(s.tracked.begin(), s.tracked.end());
    std::printf(
        "%s: %d frames tracked, %d lost, ATE %.4f m over %.2f m (%.2f %%), tracked "
        "landmarks p50 %.0f min %.0f\n",
        name, s.frames_tracked, s.lost, s.ate_rmse_m, s.distance_m,
        s.distance_m > 0 ? 100.0 * s.ate_rmse_m / s.distance_m : 0.0,
        tracked.empty() ? 0.0 : core::Percentile(tracked, 0.5),
        tracked.empty() ? 0.0 : *std::min_element(tracked.begin(), tracked.end()));
  }

  // What every nuisance run must keep.
  static void ExpectGraceful(const RunSummary& s, double max_ate_fraction_of_distance) {
    const double frames = kDurationS * 20.0;
    // The static start takes static_window_s = 0.5 s of the 1 s of standing.
    EXPECT_GT(s.frames_tracked, frames - /*max_untracked_frames=*/20);
    EXPECT_EQ(s.lost, 0);
    EXPECT_EQ(s.resets, 0);
    EXPECT_TRUE(s.all_finite);
    EXPECT_LT(s.max_speed_mps, /*max_speed_mps=*/3.0);  // the walk's 1.25 m/s and its sway
    EXPECT_GT(s.distance_m, 3.0);
    EXPECT_LT(s.ate_rmse_m, max_ate_fraction_of_distance * s.distance_m);
  }

  static std::unique_ptr<testing::RenderedWalk> walk_;
};

std::unique_ptr<testing::RenderedWalk> RenderedNuisanceTest::walk_;

TEST_F(RenderedNuisanceTest, StrongMotionBlurDegradesGracefully) {
  // 20 ms exposure (5x the default) averaged over 4 renders: at 1.25 m/s and the walk's sway,
  // features smear over a few pixels even at half resolution.
  Nuisance blur;
  blur.motion_blur_samples = 4;
  blur.exposure_time_s = 0.02;
  const RunSummary s = Run(blur);
  Print("motion blur", s);
  ExpectGraceful(s, /*max_ate_fraction_of_distance=*/0.02);
}

TEST_F(RenderedNuisanceTest, ADarkenedStretchWithAutoExposureDegradesGracefully) {
  Nuisance dark;
  dark.dark_from_s = 2.5;  // while walking
  dark.dark_gain = 0.3;
  const RunSummary s = Run(dark);
  Print("lighting change", s);
  // The change happened: the frame after it is much darker, and auto exposure recovers most of
  // the brightness within a second.
  const size_t at = static_cast<size_t>(2.5 * 20.0);
  ASSERT_GT(s.mean_intensity.size(), at + 20);
  EXPECT_LT(s.mean_intensity[at], 0.6 * s.mean_intensity[at - 1]);
  EXPECT_GT(s.mean_intensity[at + 20], 0.7 * s.mean_intensity[at - 1]);
  // KLT's brightness constancy breaks at the jump: the tracks die at once (measured: 1 tracked
  // landmark left), the IMU bridges the frames until new tracks have landmarks, and the median
  // frame keeps its support: over a quarter of the tracked-landmark budget (measured 74 of 200).
  std::vector<double> tracked(s.tracked.begin(), s.tracked.end());
  ASSERT_FALSE(tracked.empty());
  EXPECT_GT(core::Percentile(tracked, 0.5), LandmarkOptions{}.max_landmarks / 4);
  ExpectGraceful(s, /*max_ate_fraction_of_distance=*/0.02);
}

}  // namespace
}  // namespace longmap::vio

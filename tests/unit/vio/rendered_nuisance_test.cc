// The real front end (shared/vio/visual_frontend.h: KLT, stereo matching) and the estimator on
// short rendered sessions of the simulated city with the nuisances a camera brings: strong
// motion blur, and a lighting change in the middle of the session (the scene darkens at once to
// a third, the auto exposure follows over a few frames, like walking into shade). Each must
// degrade gracefully: no loss, finite plausible states, an ATE within a bound. The sim rig at half
// resolution (376x240) and 3.5 s of walking keep the rendering to seconds; frames are rendered in
// memory (SessionRenderer::RenderFrame, what SessionRenderer::Write does per frame) so that the
// illumination can change per frame without a new simulator knob.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "shared/core/resource_usage.h"
#include "shared/sim/city.h"
#include "shared/sim/imu_synth.h"
#include "shared/sim/route.h"
#include "shared/sim/session.h"
#include "shared/sim/sim_rig.h"
#include "shared/sim/walk_trajectory.h"
#include "shared/vio/vio_estimator.h"
#include "shared/vio/visual_frontend.h"
#include "tests/unit/vio/vio_run.h"

namespace longmap::vio {
namespace {

constexpr double kDurationS = 4.5;  // 1 s standing (static start), then walking
constexpr core::TimeNs kT0Ns = 1'000'000'000'000;

// The sim rig at half resolution: f and the principal point halve in the pixel-centre
// convention, u' = (u + 0.5) / 2 - 0.5; the distortion acts on normalized coordinates.
sensors::Rig HalfResolutionRig() {
  sensors::Rig rig = sim::DefaultSimRig(/*stereo=*/true);
  for (sensors::RigCamera& c : rig.cameras) {
    std::vector<double> p = c.camera.params();
    p[0] /= 2.0;
    p[1] /= 2.0;
    p[2] = (p[2] + 0.5) / 2.0 - 0.5;
    p[3] = (p[3] + 0.5) / 2.0 - 0.5;
    auto half =
        sensors::Camera::Create(c.camera.type(), c.camera.width() / 2, c.camera.height() / 2, p);
    EXPECT_TRUE(half.ok()) << half.status().ToString();
    c.camera = *half;
  }
  return rig;
}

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
    sim::CityOptions city_options;
    city_options.streets_x = 2;
    city_options.streets_y = 2;
    core::Expected<sim::City> city = sim::BuildCity(city_options, 5);
    ASSERT_TRUE(city.ok()) << city.status().ToString();
    city_ = std::make_unique<sim::City>(std::move(city).value());
    sim::WalkOptions walk_options;
    walk_options.still_s = 1.0;
    walk_options.ramp_s = 1.0;
    const sim::Route route =
        sim::PlanRoute(*city_, 0, sim::RouteMode::kOwn,
                       sim::WalkTrajectory::RequiredRouteLength(kDurationS, walk_options), 1.2, 5);
    core::Expected<sim::WalkTrajectory> walk =
        sim::WalkTrajectory::Create(route.polyline, kDurationS, walk_options, 5);
    ASSERT_TRUE(walk.ok()) << walk.status().ToString();
    walk_ = std::make_unique<sim::WalkTrajectory>(std::move(walk).value());
    rig_ = std::make_unique<sensors::Rig>(HalfResolutionRig());
    imu_ = std::make_unique<sim::ImuData>(
        sim::SynthesizeImu(*walk_, rig_->imu, kT0Ns, sim::ImuSynthOptions{}, 5));
  }
  static void TearDownTestSuite() {
    imu_.reset();
    rig_.reset();
    walk_.reset();
    city_.reset();
  }

  static RunSummary Run(const Nuisance& nuisance) {
    RunSummary summary;
    const sim::SessionRenderer renderer(&city_->world, *rig_, sim::RenderOptions{});
    sim::SessionInput input;
    input.trajectory = walk_.get();
    input.t0_ns = kT0Ns;
    input.appearance = sim::Appearance::FromChange(0.0, 5);
    input.noise_seed = 5;
    sim::SessionOptions session;
    session.motion_blur_samples = nuisance.motion_blur_samples;
    session.exposure_time_s = nuisance.exposure_time_s;
    const sim::SunVisibility shadows = renderer.Shadows(input, session);
    sim::AutoExposure exposure(session.sensor);
    const double base_gain = input.appearance.gain;

    VisualFrontendOptions frontend_options;
    // A quarter of the pixels: the budget that keeps maplab's feature density (as ingest_test).
    frontend_options.tracker.detector.max_features = 300;
    frontend_options.tracker.detector.border_px = 13;
    auto frontend = VisualFrontend::Create(*rig_, frontend_options);
    EXPECT_TRUE(frontend.ok()) << frontend.status().ToString();
    auto estimator = VioEstimator::Create(*rig_, VioOptions{});
    EXPECT_TRUE(estimator.ok()) << estimator.status().ToString();
    if (!frontend.ok() || !estimator.ok()) return summary;

    const std::vector<sim::GroundTruthSample>& truth = imu_->ground_truth;
    std::vector<Eigen::Vector3d> p_est, p_true;
    size_t next_imu = 0;
    const std::vector<core::TimeNs> times = renderer.FrameTimes(kT0Ns, kDurationS);
    for (size_t k = 0; k < times.size(); ++k) {
      const core::TimeNs t_ns = times[k];
      const bool dark =
          nuisance.dark_from_s >= 0.0 && core::NsToSeconds(t_ns - kT0Ns) >= nuisance.dark_from_s;
      input.appearance.gain = dark ? base_gain * nuisance.dark_gain : base_gain;
      const std::vector<cv::Mat> images =
          renderer.RenderFrame(input, t_ns, session, &shadows, &exposure, static_cast<int64_t>(k));
      summary.mean_intensity.push_back(cv::mean(images[0])[0]);
      while (next_imu < imu_->samples.size() && imu_->samples[next_imu].t_ns <= t_ns) {
        (*frontend)->AddImu(imu_->samples[next_imu]);
        EXPECT_TRUE(estimator->AddImu(imu_->samples[next_imu]).ok());
        ++next_imu;
      }
      auto observations = (*frontend)->Process(t_ns, images);
      EXPECT_TRUE(observations.ok()) << observations.status().ToString();
      if (!observations.ok()) return summary;
      auto result = estimator->AddFrame(*observations);
      EXPECT_TRUE(result.ok()) << result.status().ToString();
      if (!result.ok()) return summary;
      const VioResult& r = *result;
      if (r.status == VioStatus::kLost) ++summary.lost;
      if (r.status != VioStatus::kTracking) continue;
      ++summary.frames_tracked;
      summary.tracked.push_back(r.num_tracked_landmarks);
      summary.all_finite =
          summary.all_finite && r.state.T_M_I.t().allFinite() && r.state.v_M.allFinite();
      summary.max_speed_mps = std::max(summary.max_speed_mps, r.state.v_M.norm());
      (*frontend)->SetGyroBias(r.state.gyro_bias);
      // Frames fall on IMU samples, which carry the ground truth.
      const auto gt = std::lower_bound(
          truth.begin(), truth.end(), t_ns,
          [](const sim::GroundTruthSample& s, core::TimeNs t) { return s.t_ns < t; });
      if (gt == truth.end() || gt->t_ns != t_ns) continue;
      p_est.push_back(r.state.T_M_I.t());
      p_true.push_back(gt->T_W_I.t());
    }
    summary.resets = estimator->num_resets();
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

  static std::unique_ptr<sim::City> city_;
  static std::unique_ptr<sim::WalkTrajectory> walk_;
  static std::unique_ptr<sensors::Rig> rig_;
  static std::unique_ptr<sim::ImuData> imu_;
};

std::unique_ptr<sim::City> RenderedNuisanceTest::city_;
std::unique_ptr<sim::WalkTrajectory> RenderedNuisanceTest::walk_;
std::unique_ptr<sensors::Rig> RenderedNuisanceTest::rig_;
std::unique_ptr<sim::ImuData> RenderedNuisanceTest::imu_;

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

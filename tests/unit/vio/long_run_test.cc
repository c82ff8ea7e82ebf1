// The estimator over a 5-minute session, and through stretches where the front end delivers only
// a handful of features: simulated projections (corridor_scene.h) with the IMU at EuRoC's noise
// densities and bias random walk, so that the runs take seconds instead of the hour a rendered
// 5-minute session costs.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "shared/eval/alignment.h"
#include "shared/vio/vio_estimator.h"
#include "tests/unit/vio/corridor_scene.h"
#include "tests/unit/vio/vio_run.h"

namespace longmap::vio {
namespace {

// Every result, lost ones included (they carry the last good state), is finite and plausible:
// speed within the scene's, no step between consecutive tracking frames beyond what the motion
// allows.
void ExpectPlausible(const testing::Scene& scene, const testing::RunResult& run,
                     double max_speed_mps, double max_step_m) {
  const VioResult* previous = nullptr;
  for (size_t f = 0; f < run.results.size(); ++f) {
    const VioResult& r = run.results[f];
    if (r.status == VioStatus::kInitializing) {
      previous = nullptr;
      continue;
    }
    ASSERT_TRUE(r.state.T_M_I.t().allFinite() && r.state.v_M.allFinite() &&
                r.state.T_M_I.q().coeffs().allFinite())
        << "frame " << f;
    EXPECT_LT(r.state.v_M.norm(), max_speed_mps) << "frame " << f;
    if (previous != nullptr && r.status == VioStatus::kTracking) {
      EXPECT_LT((r.state.T_M_I.t() - previous->state.T_M_I.t()).norm(), max_step_m)
          << "frame " << f << " t " << core::NsToSeconds(r.t_ns - scene.t0_ns) << " s";
    }
    previous = &r;
  }
}

testing::CorridorOptions LoopOptions(double duration_s, double frame_rate_hz) {
  testing::CorridorOptions o;
  o.shape = testing::CorridorShape::kLoop;
  o.duration_s = duration_s;
  o.frame_rate_hz = frame_rate_hz;
  o.max_features = 200;
  return o;
}

TEST(VioLongRun, FiveMinutesAroundACorridorLoopWithoutDivergence) {
  // 300 s at 10 Hz: 3.75 laps of a 120 m rounded square, 450 m.
  const testing::CorridorOptions scene_options = LoopOptions(300.0, 10.0);
  const testing::Scene scene = testing::MakeCorridorScene(scene_options);
  const testing::RunResult run = testing::RunEstimator(scene, VioEstimatorOptions{});
  ASSERT_GE(run.first_tracking_frame, 0);
  EXPECT_LE(run.first_tracking_frame, /*max_frames_to_initialize=*/20);
  EXPECT_EQ(run.num_lost, 0);
  EXPECT_EQ(run.results.back().num_resets, 0);
  ExpectPlausible(scene, run, /*max_speed_mps=*/4.0, /*max_step_m=*/0.5);

  const testing::TrajectoryScore whole =
      testing::ScoreTrajectory(run.p_est, run.p_true, /*with_scale=*/false);
  std::printf("5 min: ATE %.3f m over %.1f m (%.3f %%)\n", whole.ate_rmse_m, whole.distance_m,
              100.0 * whole.ate_rmse_m / whole.distance_m);
  EXPECT_GT(whole.distance_m, 400.0);
  // Measured: 0.26 m over 450 m (0.057 %); minutes 0.061 % to 0.128 %.
  EXPECT_LT(whole.ate_rmse_m, /*max_ate_fraction_of_distance=*/0.002 * whole.distance_m);
  // Each minute on its own (aligned on its own): no stretch where the estimate wanders off.
  const size_t per_minute = static_cast<size_t>(60.0 * scene_options.frame_rate_hz);
  for (size_t begin = 0; begin + per_minute / 2 < run.p_est.size(); begin += per_minute) {
    const size_t end = std::min(run.p_est.size(), begin + per_minute);
    const std::vector<Eigen::Vector3d> est(run.p_est.begin() + begin, run.p_est.begin() + end);
    const std::vector<Eigen::Vector3d> tru(run.p_true.begin() + begin, run.p_true.begin() + end);
    const testing::TrajectoryScore minute = testing::ScoreTrajectory(est, tru, false);
    std::printf("  minute %zu: ATE %.3f m over %.1f m (%.3f %%)\n", begin / per_minute,
                minute.ate_rmse_m, minute.distance_m,
                100.0 * minute.ate_rmse_m / minute.distance_m);
    EXPECT_LT(minute.ate_rmse_m, /*max_ate_fraction_of_distance=*/0.003 * minute.distance_m)
        << "minute " << begin / per_minute;
  }
  // Biases followed through their random walk.
  const VioResult& last = run.results.back();
  const NavState& truth = scene.frames.back().truth;
  EXPECT_LT((last.state.gyro_bias - truth.gyro_bias).norm(), /*max_gyro_bias_error=*/2e-3);
  EXPECT_LT((last.state.accel_bias - truth.accel_bias).norm(), /*max_accel_bias_error=*/0.1);
}

// The front end delivers 3 features for 0.5 s, then 4 for 3 s (a blank wall, a dark stretch):
// the short one is bridged on the IMU for up to max_weak_frames, the long one is reported lost
// (kTooFewFeatures) and reinitialized once features are back, and the trajectory after it
// continues in the same mission frame, close to the truth.
TEST(VioLongRun, FrameStretchesWithAHandfulOfFeaturesDegradeAndRecover) {
  testing::CorridorOptions scene_options = LoopOptions(60.0, 20.0);
  struct Stretch {
    double begin_s, end_s;
  };
  const std::vector<Stretch> stretches = {{20.0, 20.5}, {40.0, 43.0}};
  scene_options.dropouts = {{stretches[0].begin_s, stretches[0].end_s, /*max_features=*/3},
                            {stretches[1].begin_s, stretches[1].end_s, /*max_features=*/4}};
  const testing::Scene scene = testing::MakeCorridorScene(scene_options);
  const VioEstimatorOptions options;
  const InitializerOptions init;
  const testing::RunResult run = testing::RunEstimator(scene, options);
  ASSERT_GE(run.first_tracking_frame, 0);
  ExpectPlausible(scene, run, /*max_speed_mps=*/4.0, /*max_step_m=*/0.5);
  const auto t_of = [&](size_t f) { return core::NsToSeconds(run.results[f].t_ns - scene.t0_ns); };

  // Weak frames are reported as such (few tracked landmarks) while the IMU bridges them; after
  // max_weak_frames of them the frame is lost. Both stretches outlast that (0.5 s is 10 frames
  // at 20 Hz, and the frame after a stretch has only new tracks, no landmarks yet).
  std::vector<size_t> lost;
  for (size_t f = 0; f < run.results.size(); ++f) {
    const VioResult& r = run.results[f];
    for (const Stretch& s : stretches) {
      if (t_of(f) >= s.begin_s && t_of(f) < s.end_s && r.status == VioStatus::kTracking) {
        EXPECT_LT(r.num_tracked_landmarks, options.health.min_tracked_landmarks) << t_of(f) << " s";
      }
    }
    if (r.status != VioStatus::kLost) continue;
    lost.push_back(f);
    EXPECT_EQ(r.failure, FailureReason::kTooFewFeatures) << t_of(f) << " s";
  }
  ASSERT_EQ(lost.size(), stretches.size());
  const double frame_s = 1.0 / scene_options.frame_rate_hz;
  std::vector<size_t> recovered;
  for (size_t k = 0; k < stretches.size(); ++k) {
    EXPECT_GE(t_of(lost[k]), stretches[k].begin_s);
    EXPECT_LE(t_of(lost[k]), stretches[k].begin_s + (options.health.max_weak_frames + 2) * frame_s);
    size_t f = lost[k];
    while (f < run.results.size() && run.results[f].status != VioStatus::kTracking) ++f;
    ASSERT_LT(f, run.results.size()) << "never reinitialized after " << stretches[k].end_s;
    std::printf("stretch %.1f-%.1f s: lost at %.2f s, tracking again at %.2f s\n",
                stretches[k].begin_s, stretches[k].end_s, t_of(lost[k]), t_of(f));
    // The dynamic start needs dynamic_start.window_s of frames with features.
    EXPECT_LT(t_of(f),
              stretches[k].end_s + init.dynamic_start.window_s + /*max_reinit_delay_s=*/0.5);
    recovered.push_back(f);
  }
  EXPECT_EQ(run.results.back().num_resets, 2);
  EXPECT_EQ(run.results.back().status, VioStatus::kTracking);

  // The mission frame is the first segment's: align on it alone and score the later segments
  // in it. Without carrying the last good state over the gap on the IMU, the segment after the
  // 3 s stretch started 3.8 m off (the distance travelled in the gap); with it, 0.19 m.
  std::vector<Eigen::Vector3d> est, tru;
  for (size_t f = 0; f < lost[0]; ++f) {
    if (run.results[f].status != VioStatus::kTracking) continue;
    est.push_back(run.results[f].state.T_M_I.t());
    tru.push_back(scene.frames[f].truth.T_M_I.t());
  }
  const auto S = eval::AlignUmeyama(est, tru, /*with_scale=*/false);
  ASSERT_TRUE(S.ok()) << S.status().ToString();
  for (size_t k = 0; k < recovered.size(); ++k) {
    const size_t end = k + 1 < lost.size() ? lost[k + 1] : run.results.size();
    double max_error_m = 0.0;
    std::vector<Eigen::Vector3d> seg_est, seg_tru;
    for (size_t f = recovered[k]; f < end; ++f) {
      if (run.results[f].status != VioStatus::kTracking) continue;
      const Eigen::Vector3d p = run.results[f].state.T_M_I.t();
      max_error_m = std::max(max_error_m, (S.value() * p - scene.frames[f].truth.T_M_I.t()).norm());
      seg_est.push_back(p);
      seg_tru.push_back(scene.frames[f].truth.T_M_I.t());
    }
    const testing::TrajectoryScore own = testing::ScoreTrajectory(seg_est, seg_tru, false);
    std::printf(
        "segment after %.1f s: max error in the mission frame %.3f m; own ATE %.3f m over "
        "%.1f m\n",
        stretches[k].end_s, max_error_m, own.ate_rmse_m, own.distance_m);
    EXPECT_LT(max_error_m, /*max_mission_frame_error_m=*/0.4) << "after " << stretches[k].end_s;
    EXPECT_LT(own.ate_rmse_m, /*max_ate_fraction_of_distance=*/0.003 * own.distance_m);
  }
}

}  // namespace
}  // namespace longmap::vio

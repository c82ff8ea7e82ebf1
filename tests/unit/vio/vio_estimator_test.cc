#include "shared/vio/vio_estimator.h"

#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "tests/unit/vio/synthetic_vio_scene.h"
#include "tests/unit/vio/vio_run.h"

namespace longmap::vio {
namespace {

using testing::MakeScene;
using testing::RunEstimator;
using testing::SceneOptions;
using testing::ScoreTrajectory;

void Report(const char* name, const testing::TrajectoryScore& s) {
  std::printf("%s: distance %.1f m, ATE RMSE %.3f m (%.2f %%), scale %.3f\n", name, s.distance_m,
              s.ate_rmse_m, 100.0 * s.ate_rmse_m / s.distance_m, s.scale);
}

TEST(VioEstimator, StereoTracksTheTrajectory) {
  SceneOptions scene_options;
  scene_options.duration_s = 30.0;
  const testing::Scene scene = MakeScene(scene_options);
  const testing::RunResult run = RunEstimator(scene, VioEstimatorOptions{});
  ASSERT_GE(run.first_tracking_frame, 0);
  EXPECT_LE(run.first_tracking_frame, /*max_frames_to_initialize=*/30);
  EXPECT_EQ(run.num_lost, 0);
  const testing::TrajectoryScore score = ScoreTrajectory(run.p_est, run.p_true, false);
  Report("stereo 30 s", score);
  EXPECT_LT(score.ate_rmse_m, /*max_ate_fraction_of_distance=*/0.003 * score.distance_m);
  // The biases converge to the truth's neighbourhood.
  const VioResult& last = run.results.back();
  EXPECT_LT((last.state.gyro_bias - scene.frames.back().truth.gyro_bias).norm(), 2e-3);
  EXPECT_LT((last.state.accel_bias - scene.frames.back().truth.accel_bias).norm(), 0.1);
}

TEST(VioEstimator, MonoTracksTheTrajectoryUpToScale) {
  SceneOptions scene_options;
  scene_options.stereo = false;
  scene_options.duration_s = 30.0;
  const testing::Scene scene = MakeScene(scene_options);
  const testing::RunResult run = RunEstimator(scene, VioEstimatorOptions{});
  ASSERT_GE(run.first_tracking_frame, 0);
  EXPECT_EQ(run.num_lost, 0);
  const testing::TrajectoryScore score = ScoreTrajectory(run.p_est, run.p_true, true);
  Report("mono 30 s", score);
  // The mono start's scale is off by tens of percent and converges within ~10 s (see the
  // report): the whole run is held to 3.5 %, the second half, once converged, to 1 %.
  EXPECT_LT(score.ate_rmse_m, /*max_ate_fraction_of_distance=*/0.035 * score.distance_m);
  const size_t half = run.p_est.size() / 2;
  const testing::TrajectoryScore converged =
      ScoreTrajectory({run.p_est.begin() + half, run.p_est.end()},
                      {run.p_true.begin() + half, run.p_true.end()}, true);
  Report("mono 30 s, second half", converged);
  EXPECT_LT(converged.ate_rmse_m, /*max_ate_fraction_of_distance=*/0.01 * converged.distance_m);
  EXPECT_NEAR(converged.scale, 1.0, /*max_scale_error=*/0.02);
}

TEST(VioEstimator, StereoStaysBoundedOverALongerRun) {
  SceneOptions scene_options;
  scene_options.duration_s = 90.0;
  scene_options.seed = 8;
  const testing::Scene scene = MakeScene(scene_options);
  const testing::RunResult run = RunEstimator(scene, VioEstimatorOptions{});
  EXPECT_EQ(run.num_lost, 0);
  const testing::TrajectoryScore score = ScoreTrajectory(run.p_est, run.p_true, false);
  Report("stereo 90 s", score);
  EXPECT_LT(score.ate_rmse_m, /*max_ate_fraction_of_distance=*/0.003 * score.distance_m);
  // Speed and biases stay near the truth to the very end (no slow divergence). M and the truth's
  // frame differ by a yaw, so speeds are compared.
  const VioResult& last = run.results.back();
  const NavState& truth = scene.frames.back().truth;
  EXPECT_NEAR(last.state.v_M.norm(), truth.v_M.norm(), /*max_speed_error_mps=*/0.05);
  EXPECT_LT((last.state.gyro_bias - truth.gyro_bias).norm(), 2e-3);
}

TEST(VioEstimator, ReportsLossAndRecoversAfterABlackout) {
  SceneOptions scene_options;
  scene_options.duration_s = 25.0;
  scene_options.blackout_begin_s = 10.0;  // the cameras see nothing for 1.5 s
  scene_options.blackout_end_s = 11.5;
  const testing::Scene scene = MakeScene(scene_options);
  const testing::RunResult run = RunEstimator(scene, VioEstimatorOptions{});
  int lost_frame = -1, recovered_frame = -1;
  for (size_t f = 0; f < run.results.size(); ++f) {
    const VioResult& r = run.results[f];
    if (r.status == VioStatus::kLost && lost_frame < 0) {
      lost_frame = static_cast<int>(f);
      EXPECT_EQ(r.failure, FailureReason::kTooFewFeatures);
    }
    if (lost_frame >= 0 && recovered_frame < 0 && r.status == VioStatus::kTracking) {
      recovered_frame = static_cast<int>(f);
    }
  }
  ASSERT_GE(lost_frame, 0) << "the blackout was not detected";
  const double lost_t = core::NsToSeconds(scene.frames[lost_frame].observations.t_ns - scene.t0_ns);
  EXPECT_GT(lost_t, 10.0);
  EXPECT_LT(lost_t, 11.0);  // after max_weak_frames of dead reckoning
  ASSERT_GE(recovered_frame, 0) << "never reinitialized";
  const double recovered_t =
      core::NsToSeconds(scene.frames[recovered_frame].observations.t_ns - scene.t0_ns);
  EXPECT_LT(recovered_t, 11.5 + /*max_reinit_delay_s=*/1.5);
  EXPECT_EQ(run.results.back().num_resets, 1);
  EXPECT_EQ(run.results.back().status, VioStatus::kTracking);
  // The segment after the recovery tracks as well as a fresh start.
  std::vector<Eigen::Vector3d> p_est, p_true;
  for (size_t f = recovered_frame; f < run.results.size(); ++f) {
    if (run.results[f].status != VioStatus::kTracking) continue;
    p_est.push_back(run.results[f].state.T_M_I.t());
    p_true.push_back(scene.frames[f].truth.T_M_I.t());
  }
  const testing::TrajectoryScore after = ScoreTrajectory(p_est, p_true, false);
  Report("stereo after recovery", after);
  EXPECT_LT(after.ate_rmse_m, 0.003 * after.distance_m);
}

TEST(VioEstimator, LosesTrackingOnAnImuGapAfterAKeyframeInsteadOfAborting) {
  // The IMU misses the samples between a keyframe and the next frame (what a looped replay's seam
  // does): the frame's IMU term is a single held sample, whose information does not exist
  // (ImuPreintegration::SqrtInformation). The frame is lost for that reason, the estimator resets
  // and tracks the rest as well as a fresh start.
  SceneOptions scene_options;
  scene_options.duration_s = 20.0;
  const testing::Scene scene = MakeScene(scene_options);
  auto estimator = VioEstimator::Create(scene.rig, VioEstimatorOptions{});
  ASSERT_TRUE(estimator.ok());
  VioEstimator& vio = estimator.value();
  const core::TimeNs gap_after_ns = scene.t0_ns + core::SecondsToNs(8.0);
  size_t next_imu = 0;
  int gap_frame = -1;
  std::vector<VioResult> results;
  for (size_t f = 0; f < scene.frames.size(); ++f) {
    const core::TimeNs t_ns = scene.frames[f].observations.t_ns;
    while (next_imu < scene.imu.size() && scene.imu[next_imu].t_ns <= t_ns) {
      const bool in_gap = gap_frame == static_cast<int>(f) && scene.imu[next_imu].t_ns < t_ns;
      if (!in_gap) {
        ASSERT_TRUE(vio.AddImu(scene.imu[next_imu]).ok());
      }
      ++next_imu;
    }
    const auto result = vio.AddFrame(scene.frames[f].observations);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    results.push_back(*result);
    // The first keyframe after 8 s: the IMU up to the next frame is dropped, but the sample at
    // the keyframe and the one at the next frame.
    if (gap_frame < 0 && t_ns >= gap_after_ns && result->is_keyframe) {
      gap_frame = static_cast<int>(f) + 1;
    }
  }
  ASSERT_GT(gap_frame, 0);
  EXPECT_EQ(results[gap_frame - 1].status, VioStatus::kTracking);
  EXPECT_EQ(results[gap_frame].status, VioStatus::kLost);
  EXPECT_EQ(results[gap_frame].failure, FailureReason::kUnusableImu);
  EXPECT_EQ(vio.num_resets(), 1);
  EXPECT_EQ(results.back().status, VioStatus::kTracking);
  std::vector<Eigen::Vector3d> p_est, p_true;
  for (size_t f = gap_frame; f < results.size(); ++f) {
    if (results[f].status != VioStatus::kTracking) continue;
    p_est.push_back(results[f].state.T_M_I.t());
    p_true.push_back(scene.frames[f].truth.T_M_I.t());
  }
  EXPECT_GT(p_est.size(), results.size() - gap_frame - /*max_frames_to_reinitialize=*/30);
  const testing::TrajectoryScore after = ScoreTrajectory(p_est, p_true, false);
  Report("stereo after an IMU gap", after);
  EXPECT_LT(after.ate_rmse_m, 0.003 * after.distance_m);
}

TEST(VioEstimator, StaticStartInitializesFromTheStillImu) {
  SceneOptions scene_options;
  scene_options.still = true;
  scene_options.duration_s = 4.0;
  const testing::Scene scene = MakeScene(scene_options);
  const testing::RunResult run = RunEstimator(scene, VioEstimatorOptions{});
  ASSERT_GE(run.first_tracking_frame, 0);
  // static_window_s = 0.5 s of IMU at 20 Hz frames.
  EXPECT_LE(run.first_tracking_frame, /*max_frames_to_initialize=*/12);
  EXPECT_EQ(run.num_lost, 0);
  const VioResult& last = run.results.back();
  EXPECT_LT((last.state.T_M_I.t() - run.results[run.first_tracking_frame].state.T_M_I.t()).norm(),
            /*max_drift_m=*/0.05);  // the landmarks are 6-25 m away: weak on translation
  EXPECT_LT(last.state.v_M.norm(), /*max_speed_mps=*/0.05);
  // Gravity direction: the estimated body "up" is the true one.
  const Eigen::Vector3d up_est = last.state.T_M_I.q().conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true =
      scene.frames.back().truth.T_M_I.q().conjugate() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, up_est.dot(up_true))), /*max_tilt_error_rad=*/0.01);
}

TEST(VioEstimator, MarginalizationWaitsForTheFrameAfterTheKeyframe) {
  // The keyframe that fills the window leaves max_keyframes + 1 keyframes behind it; the next
  // frame marginalizes the oldest first, so the window never holds more, and holds that many
  // only right after a keyframe.
  SceneOptions scene_options;
  scene_options.duration_s = 12.0;
  const testing::Scene scene = MakeScene(scene_options);
  VioEstimatorOptions options;
  options.max_keyframes = 8;  // the fewest the dynamic start's 8 frames allow
  auto estimator = VioEstimator::Create(scene.rig, options);
  ASSERT_TRUE(estimator.ok());
  VioEstimator& vio = estimator.value();
  size_t next_imu = 0;
  int full_windows = 0;
  bool previous_was_full = false;
  for (const testing::SceneFrame& frame : scene.frames) {
    while (next_imu < scene.imu.size() && scene.imu[next_imu].t_ns <= frame.observations.t_ns) {
      ASSERT_TRUE(vio.AddImu(scene.imu[next_imu++]).ok());
    }
    const auto result = vio.AddFrame(frame.observations);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    const int keyframes = vio.window().NumKeyframes();
    ASSERT_LE(keyframes, options.max_keyframes + 1);
    const bool full = keyframes == options.max_keyframes + 1;
    if (full) {
      EXPECT_TRUE(result->is_keyframe) << "t_ns " << frame.observations.t_ns;
      ++full_windows;
    } else if (previous_was_full && result->status == VioStatus::kTracking) {
      EXPECT_EQ(keyframes, options.max_keyframes) << "t_ns " << frame.observations.t_ns;
    }
    previous_was_full = full;
  }
  EXPECT_EQ(vio.num_resets(), 0);
  // 12 s at >= 2 keyframes per second fill an 8-keyframe window many times.
  EXPECT_GT(full_windows, 10);
}

TEST(VioEstimator, RejectsMalformedInputWithAMessage) {
  SceneOptions scene_options;
  scene_options.duration_s = 1.0;
  const testing::Scene scene = MakeScene(scene_options);
  auto estimator = VioEstimator::Create(scene.rig, VioEstimatorOptions{});
  ASSERT_TRUE(estimator.ok());
  VioEstimator& vio = estimator.value();
  sensors::ImuSample s;
  s.t_ns = 100;
  ASSERT_TRUE(vio.AddImu(s).ok());
  EXPECT_EQ(vio.AddImu(s).message(), "AddImu: t_ns=100 is not after the previous sample's 100");
  FrameObservations frame;
  frame.t_ns = 200;
  frame.cameras.resize(1);
  EXPECT_EQ(vio.AddFrame(frame).status().message(),
            "AddFrame: t_ns=200: 1 cameras of observations for a rig of 2");
  frame.cameras.resize(2);
  frame.cameras[1].push_back(FeatureObservation{0, Eigen::Vector2d(1, 2), 0.0});
  EXPECT_EQ(vio.AddFrame(frame).status().message(),
            "AddFrame: t_ns=200 camera 1: observation of track 0 needs a track id != 0, a finite "
            "pixel and a finite sigma");
  frame.cameras[1].clear();
  ASSERT_TRUE(vio.AddFrame(frame).ok());
  EXPECT_EQ(vio.AddFrame(frame).status().message(),
            "AddFrame: t_ns=200 is not after the previous frame's 200");
  VioEstimatorOptions bad;
  bad.max_keyframes = 1;
  EXPECT_EQ(VioEstimator::Create(scene.rig, bad).status().message(),
            "VioEstimatorOptions: field 'max_keyframes': expected >= 2, got 1.000000");
  InitializerOptions long_start;
  long_start.dynamic_start.frames = 11;
  EXPECT_EQ(VioEstimator::Create(scene.rig, VioEstimatorOptions{}, long_start).status().message(),
            "InitializerOptions.dynamic_start: field 'frames': expected <= the estimator's "
            "max_keyframes (10), got 11");
  long_start.dynamic_start.frames = 2;
  EXPECT_EQ(VioEstimator::Create(scene.rig, VioEstimatorOptions{}, long_start).status().message(),
            "InitializerOptions.dynamic_start: DynamicStartOptions: field 'frames': expected >= 3, "
            "got 2.000000");
}

}  // namespace
}  // namespace longmap::vio

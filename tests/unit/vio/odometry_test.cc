// vio::Odometry, the VIO engine, on a rendered walk (rendered_walk.h): it must give exactly what
// its parts give when they are driven by hand (front end, estimator, IMU to both, the gyro bias
// fed back), stereo and mono, keep its rules on input (the IMU rule of odometry.h, images that do
// not fit the rig), and live through the seam of a looped replay.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "shared/sim/session.h"
#include "shared/vio/odometry.h"
#include "shared/vio/vio_estimator.h"
#include "shared/vio/visual_frontend.h"
#include "tests/unit/vio/rendered_walk.h"
#include "tests/unit/vio/vio_run.h"

namespace longmap::vio {
namespace {

struct EngineRun {
  std::vector<VioResult> results;
  std::vector<std::vector<uint64_t>> track_ids;  // per frame, camera 0's
  std::vector<std::vector<int>> track_lengths;
  std::vector<size_t> stereo_matches;
  double ate_rmse_m = -1.0;  // -1: fewer than 3 tracked frames
  int num_resets = 0;
};

class OdometryTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing::RenderedWalkOptions options;
    options.duration_s = 4.5;
    walk_ = std::make_unique<testing::RenderedWalk>(testing::MakeRenderedWalk(options));
    frames_ = std::make_unique<std::vector<std::vector<cv::Mat>>>(
        walk_->RenderAll(sim::SessionOptions{}));
  }
  static void TearDownTestSuite() {
    frames_.reset();
    walk_.reset();
  }

  static OdometryOptions Options() {
    OdometryOptions options;
    options.frontend.tracker.detector.max_features = 300;  // a quarter of the pixels
    return options;
  }

  // The ATE of the tracking frames' positions (frames fall on IMU samples, which carry the
  // ground truth).
  static void Score(EngineRun* run) {
    std::vector<Eigen::Vector3d> p_est, p_true;
    const std::vector<sim::GroundTruthSample>& truth = walk_->imu.ground_truth;
    for (const VioResult& r : run->results) {
      if (r.status != VioStatus::kTracking) continue;
      const auto gt = std::lower_bound(
          truth.begin(), truth.end(), r.t_ns,
          [](const sim::GroundTruthSample& s, core::TimeNs t) { return s.t_ns < t; });
      if (gt == truth.end() || gt->t_ns != r.t_ns) continue;
      p_est.push_back(r.state.T_M_I.t());
      p_true.push_back(gt->T_W_I.t());
    }
    if (p_est.size() < 3) return;
    run->ate_rmse_m = testing::ScoreTrajectory(p_est, p_true, /*with_scale=*/false).ate_rmse_m;
  }

  static EngineRun RunEngine(const OdometryOptions& options) {
    EngineRun run;
    auto odometry = Odometry::Create(walk_->rig, options);
    EXPECT_TRUE(odometry.ok()) << odometry.status().ToString();
    if (!odometry.ok()) return run;
    size_t next_imu = 0;
    const std::vector<sensors::ImuSample>& imu = walk_->imu.samples;
    for (size_t k = 0; k < frames_->size(); ++k) {
      const core::TimeNs t_ns = walk_->frame_times[k];
      while (next_imu < imu.size() && imu[next_imu].t_ns <= t_ns) {
        EXPECT_TRUE((*odometry)->AddImu(imu[next_imu++]).ok());
      }
      auto result = (*odometry)->AddFrame(t_ns, (*frames_)[k]);
      EXPECT_TRUE(result.ok()) << result.status().ToString();
      if (!result.ok()) return run;
      run.results.push_back(result->vio);
      std::vector<uint64_t> ids;
      for (const features::TrackId& id : result->features.track_ids) ids.push_back(id.value());
      run.track_ids.push_back(ids);
      run.track_lengths.push_back(result->features.track_lengths);
      run.stereo_matches.push_back(result->stereo.size());
      // What the daemon does after publishing.
      (*odometry)->RunPendingWork();
    }
    run.num_resets = (*odometry)->num_resets();
    Score(&run);
    return run;
  }

  // The parts by hand, as the daemon, ingest and the benchmark each did before the engine
  // existed: the reference the engine must reproduce.
  static EngineRun RunByHand(const OdometryOptions& options, bool stereo) {
    EngineRun run;
    sensors::Rig rig = walk_->rig;
    rig.cameras.erase(rig.cameras.begin() + (stereo ? 2 : 1), rig.cameras.end());
    auto frontend = VisualFrontend::Create(rig, options.frontend);
    auto estimator = VioEstimator::Create(rig, options.estimator, options.init);
    EXPECT_TRUE(frontend.ok() && estimator.ok());
    if (!frontend.ok() || !estimator.ok()) return run;
    size_t next_imu = 0;
    const std::vector<sensors::ImuSample>& imu = walk_->imu.samples;
    for (size_t k = 0; k < frames_->size(); ++k) {
      const core::TimeNs t_ns = walk_->frame_times[k];
      while (next_imu < imu.size() && imu[next_imu].t_ns <= t_ns) {
        (*frontend)->AddImu(imu[next_imu]);
        EXPECT_TRUE(estimator->AddImu(imu[next_imu++]).ok());
      }
      auto observations = (*frontend)->Process(t_ns, (*frames_)[k]);
      EXPECT_TRUE(observations.ok()) << observations.status().ToString();
      if (!observations.ok()) return run;
      auto result = estimator->AddFrame(*observations);
      EXPECT_TRUE(result.ok()) << result.status().ToString();
      if (!result.ok()) return run;
      if (result->status == VioStatus::kTracking) (*frontend)->SetGyroBias(result->state.gyro_bias);
      run.results.push_back(*result);
      std::vector<uint64_t> ids;
      for (const features::TrackId& id : (*frontend)->left().track_ids) ids.push_back(id.value());
      run.track_ids.push_back(ids);
      run.track_lengths.push_back((*frontend)->left().track_lengths);
      run.stereo_matches.push_back((*frontend)->right().size());
      estimator->RunPendingWork();
    }
    run.num_resets = estimator->num_resets();
    Score(&run);
    return run;
  }

  // The same decisions (status, keyframes, tracks, landmarks) and the same states up to the
  // rounding of sums: within one process a second run's parameter blocks sit at other heap
  // addresses, and Ceres orders the blocks of an elimination group (and the marginalization its
  // blocks) by address, so its sums reassociate. Measured for the engine run twice on this walk:
  // 3e-16 m at the first tracking frame, 2e-12 m at the last. Across processes the same binary
  // on the same data is bit for bit the same (the figures in the note).
  static void ExpectSame(const EngineRun& engine, const EngineRun& by_hand) {
    constexpr double kMaxStateDifference = 1e-9;  // m, rad, m/s, rad/s
    ASSERT_EQ(engine.results.size(), by_hand.results.size());
    for (size_t k = 0; k < engine.results.size(); ++k) {
      const VioResult& a = engine.results[k];
      const VioResult& b = by_hand.results[k];
      ASSERT_EQ(a.status, b.status) << "frame " << k;
      EXPECT_EQ(a.is_keyframe, b.is_keyframe) << "frame " << k;
      EXPECT_EQ(a.num_tracked_landmarks, b.num_tracked_landmarks) << "frame " << k;
      EXPECT_EQ(a.num_landmarks, b.num_landmarks) << "frame " << k;
      EXPECT_EQ(a.num_keyframes, b.num_keyframes) << "frame " << k;
      EXPECT_LT((a.state.T_M_I.t() - b.state.T_M_I.t()).norm(), kMaxStateDifference) << k;
      EXPECT_LT(a.state.T_M_I.q().angularDistance(b.state.T_M_I.q()), kMaxStateDifference) << k;
      EXPECT_LT((a.state.v_M - b.state.v_M).norm(), kMaxStateDifference) << "frame " << k;
      EXPECT_LT((a.state.gyro_bias - b.state.gyro_bias).norm(), kMaxStateDifference) << k;
      EXPECT_LT((a.state.accel_bias - b.state.accel_bias).norm(), kMaxStateDifference) << k;
      ASSERT_EQ(a.covariance.has_value(), b.covariance.has_value()) << "frame " << k;
      if (a.covariance) {
        EXPECT_LT((*a.covariance - *b.covariance).norm(), 1e-6 * b.covariance->norm()) << k;
      }
      EXPECT_EQ(engine.track_ids[k], by_hand.track_ids[k]) << "frame " << k;
      EXPECT_EQ(engine.track_lengths[k], by_hand.track_lengths[k]) << "frame " << k;
      EXPECT_EQ(engine.stereo_matches[k], by_hand.stereo_matches[k]) << "frame " << k;
    }
    EXPECT_NEAR(engine.ate_rmse_m, by_hand.ate_rmse_m, kMaxStateDifference);
    EXPECT_EQ(engine.num_resets, by_hand.num_resets);
  }

  static std::unique_ptr<testing::RenderedWalk> walk_;
  static std::unique_ptr<std::vector<std::vector<cv::Mat>>> frames_;
};

std::unique_ptr<testing::RenderedWalk> OdometryTest::walk_;
std::unique_ptr<std::vector<std::vector<cv::Mat>>> OdometryTest::frames_;

TEST_F(OdometryTest, StereoGivesWhatItsPartsGiveByHand) {
  const EngineRun engine = RunEngine(Options());
  const EngineRun by_hand = RunByHand(Options(), /*stereo=*/true);
  int tracked = 0;
  for (const VioResult& r : engine.results) tracked += r.status == VioStatus::kTracking;
  std::printf("stereo: %d of %zu frames tracked, ATE %.4f m (engine) %.4f m (by hand)\n", tracked,
              engine.results.size(), engine.ate_rmse_m, by_hand.ate_rmse_m);
  // A run worth comparing: the static start after 0.5 s of standing, the rest tracked.
  EXPECT_GT(tracked, static_cast<int>(engine.results.size()) - /*max_untracked_frames=*/20);
  EXPECT_GT(engine.stereo_matches.back(), 50u);
  ExpectSame(engine, by_hand);
}

TEST_F(OdometryTest, MonoOnAStereoRigGivesWhatCameraZeroAloneGivesByHand) {
  OdometryOptions options = Options();
  options.use_stereo = false;
  // The walk's standing sways more than the static start allows by default; mono's dynamic start
  // would need more of the walk than is rendered here.
  options.init.static_start.imu.max_accel_std_mps2 = 0.15;
  options.init.static_start.imu.max_gyro_std_radps = 0.04;
  options.init.static_start.max_image_motion_px = 4.0;
  auto odometry = Odometry::Create(walk_->rig, options);
  ASSERT_TRUE(odometry.ok());
  EXPECT_EQ((*odometry)->rig().cameras.size(), 1u);
  const EngineRun engine = RunEngine(options);
  const EngineRun by_hand = RunByHand(options, /*stereo=*/false);
  for (size_t matches : engine.stereo_matches) EXPECT_EQ(matches, 0u);
  int tracked = 0;
  for (const VioResult& r : engine.results) tracked += r.status == VioStatus::kTracking;
  std::printf("mono: %d of %zu frames tracked\n", tracked, engine.results.size());
  EXPECT_GT(tracked, /*min_tracked_frames=*/20);  // a run worth comparing
  ExpectSame(engine, by_hand);
}

// A recording looped as drivers/replay loops it (the second copy shifted by the IMU span plus one
// camera period): at the seam the rig jumps back to the start and stands still while the IMU runs
// on, its last sample held over the gap. The recording here ends on a keyframe, which leaves the
// seam frame an IMU term of that single sample: the engine aborted on it. It must instead lose
// tracking there, and track the second copy again as well as the first.
TEST_F(OdometryTest, LivesThroughTheSeamOfALoopedRecordingThatEndsOnAKeyframe) {
  const std::vector<sensors::ImuSample>& imu = walk_->imu.samples;
  const core::TimeNs frame_period_ns =
      static_cast<core::TimeNs>(std::llround(1e9 / walk_->rig.cameras[0].rate_hz));
  auto odometry = Odometry::Create(walk_->rig, Options());
  ASSERT_TRUE(odometry.ok()) << odometry.status().ToString();
  std::vector<VioResult> results;
  size_t end = frames_->size();     // the recording: frames [0, end)
  core::TimeNs shift_ns = 0;        // of the copy being fed
  const core::TimeNs cut_after_ns = walk_->frame_times[frames_->size() * 2 / 3];
  for (int copy = 0; copy < 2; ++copy) {
    size_t next_imu = 0;
    for (size_t k = 0; k < end; ++k) {
      const core::TimeNs t_ns = walk_->frame_times[k] + shift_ns;
      while (next_imu < imu.size() && imu[next_imu].t_ns + shift_ns <= t_ns) {
        sensors::ImuSample sample = imu[next_imu++];
        sample.t_ns += shift_ns;
        ASSERT_TRUE((*odometry)->AddImu(sample).ok());
      }
      auto result = (*odometry)->AddFrame(t_ns, (*frames_)[k]);
      ASSERT_TRUE(result.ok()) << result.status().ToString();
      results.push_back(result->vio);
      (*odometry)->RunPendingWork();
      // The first copy ends on its first keyframe in the last third (frames fall on IMU samples,
      // so the recording's IMU ends there too).
      if (copy == 0 && result->vio.is_keyframe && walk_->frame_times[k] >= cut_after_ns) {
        end = k + 1;
        break;
      }
    }
    ASSERT_LT(end, frames_->size()) << "no keyframe to end the recording on";
    shift_ns = walk_->frame_times[end - 1] - imu.front().t_ns + frame_period_ns;
  }
  const size_t n = end;
  ASSERT_EQ(results.size(), 2 * n);
  // Each copy scored on its own (an SE3 alignment each): after the reset the estimate carries on
  // from the last good state, in the first copy's mission frame, not where the truth jumped.
  const auto score = [&](int copy, core::TimeNs copy_shift_ns) {
    std::vector<Eigen::Vector3d> p_est, p_true;
    const std::vector<sim::GroundTruthSample>& truth = walk_->imu.ground_truth;
    for (size_t k = copy * n; k < (copy + 1) * n; ++k) {
      const VioResult& r = results[k];
      if (r.status != VioStatus::kTracking) continue;
      const core::TimeNs t = r.t_ns - copy_shift_ns;
      const auto gt = std::lower_bound(
          truth.begin(), truth.end(), t,
          [](const sim::GroundTruthSample& s, core::TimeNs t_ns) { return s.t_ns < t_ns; });
      if (gt == truth.end() || gt->t_ns != t) continue;
      p_est.push_back(r.state.T_M_I.t());
      p_true.push_back(gt->T_W_I.t());
    }
    EXPECT_GE(p_est.size(), 3u) << "copy " << copy;
    return p_est.size() < 3 ? 1e9 : testing::ScoreTrajectory(p_est, p_true, false).ate_rmse_m;
  };
  int tracked_second = 0;
  for (size_t k = n; k < 2 * n; ++k) tracked_second += results[k].status == VioStatus::kTracking;
  const double ate_first_m = score(0, 0);
  const double ate_second_m = score(1, shift_ns);
  std::printf("looped after %zu frames: seam frame %s (%s), %d resets, %d of %zu tracked after, "
              "ATE %.4f m then %.4f m\n",
              n, VioStatusName(results[n].status), FailureReasonName(results[n].failure),
              (*odometry)->num_resets(), tracked_second, n, ate_first_m, ate_second_m);
  EXPECT_EQ(results[n - 1].status, VioStatus::kTracking);
  EXPECT_EQ(results[n].status, VioStatus::kLost);
  EXPECT_EQ(results[n].failure, FailureReason::kUnusableImu);
  EXPECT_EQ((*odometry)->num_resets(), 1);
  // Tracking again from the second copy's static start on, as well as the first copy tracked.
  EXPECT_GT(tracked_second, static_cast<int>(n) - /*max_untracked_frames=*/25);
  EXPECT_EQ(results.back().status, VioStatus::kTracking);
  EXPECT_LT(ate_second_m, /*max_ate_rmse_m=*/0.05);
  EXPECT_LT(ate_second_m, 2.0 * ate_first_m + /*max_ate_gain_m=*/0.01);
}

TEST_F(OdometryTest, RefusesImuItCannotUseAndLeavesItselfAsItWas) {
  auto odometry = Odometry::Create(walk_->rig, Options());
  ASSERT_TRUE(odometry.ok());
  Odometry& vio = **odometry;
  const std::vector<sensors::ImuSample>& imu = walk_->imu.samples;
  ASSERT_TRUE(vio.AddImu(imu[0]).ok());
  ASSERT_TRUE(vio.AddImu(imu[1]).ok());
  EXPECT_EQ(vio.AddImu(imu[1]).message(), "AddImu: t_ns=" + std::to_string(imu[1].t_ns) +
                                              " is not after the previous sample's " +
                                              std::to_string(imu[1].t_ns));
  EXPECT_FALSE(vio.AddImu(imu[0]).ok());
  sensors::ImuSample broken = imu[2];
  broken.gyro_radps.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(vio.AddImu(broken).message(),
            "AddImu: non-finite sample at t_ns=" + std::to_string(imu[2].t_ns));
  // The refused samples reached neither part: the good one after them is taken.
  EXPECT_TRUE(vio.AddImu(imu[2]).ok());
}

TEST_F(OdometryTest, RefusesFramesThatDoNotFitTheRig) {
  auto odometry = Odometry::Create(walk_->rig, Options());
  ASSERT_TRUE(odometry.ok());
  Odometry& vio = **odometry;
  const std::vector<cv::Mat>& images = (*frames_)[0];
  const core::TimeNs t_ns = walk_->frame_times[0];
  EXPECT_EQ(vio.AddFrame(t_ns, {images[0]}).status().message(),
            "Odometry::AddFrame: t_ns=" + std::to_string(t_ns) + ": 1 images, need 2");
  const cv::Mat small(120, 188, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(vio.AddFrame(t_ns, {images[0], small}).status().message(),
            "Odometry::AddFrame: t_ns=" + std::to_string(t_ns) +
                ": image 1 is 188x120, the calibration of " + walk_->rig.cameras[1].label +
                " says 376x240 grey");
  ASSERT_TRUE(vio.AddFrame(t_ns, images).ok());
  EXPECT_FALSE(vio.AddFrame(t_ns, images).ok());  // not after the previous frame
  OdometryOptions bad = Options();
  bad.estimator.max_keyframes = 1;
  EXPECT_EQ(Odometry::Create(walk_->rig, bad).status().message(),
            "OdometryOptions: VioEstimatorOptions: field 'max_keyframes': expected >= 2, got "
            "1.000000");
}

}  // namespace
}  // namespace longmap::vio

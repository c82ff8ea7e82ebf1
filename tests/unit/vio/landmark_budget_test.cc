// The window's landmark budget (LandmarkOptions::max_landmarks) must count what tracking needs,
// the landmarks still tracked in the newest frame, not the ones whose tracks ended while their
// anchor keyframe is still in the window: on a long forward run those pile up, fill the budget,
// and the estimator starves of landmarks.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "shared/core/resource_usage.h"
#include "shared/sim/sim_rig.h"
#include "shared/vio/vio_estimator.h"
#include "shared/vio/window_landmarks.h"
#include "tests/unit/vio/corridor_scene.h"
#include "tests/unit/vio/vio_run.h"

namespace longmap::vio {
namespace {

// The noise-free observations of the point p_C0 (in cam0) in every camera of the rig.
void ObserveStereo(const sensors::Rig& rig, uint64_t track, const Eigen::Vector3d& p_C0,
                   WindowFrame* frame) {
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const Eigen::Vector3d p_C = rig.cameras[c].T_I_C.Inverse() * (rig.cameras[0].T_I_C * p_C0);
    Eigen::Vector2d uv;
    ASSERT_TRUE(rig.cameras[c].camera.Project(p_C, &uv));
    frame->observations[c][track] = Observation{uv, 1.0};
  }
}

// A window with `dead` initialized landmarks anchored in an old keyframe whose tracks the
// newest keyframe no longer sees, `live` initialized ones it still sees, and `fresh` new stereo
// tracks in the newest keyframe.
WindowState MakeWindow(const sensors::Rig& rig, int dead, int live, int fresh) {
  WindowState state;
  for (int64_t id : {1, 2}) {
    auto f = std::make_unique<WindowFrame>();
    f->id = id;
    f->is_keyframe = true;
    f->observations.resize(rig.cameras.size());
    f->SetState(NavState{});
    state.frames.push_back(std::move(f));
  }
  WindowFrame* old_kf = state.frames.front().get();
  WindowFrame* new_kf = state.frames.back().get();
  uint64_t track = 1;
  const auto point = [](int k) {
    return Eigen::Vector3d(-1.0 + 0.002 * (k % 1000), -0.6 + 0.001 * (k % 1200), 5.0);
  };
  for (int k = 0; k < dead + live; ++k, ++track) {
    ObserveStereo(rig, track, point(k), old_kf);
    if (k >= dead) ObserveStereo(rig, track, point(k), new_kf);
    Landmark l;
    l.track_id = track;
    l.anchor_frame_id = old_kf->id;
    l.initialized = true;
    l.inverse_distance = 0.2;
    state.landmarks.emplace(track, l);
  }
  for (int k = 0; k < fresh; ++k, ++track) ObserveStereo(rig, track, point(k), new_kf);
  return state;
}

int NumInitialized(const WindowState& state) {
  int n = 0;
  for (const auto& [track, l] : state.landmarks) n += l.initialized ? 1 : 0;
  return n;
}

TEST(LandmarkBudget, EndedTracksDoNotTakeTheBudgetOfNewLandmarks) {
  const sensors::Rig rig = sim::DefaultSimRig(/*stereo=*/true);
  LandmarkOptions options;
  options.max_landmarks = 100;
  // 100 landmarks whose tracks ended, 20 still tracked: all 50 fresh tracks fit (80 would).
  WindowState state = MakeWindow(rig, /*dead=*/100, /*live=*/20, /*fresh=*/50);
  EXPECT_EQ(CreateLandmarks(rig, options, state.frames.back().get(), &state), 50);
  EXPECT_EQ(NumInitialized(state), 100 + 20 + 50);
}

TEST(LandmarkBudget, TrackedLandmarksStillCapTheWindow) {
  const sensors::Rig rig = sim::DefaultSimRig(/*stereo=*/true);
  LandmarkOptions options;
  options.max_landmarks = 100;
  // 90 still tracked: only 10 of the 50 fresh tracks are initialized, the rest wait.
  WindowState state = MakeWindow(rig, /*dead=*/30, /*live=*/90, /*fresh=*/50);
  EXPECT_EQ(CreateLandmarks(rig, options, state.frames.back().get(), &state), 50);
  EXPECT_EQ(NumInitialized(state), 30 + 90 + 10);
  EXPECT_EQ(state.landmarks.size(), 30u + 90u + 50u);
  // Pending ones stay pending at the budget: nothing is left to triangulate them with anyway.
  EXPECT_EQ(TriangulatePendingLandmarks(rig, options, &state), 0);
}

// Oldest keyframe at the origin, two later ones 0.5 m and 1 m ahead (body x). Landmark 1 is seen
// by both cameras of keyframe 2 and by keyframe 3 (the newest), landmark 2 only by cam1 of
// keyframe 3, landmark 3 by keyframe 2 alone (its track ended), landmark 4 by no later frame.
// Noise-free observations: a handed-over point must stay where it was.
TEST(LandmarkBudget, HandOverMovesStillObservedLandmarksToTheirNextKeyframeUnchanged) {
  const sensors::Rig rig = sim::DefaultSimRig(/*stereo=*/true);
  WindowState state;
  for (int64_t id : {1, 2, 3}) {
    auto f = std::make_unique<WindowFrame>();
    f->id = id;
    f->is_keyframe = true;
    f->observations.resize(rig.cameras.size());
    NavState s;
    s.T_M_I = core::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.5 * (id - 1), 0.0, 0.0));
    f->SetState(s);
    state.frames.push_back(std::move(f));
  }
  const std::vector<Eigen::Vector3d> p_M = {
      {6.0, 0.4, 0.3}, {7.0, -1.2, -0.2}, {5.0, 0.0, 1.0}, {8.0, 1.0, 0.5}};
  const auto observe = [&](uint64_t track, int frame, int camera) {
    const WindowFrame& f = *state.frames[frame];
    const Eigen::Vector3d p_C =
        (f.State().T_M_I * rig.cameras[camera].T_I_C).Inverse() * p_M[track - 1];
    Eigen::Vector2d uv;
    ASSERT_TRUE(rig.cameras[camera].camera.Project(p_C, &uv));
    state.frames[frame]->observations[camera][track] = Observation{uv, 1.0};
  };
  for (uint64_t track : {1, 2, 3, 4}) {
    observe(track, 0, 0);
    Landmark l;
    l.track_id = track;
    l.anchor_frame_id = 1;
    const Eigen::Vector3d p_C0 = rig.cameras[0].T_I_C.Inverse() * p_M[track - 1];
    l.bearing_Ca = p_C0.normalized();
    l.inverse_distance = 1.0 / p_C0.norm();
    l.initialized = true;
    state.landmarks.emplace(track, l);
  }
  observe(1, 1, 0);
  observe(1, 1, 1);
  observe(1, 2, 0);
  observe(2, 2, 1);
  observe(3, 1, 0);

  EXPECT_EQ(HandOverAnchors(rig, &state), 2);
  const auto point_M = [&](const Landmark& l) {
    const WindowFrame* anchor = state.FindFrame(l.anchor_frame_id);
    return Eigen::Vector3d(anchor->State().T_M_I * rig.cameras[l.anchor_camera].T_I_C *
                           (l.bearing_Ca / l.inverse_distance));
  };
  const Landmark& l1 = state.landmarks.at(1);
  EXPECT_EQ(l1.anchor_frame_id, 2);
  EXPECT_EQ(l1.anchor_camera, 0);
  EXPECT_LT((point_M(l1) - p_M[0]).norm(), 1e-6);
  const Landmark& l2 = state.landmarks.at(2);
  EXPECT_EQ(l2.anchor_frame_id, 3);
  EXPECT_EQ(l2.anchor_camera, 1);
  EXPECT_LT((point_M(l2) - p_M[1]).norm(), 1e-6);
  EXPECT_NEAR(l2.bearing_Ca.norm(), 1.0, 1e-12);
  for (uint64_t track : {3, 4}) {  // leave with the oldest keyframe, untouched
    const Landmark& l = state.landmarks.at(track);
    EXPECT_EQ(l.anchor_frame_id, 1);
    EXPECT_LT((point_M(l) - p_M[track - 1]).norm(), 1e-9);
  }
}

TEST(LandmarkBudget, TheWindowCapBoundsEndedAndTrackedLandmarksTogether) {
  const sensors::Rig rig = sim::DefaultSimRig(/*stereo=*/true);
  LandmarkOptions options;
  options.max_landmarks = 100;
  options.max_window_landmarks = 130;
  // 100 ended + 20 tracked leave 10 of the window cap for the 50 fresh tracks.
  WindowState state = MakeWindow(rig, /*dead=*/100, /*live=*/20, /*fresh=*/50);
  EXPECT_EQ(CreateLandmarks(rig, options, state.frames.back().get(), &state), 50);
  EXPECT_EQ(NumInitialized(state), 130);
  options.max_window_landmarks = 99;
  EXPECT_EQ(options.Validate().message(),
            "LandmarkOptions: expected 0 < max_landmarks <= max_window_landmarks, got 100 and 99");
}

// A 40 s forward run down a straight corridor (60 m) with a front end that delivers 500 tracks a
// frame: before the fix the window filled with the landmarks of ended tracks and the tracked
// count fell to a few dozen on most frames.
TEST(LandmarkBudget, LongStraightRunKeepsItsLandmarksTracked) {
  testing::CorridorOptions scene_options;
  scene_options.shape = testing::CorridorShape::kStraight;
  scene_options.duration_s = 40.0;
  scene_options.max_features = 500;
  const testing::Scene scene = testing::MakeCorridorScene(scene_options);
  VioEstimatorOptions options;
  const testing::RunResult run = testing::RunEstimator(scene, options);
  ASSERT_GE(run.first_tracking_frame, 0);
  EXPECT_EQ(run.num_lost, 0);
  // After the first 5 s (initialization and the window filling up).
  std::vector<double> tracked;
  const size_t skip = static_cast<size_t>(5.0 * scene_options.frame_rate_hz);
  for (size_t f = skip; f < run.results.size(); ++f) {
    if (run.results[f].status == VioStatus::kTracking) {
      tracked.push_back(run.results[f].num_tracked_landmarks);
    }
  }
  ASSERT_FALSE(tracked.empty());
  const double min = *std::min_element(tracked.begin(), tracked.end());
  const double p50 = core::Percentile(tracked, 0.5);
  std::printf("tracked landmarks per frame: min %.0f p05 %.0f p50 %.0f of budget %d\n", min,
              core::Percentile(tracked, 0.05), p50, options.landmarks.max_landmarks);
  // Before the fix (a budget of 400 over every initialized landmark, no handover): min 0 (the
  // frame after the bootstrap keyframe left with all its landmarks), p05 234, p50 296, ATE
  // 0.078 %; after it (300 tracked, 600 in all): min 276, p05 286, p50 295, ATE 0.051 %.
  const double budget = options.landmarks.max_landmarks;
  EXPECT_GT(min, /*min_tracked_fraction_of_budget=*/0.5 * budget);
  EXPECT_GT(p50, /*median_tracked_fraction_of_budget=*/0.9 * budget);
  const testing::TrajectoryScore score =
      testing::ScoreTrajectory(run.p_est, run.p_true, /*with_scale=*/false);
  std::printf("straight run: ATE %.3f m over %.1f m (%.3f %%)\n", score.ate_rmse_m,
              score.distance_m, 100.0 * score.ate_rmse_m / score.distance_m);
  EXPECT_LT(score.ate_rmse_m, /*max_ate_fraction_of_distance=*/0.003 * score.distance_m);
}

}  // namespace
}  // namespace longmap::vio

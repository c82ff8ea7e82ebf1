// Per-frame cost of the visual front end (shared/features) on 752x480 images, one thread:
// detection, BRISK description, KLT tracking, RANSAC (2-point vs 5-point, with their inlier
// rates), stereo matching, and the whole per-frame pipeline of a stereo VIO frame.
//
//   features_bench --benchmark_format=json
//
// Scene: a textured plane 3 m away seen by a EuRoC-like pinhole camera (f = 458 px) moving
// 1.5 cm and 0.3 deg per frame (about 5 px of flow at 20 Hz), right camera 11 cm to the right.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "shared/core/resource_usage.h"
#include "shared/core/so3.h"
#include "shared/features/brisk_describer.h"
#include "shared/features/feature_prediction.h"
#include "shared/features/feature_tracker.h"
#include "shared/features/grid_detector.h"
#include "shared/features/klt_tracker.h"
#include "shared/features/relative_pose_ransac.h"
#include "shared/features/stereo_matcher.h"
#include "tests/unit/features/textured_scene.h"

namespace longmap::features {
namespace {

constexpr int kWidth = 752;
constexpr int kHeight = 480;
constexpr double kFocalPx = 458.0;
constexpr int kFrames = 16;

struct Scene {
  sensors::Camera camera = testing::PinholeCamera(kWidth, kHeight, kFocalPx);
  core::SE3 T_C1_C0{Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.11, 0.0, 0.0)};
  std::vector<core::SE3> poses;  // T_W_C0 per frame
  std::vector<cv::Mat> left, right;

  Scene() {
    testing::TexturedPlane plane;
    plane.texture = testing::MakeTexture(2048, 2048, /*seed=*/17);
    plane.depth_m = 3.0;
    plane.texels_per_m = kFocalPx / plane.depth_m;
    for (int k = 0; k < kFrames; ++k) {
      const double deg = 0.3 * std::numbers::pi / 180.0 * k;
      poses.emplace_back(core::ExpSO3(Eigen::Vector3d(0.3 * deg, deg, 0.2 * deg)),
                         Eigen::Vector3d(0.015 * k, 0.005 * k, 0.002 * k));
      left.push_back(testing::RenderPlane(plane, camera, poses.back()));
      right.push_back(testing::RenderPlane(plane, camera, poses.back() * T_C1_C0.Inverse()));
    }
  }
  // R_Ccur_Cprev from the true poses (what the gyro gives).
  Eigen::Matrix3d Rotation(int cur, int prev) const {
    return poses[cur].R().transpose() * poses[prev].R();
  }
};

// CPU time of this thread (ms): per-frame percentiles that other processes' load does not skew.
double ThreadCpuMs() { return longmap::core::NsToMilliseconds(longmap::core::ThreadCpuNs()); }

const Scene& TheScene() {
  static const Scene scene;
  return scene;
}

std::vector<cv::Point2f> Detect700(const cv::Mat& image) {
  const std::vector<cv::KeyPoint> keypoints =
      GridDetector(GridDetectorOptions{}).Detect(image, {}).value();
  std::vector<cv::Point2f> points;
  for (const cv::KeyPoint& k : keypoints) points.push_back(k.pt);
  return points;
}

void BM_BuildPyramid(benchmark::State& state) {
  const Scene& s = TheScene();
  for (auto _ : state) {
    benchmark::DoNotOptimize(ImagePyramid::Build(s.left[0]).value());
  }
}
BENCHMARK(BM_BuildPyramid)->Unit(benchmark::kMillisecond);

void BM_Detect(benchmark::State& state) {
  const Scene& s = TheScene();
  const GridDetector detector{GridDetectorOptions{}};
  // Arg: tracked features already in the image (0 = first frame, 500 = a typical refill).
  const std::vector<cv::Point2f> all = Detect700(s.left[1]);
  const std::vector<cv::Point2f> existing(all.begin(), all.begin() + state.range(0));
  size_t found = 0;
  for (auto _ : state) found = detector.Detect(s.left[0], existing)->size();
  state.counters["new_features"] = static_cast<double>(found);
}
BENCHMARK(BM_Detect)->Arg(0)->Arg(500)->Unit(benchmark::kMillisecond);

void BM_DescribeBrisk(benchmark::State& state) {
  const Scene& s = TheScene();
  const BriskDescriber describer;
  const std::vector<cv::Point2f> points = Detect700(s.left[0]);
  int valid = 0;
  for (auto _ : state) valid = describer.Describe(s.left[0], points)->num_valid;
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["described"] = valid;
}
BENCHMARK(BM_DescribeBrisk)->Unit(benchmark::kMillisecond);

// KLT with forward-backward check, 700 points, consecutive frames; Arg 1 = seeded by rotation.
void BM_TrackKlt(benchmark::State& state) {
  const Scene& s = TheScene();
  const ImagePyramid p0 = ImagePyramid::Build(s.left[0]).value();
  const ImagePyramid p1 = ImagePyramid::Build(s.left[1]).value();
  const std::vector<cv::Point2f> points = Detect700(s.left[0]);
  std::vector<Eigen::Vector3d> bearings;
  std::vector<uint8_t> ok;
  UnprojectPoints(s.camera, points, &bearings, &ok);
  std::vector<cv::Point2f> guess;
  const bool seeded = state.range(0) != 0;
  int tracked = 0;
  for (auto _ : state) {
    if (seeded) PredictWithRotation(s.camera, s.Rotation(1, 0), points, bearings, &guess);
    tracked = TrackKlt(p0, p1, points, seeded ? &guess : nullptr, KltOptions())->num_tracked;
  }
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["tracked"] = tracked;
}
BENCHMARK(BM_TrackKlt)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// RANSAC on 700 correspondences of random 3D points (2-20 m, 45 deg cone), 0.3 px noise, 20%
// outliers 2-20 px off their epipolar plane. Counters: the fraction of true inliers kept and of
// planted outliers rejected.
struct RansacInput {
  std::vector<Eigen::Vector3d> f0, f1;
  std::vector<uint8_t> outlier;
  core::SE3 T_C1_C0{core::ExpSO3(Eigen::Vector3d(0.004, 0.006, -0.002)),
                    Eigen::Vector3d(0.015, 0.005, 0.002)};  // one frame of the scene's motion
};
RansacInput MakeRansacInput() {
  RansacInput in;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.3 / kFocalPx);
  for (int k = 0; k < 700; ++k) {
    const double theta = std::acos(1.0 - unit(rng) * (1.0 - std::cos(0.785)));
    const double phi = 2.0 * std::numbers::pi * unit(rng);
    const Eigen::Vector3d dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
    const Eigen::Vector3d p_C1 = in.T_C1_C0 * ((2.0 + 18.0 * unit(rng)) * dir);
    Eigen::Vector3d f1 =
        (p_C1.normalized() + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).normalized();
    const bool outlier = k % 5 == 0;
    if (outlier) {
      const Eigen::Vector3d n = in.T_C1_C0.t().cross(in.T_C1_C0.q() * dir).normalized();
      f1 = (f1 + n * ((2.0 + 18.0 * unit(rng)) / kFocalPx)).normalized();
    }
    in.f0.push_back((dir + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).normalized());
    in.f1.push_back(f1);
    in.outlier.push_back(outlier);
  }
  return in;
}

void ReportRansac(benchmark::State& state, const RansacInput& in,
                  const RelativePoseRansacResult& r) {
  int kept = 0, inliers = 0, rejected = 0, outliers = 0;
  for (size_t k = 0; k < in.f0.size(); ++k) {
    if (in.outlier[k]) {
      ++outliers;
      rejected += !r.inliers[k];
    } else {
      ++inliers;
      kept += r.inliers[k];
    }
  }
  state.counters["inliers_kept"] = static_cast<double>(kept) / inliers;
  state.counters["outliers_rejected"] = static_cast<double>(rejected) / outliers;
  state.counters["ransac_iterations"] = r.iterations;
}

void BM_TwoPointRansac(benchmark::State& state) {
  const RansacInput in = MakeRansacInput();
  RelativePoseRansacResult r;
  for (auto _ : state) {
    r = TwoPointRansac(in.f0, in.f1, in.T_C1_C0.R(), kFocalPx, RelativePoseRansacOptions());
  }
  ReportRansac(state, in, r);
}
BENCHMARK(BM_TwoPointRansac)->Unit(benchmark::kMillisecond);

void BM_FivePointRansac(benchmark::State& state) {
  const RansacInput in = MakeRansacInput();
  RelativePoseRansacResult r;
  for (auto _ : state)
    r = FivePointRansac(in.f0, in.f1, kFocalPx, RelativePoseRansacOptions()).value();
  ReportRansac(state, in, r);
}
BENCHMARK(BM_FivePointRansac)->Unit(benchmark::kMillisecond);

void BM_StereoMatch(benchmark::State& state) {
  const Scene& s = TheScene();
  const ImagePyramid left = ImagePyramid::Build(s.left[0]).value();
  const ImagePyramid right = ImagePyramid::Build(s.right[0]).value();
  const std::vector<cv::Point2f> points = Detect700(s.left[0]);
  std::vector<Eigen::Vector3d> bearings;
  std::vector<uint8_t> ok;
  UnprojectPoints(s.camera, points, &bearings, &ok);
  const StereoMatcher matcher =
      StereoMatcher::Create(s.camera, s.camera, s.T_C1_C0, StereoMatcherOptions()).value();
  int matched = 0;
  for (auto _ : state) matched = matcher.Match(left, right, points, bearings)->num_matched;
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["matched"] = matched;
}
BENCHMARK(BM_StereoMatch)->Unit(benchmark::kMillisecond);

// The whole per-frame front end of a stereo VIO frame: left FeatureTracker::Process (pyramid,
// rotation-seeded KLT, 2-point RANSAC, refill to 700) + right pyramid + stereo matching. Frames
// go back and forth over the sequence so the motion stays smooth. Arg: 0 = stereo-match every
// left feature, 1 = only the tracks new in this frame (depth for initialization; what a
// keyframe-based estimator needs between keyframes), 2 = every feature plus BRISK descriptors of
// the left features (what a keyframe costs).
void BM_StereoFrame(benchmark::State& state) {
  const Scene& s = TheScene();
  TrackIdGenerator ids;
  FeatureTracker tracker = FeatureTracker::Create(s.camera, FeatureTrackerOptions(), &ids).value();
  const StereoMatcher matcher =
      StereoMatcher::Create(s.camera, s.camera, s.T_C1_C0, StereoMatcherOptions()).value();
  const BriskDescriber describer;
  const int mode = static_cast<int>(state.range(0));
  int frame = 0, step = 1, prev = -1;
  double tracked = 0, matched = 0, features = 0, frames = 0;
  std::vector<cv::Point2f> points;
  std::vector<Eigen::Vector3d> bearings;
  std::vector<double> frame_ms;
  for (auto _ : state) {
    const double start_ms = ThreadCpuMs();
    const Eigen::Matrix3d R = s.Rotation(frame, prev < 0 ? frame : prev);
    const TrackingStats stats = tracker.Process(s.left[frame], prev < 0 ? nullptr : &R).value();
    const FrameFeatures& f = tracker.features();
    const ImagePyramid right =
        ImagePyramid::Build(s.right[frame], tracker.pyramid().options()).value();
    points.clear();
    bearings.clear();
    for (size_t i = 0; i < f.size(); ++i) {
      if (mode == 1 && f.track_lengths[i] > 1) continue;
      points.push_back(f.points_px[i]);
      bearings.push_back(f.bearings[i]);
    }
    const StereoMatches m = matcher.Match(tracker.pyramid(), right, points, bearings).value();
    if (mode == 2) {
      benchmark::DoNotOptimize(describer.Describe(tracker.pyramid().image(), f.points_px).value());
    }
    frame_ms.push_back(ThreadCpuMs() - start_ms);
    tracked += stats.num_tracked;
    matched += m.num_matched;
    features += static_cast<double>(f.size());
    frames += 1;
    prev = frame;
    if (frame + step < 0 || frame + step >= kFrames) step = -step;
    frame += step;
  }
  state.counters["features"] = features / frames;
  state.counters["tracked"] = tracked / frames;
  state.counters["stereo_matched"] = matched / frames;
  state.counters["cpu_ms_p50"] = longmap::core::Percentile(frame_ms, 0.50);
  state.counters["cpu_ms_p99"] = longmap::core::Percentile(frame_ms, 0.99);
}
BENCHMARK(BM_StereoFrame)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace longmap::features

int main(int argc, char** argv) {
  // The VIO budget is for one core: no OpenCV worker threads.
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  longmap::features::TheScene();  // render before timing
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

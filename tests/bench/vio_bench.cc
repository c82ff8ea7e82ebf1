// VIO speed per frame, printed as one JSON object. Two modes:
//   vio_bench [--duration-s S] [--mono] [--set KEY=VALUE ...]
//       the estimator alone (VioEstimator::AddFrame) on the synthetic sequence of tests/unit/vio;
//   vio_bench --dataset DIR [--mono] [--frames N] [--csv FILE] [--set KEY=VALUE ...]
//       front end + estimator on an ASL recording (e.g. a `longmap sim city --stereo` session),
//       as `longmap ingest` runs them: images are decoded before the run (decoding is not VIO
//       work), OpenCV runs single-threaded, and every frame is timed as CPU time of this thread
//       (on a shared machine the wall time measures the neighbours too). Pin it to a core for the
//       per-core figure: `taskset -c 1 vio_bench --dataset ...`. --csv writes one line per frame;
//       --set overrides an option for experiments (keys: see ApplySetting).
// Both print ms per frame p50 / p99 / max, split into keyframes and the rest, and the ATE (SE3
// aligned for stereo, Sim3 for mono) as a check that speed was not bought with accuracy.


#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "shared/core/resource_usage.h"
#include "shared/core/se3.h"
#include "shared/io/asl_dataset.h"
#include "shared/vio/vio_estimator.h"
#include "shared/vio/visual_frontend.h"
#include "tests/unit/vio/synthetic_vio_scene.h"
#include "tests/unit/vio/vio_run.h"

namespace {

using longmap::core::TimeNs;
namespace vio = longmap::vio;

double Max(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

double ThreadCpuMs() { return longmap::core::NsToMilliseconds(longmap::core::ThreadCpuNs()); }

void AddStats(const std::string& name, const std::vector<double>& v, nlohmann::json* out) {
  (*out)[name + "_p50"] = longmap::core::Percentile(v, 0.5);
  (*out)[name + "_p99"] = longmap::core::Percentile(v, 0.99);
  (*out)[name + "_max"] = Max(v);
}

// T_W_I of the ground truth at t_ns, interpolated; false outside it.
bool GroundTruthAt(const longmap::io::Trajectory& gt, TimeNs t_ns, longmap::core::SE3* T) {
  const auto& poses = gt.poses;
  const auto it = std::lower_bound(
      poses.begin(), poses.end(), t_ns,
      [](const longmap::io::StampedPose& p, TimeNs t) { return p.t_ns < t; });
  if (it == poses.end()) return false;
  if (it->t_ns == t_ns) {
    *T = it->T_W_B;
    return true;
  }
  if (it == poses.begin()) return false;
  const double alpha =
      static_cast<double>(t_ns - (it - 1)->t_ns) / static_cast<double>(it->t_ns - (it - 1)->t_ns);
  *T = longmap::core::Interpolate((it - 1)->T_W_B, it->T_W_B, alpha);
  return true;
}

// The options an experiment may override, KEY=VALUE; false for an unknown key.
bool ApplySetting(const std::string& setting, vio::VisualFrontendOptions* frontend,
                  vio::VioOptions* options) {
  const size_t eq = setting.find('=');
  if (eq == std::string::npos) return false;
  const std::string key = setting.substr(0, eq);
  const double value = std::atof(setting.c_str() + eq + 1);
  const int int_value = static_cast<int>(value);
  if (key == "max_iterations") {
    options->optimizer.max_iterations = int_value;
  } else if (key == "max_newest_only_iterations") {
    options->optimizer.max_newest_only_iterations = int_value;
  } else if (key == "max_landmarks") {
    options->landmarks.max_landmarks = int_value;
  } else if (key == "max_window_landmarks") {
    options->landmarks.max_window_landmarks = int_value;
  } else if (key == "compute_covariance") {
    options->compute_covariance = int_value != 0;
  } else if (key == "max_keyframes") {
    options->max_keyframes = int_value;
  } else if (key == "klt_window_size_px") {
    frontend->tracker.klt.window_size_px = int_value;
    frontend->stereo.klt.window_size_px = int_value;
    frontend->stereo.seeded_klt.window_size_px = int_value;
  } else if (key == "klt_max_level") {
    frontend->tracker.klt.max_level = int_value;
  } else if (key == "stereo_seeded_max_level") {
    frontend->stereo.seeded_klt.max_level = int_value;
  } else if (key == "max_features") {
    frontend->tracker.detector.max_features = int_value;
  } else {
    return false;
  }
  return true;
}

int RunSynthetic(double duration_s, bool mono, const std::vector<std::string>& settings) {
  vio::testing::SceneOptions scene_options;
  scene_options.duration_s = duration_s;
  scene_options.stereo = !mono;
  vio::VisualFrontendOptions unused_frontend;
  vio::VioOptions options;
  for (const std::string& setting : settings) {
    if (!ApplySetting(setting, &unused_frontend, &options)) {
      std::fprintf(stderr, "vio_bench: unknown setting '%s'\n", setting.c_str());
      return 2;
    }
  }
  const vio::testing::Scene scene = vio::testing::MakeScene(scene_options);
  const vio::testing::RunResult run = vio::testing::RunEstimator(scene, options);
  std::vector<double> all, keyframes, others;
  for (const vio::VioResult& r : run.results) {
    if (r.status == vio::VioStatus::kInitializing) continue;
    all.push_back(r.timing.total_ms);
    (r.is_keyframe ? keyframes : others).push_back(r.timing.total_ms);
  }
  nlohmann::json out;
  out["sequence"] = mono ? "synthetic_mono_752x480" : "synthetic_stereo_752x480";
  out["duration_s"] = duration_s;
  out["frames"] = run.results.size();
  out["frames_tracked"] = run.p_est.size();
  out["keyframes"] = keyframes.size();
  AddStats("ms_per_frame", all, &out);
  AddStats("ms_per_keyframe", keyframes, &out);
  AddStats("ms_per_non_keyframe", others, &out);
  if (run.p_est.size() >= 3) {
    const vio::testing::TrajectoryScore s = vio::testing::ScoreTrajectory(run.p_est, run.p_true, mono);
    out["distance_m"] = s.distance_m;
    out["ate_rmse_m"] = s.ate_rmse_m;
  }
  out["lost"] = run.num_lost;
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

int RunDataset(const std::string& path, bool mono, int max_frames, const std::string& csv_path,
               const std::vector<std::string>& settings) {
  cv::setNumThreads(1);
  auto dataset = longmap::io::AslDataset::Open(path);
  if (!dataset.ok()) {
    std::fprintf(stderr, "vio_bench: %s\n", dataset.status().ToString().c_str());
    return 1;
  }
  longmap::sensors::Rig rig = dataset->rig();
  const bool stereo = !mono && rig.cameras.size() >= 2;
  rig.cameras.erase(rig.cameras.begin() + (stereo ? 2 : 1), rig.cameras.end());
  vio::VisualFrontendOptions frontend_options;
  frontend_options.stereo_enabled = stereo;
  vio::VioOptions vio_options;
  for (const std::string& setting : settings) {
    if (!ApplySetting(setting, &frontend_options, &vio_options)) {
      std::fprintf(stderr, "vio_bench: unknown setting '%s'\n", setting.c_str());
      return 2;
    }
  }
  auto frontend = vio::VisualFrontend::Create(rig, frontend_options);
  auto estimator = vio::VioEstimator::Create(rig, vio_options);
  if (!frontend.ok() || !estimator.ok()) {
    std::fprintf(stderr, "vio_bench: %s%s\n", frontend.status().ToString().c_str(),
                 estimator.status().ToString().c_str());
    return 1;
  }

  // (cam0 index, cam1 index) of every frame, decoded up front.
  std::vector<std::pair<size_t, size_t>> frames;
  if (stereo) {
    for (const auto& [a, b] : dataset->PairFrames(0, 1, 0).pairs) frames.emplace_back(a, b);
  } else {
    for (size_t i = 0; i < dataset->frames(0).size(); ++i) frames.emplace_back(i, i);
  }
  if (max_frames > 0 && static_cast<size_t>(max_frames) < frames.size()) frames.resize(max_frames);
  std::vector<std::vector<cv::Mat>> images(frames.size());
  for (size_t f = 0; f < frames.size(); ++f) {
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      auto image = dataset->LoadImage(c, c == 0 ? frames[f].first : frames[f].second);
      if (!image.ok()) {
        std::fprintf(stderr, "vio_bench: %s\n", image.status().ToString().c_str());
        return 1;
      }
      images[f].push_back(*image);
    }
  }

  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    csv << "frame,status,keyframe,frame_ms,frontend_ms,vio_ms,solve_ms,marginalization_ms,"
           "tracked_landmarks,landmarks,features,stereo_matches\n";
  }
  const auto& imu = dataset->imu();
  size_t next_imu = 0;
  std::vector<double> all, keyframes, others, frontend_ms, vio_ms, solve_ms, marg_ms;
  std::vector<Eigen::Vector3d> p_est, p_true;
  int lost = 0, tracked_frames = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    const TimeNs t_ns = dataset->frames(0)[frames[f].first].t_ns + rig.time_offset_ns;
    while (next_imu < imu.size() && imu[next_imu].t_ns <= t_ns) {
      (*frontend)->AddImu(imu[next_imu]);
      if (!estimator->AddImu(imu[next_imu]).ok()) return 1;
      ++next_imu;
    }
    const double t0 = ThreadCpuMs();
    auto observations = (*frontend)->Process(t_ns, images[f]);
    const double t1 = ThreadCpuMs();
    if (!observations.ok()) {
      std::fprintf(stderr, "vio_bench: %s\n", observations.status().ToString().c_str());
      return 1;
    }
    auto result = estimator->AddFrame(*observations);
    const double t2 = ThreadCpuMs();
    if (!result.ok()) {
      std::fprintf(stderr, "vio_bench: %s\n", result.status().ToString().c_str());
      return 1;
    }
    const vio::VioResult& r = *result;
    if (r.status == vio::VioStatus::kLost) ++lost;
    if (r.status == vio::VioStatus::kTracking) {
      ++tracked_frames;
      (*frontend)->SetGyroBias(r.state.gyro_bias);
      longmap::core::SE3 T_W_I;
      if (dataset->ground_truth() && GroundTruthAt(*dataset->ground_truth(), t_ns, &T_W_I)) {
        p_est.push_back(r.state.T_M_I.t());
        p_true.push_back(T_W_I.t());
      }
    }
    if (csv.is_open()) {
      csv << f << "," << vio::VioStatusName(r.status) << "," << (r.is_keyframe ? 1 : 0) << ","
          << (t2 - t0) << "," << (t1 - t0) << "," << (t2 - t1) << "," << r.timing.solve_ms << ","
          << r.timing.marginalization_ms << "," << r.num_tracked_landmarks << ","
          << r.num_landmarks << "," << (*frontend)->left().size() << ","
          << (*frontend)->right().size() << "\n";
    }
    if (r.status == vio::VioStatus::kInitializing) continue;
    all.push_back(t2 - t0);
    (r.is_keyframe ? keyframes : others).push_back(t2 - t0);
    frontend_ms.push_back(t1 - t0);
    vio_ms.push_back(t2 - t1);
    solve_ms.push_back(r.timing.solve_ms);
    marg_ms.push_back(r.timing.marginalization_ms);
  }

  nlohmann::json out;
  out["dataset"] = path;
  out["cameras"] = rig.cameras.size();
  out["frames"] = frames.size();
  out["frames_tracked"] = tracked_frames;
  out["keyframes"] = keyframes.size();
  out["lost"] = lost;
  out["resets"] = estimator->num_resets();
  out["timing"] = "thread CPU ms, OpenCV single-threaded";
  out["settings"] = settings;
  AddStats("ms_per_frame", all, &out);
  AddStats("ms_per_keyframe", keyframes, &out);
  AddStats("ms_per_non_keyframe", others, &out);
  AddStats("frontend_ms", frontend_ms, &out);
  AddStats("vio_ms", vio_ms, &out);
  AddStats("solve_wall_ms", solve_ms, &out);
  AddStats("marginalization_wall_ms", marg_ms, &out);
  if (p_est.size() >= 3) {
    const vio::testing::TrajectoryScore s = vio::testing::ScoreTrajectory(p_est, p_true, !stereo);
    out["distance_m"] = s.distance_m;
    out["ate_rmse_m"] = s.ate_rmse_m;
    out["ate_percent"] = s.distance_m > 0.0 ? 100.0 * s.ate_rmse_m / s.distance_m : 0.0;
    out["ate_alignment"] = stereo ? "se3" : "sim3";
  }
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  double duration_s = 60.0;
  bool mono = false;
  int max_frames = 0;
  std::string dataset, csv;
  std::vector<std::string> settings;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--mono") == 0) {
      mono = true;
    } else if (std::strcmp(argv[i], "--duration-s") == 0 && has_value) {
      duration_s = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--dataset") == 0 && has_value) {
      dataset = argv[++i];
    } else if (std::strcmp(argv[i], "--frames") == 0 && has_value) {
      max_frames = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--csv") == 0 && has_value) {
      csv = argv[++i];
    } else if (std::strcmp(argv[i], "--set") == 0 && has_value) {
      settings.push_back(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: vio_bench [--duration-s S] [--mono] [--set KEY=VALUE ...]\n"
                   "       vio_bench --dataset DIR [--mono] [--frames N] [--csv FILE] "
                   "[--set KEY=VALUE ...]\n");
      return 2;
    }
  }
  return dataset.empty() ? RunSynthetic(duration_s, mono, settings)
                         : RunDataset(dataset, mono, max_frames, csv, settings);
}

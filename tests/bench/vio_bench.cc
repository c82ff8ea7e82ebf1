// VIO speed per frame, printed as one JSON object, through the engine the daemon and
// `longmap ingest` run (vio::Odometry). Two modes:
//   vio_bench [--duration-s S] [--mono] [--set KEY=VALUE ...]
//       the estimator alone (Odometry::AddObservations) on the synthetic sequence of
//       tests/unit/vio;
//   vio_bench --dataset DIR [--mono] [--frames N] [--csv FILE] [--set KEY=VALUE ...]
//       front end + estimator (Odometry::AddFrame) on an ASL recording (e.g. a `longmap sim city
//       --stereo` session), as `longmap ingest` runs them: images are decoded before the run
//       (decoding is not VIO work), OpenCV runs single-threaded, and every frame is timed as CPU
//       time of this thread (on a shared machine the wall time measures the neighbours too). Pin
//       it to a core for the per-core figure: `taskset -c 1 vio_bench --dataset ...`. --csv writes
//       one line per frame.
// --set overrides a key of the `vio:` options tree (shared/vio/odometry_options_io.h) for
// experiments, by its path: --set estimator.landmarks.max_landmarks=300
// --set frontend.klt.window_size_px=11 (an unknown key or a bad value is an error).
// Both print ms per frame p50 / p99 / max, split into keyframes and the rest, and the ATE (SE3
// aligned for stereo, Sim3 for mono) as a check that speed was not bought with accuracy.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "shared/core/resource_usage.h"
#include "shared/core/se3.h"
#include "shared/core/yaml_options.h"
#include "shared/io/asl_dataset.h"
#include "shared/vio/odometry.h"
#include "shared/vio/odometry_options_io.h"
#include "tests/unit/vio/synthetic_vio_scene.h"
#include "tests/unit/vio/vio_run.h"

namespace {

using longmap::core::TimeNs;
namespace vio = longmap::vio;

double Max(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

void AddStats(const std::string& name, const std::vector<double>& v, nlohmann::json* out) {
  (*out)[name + "_p50"] = longmap::core::Percentile(v, 0.5);
  (*out)[name + "_p99"] = longmap::core::Percentile(v, 0.99);
  (*out)[name + "_max"] = Max(v);
}

// Applies the --set overrides, PATH=VALUE with PATH the keys of the `vio:` tree joined by dots.
bool ApplySettings(const std::vector<std::string>& settings, vio::OdometryOptions* options) {
  for (const std::string& setting : settings) {
    const size_t eq = setting.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "vio_bench: --set '%s': expected PATH=VALUE\n", setting.c_str());
      return false;
    }
    YAML::Node root(YAML::NodeType::Map);
    YAML::Node node = root;
    const std::string path = setting.substr(0, eq);
    for (size_t begin = 0;;) {
      const size_t dot = path.find('.', begin);
      const std::string key = path.substr(begin, dot == std::string::npos ? dot : dot - begin);
      if (dot == std::string::npos) {
        node[key] = setting.substr(eq + 1);
        break;
      }
      node[key] = YAML::Node(YAML::NodeType::Map);
      node.reset(node[key]);
      begin = dot + 1;
    }
    longmap::core::YamlOptionsReader reader(root, "--set " + setting);
    const longmap::core::Status status = vio::ReadOdometryOptions(&reader, options);
    if (!status.ok()) {
      std::fprintf(stderr, "vio_bench: %s\n", status.ToString().c_str());
      return false;
    }
  }
  return true;
}

int RunSynthetic(double duration_s, bool mono, const std::vector<std::string>& settings) {
  vio::testing::SceneOptions scene_options;
  scene_options.duration_s = duration_s;
  scene_options.stereo = !mono;
  vio::OdometryOptions options;
  if (!ApplySettings(settings, &options)) return 2;
  const vio::testing::Scene scene = vio::testing::MakeScene(scene_options);
  auto odometry = vio::Odometry::Create(scene.rig, options);
  if (!odometry.ok()) {
    std::fprintf(stderr, "vio_bench: %s\n", odometry.status().ToString().c_str());
    return 1;
  }
  std::vector<double> all, keyframes, others;
  std::vector<Eigen::Vector3d> p_est, p_true;
  int lost = 0;
  size_t next_imu = 0;
  for (const vio::testing::SceneFrame& frame : scene.frames) {
    while (next_imu < scene.imu.size() && scene.imu[next_imu].t_ns <= frame.observations.t_ns) {
      if (!(*odometry)->AddImu(scene.imu[next_imu++]).ok()) return 1;
    }
    auto result = (*odometry)->AddObservations(frame.observations);
    if (!result.ok()) {
      std::fprintf(stderr, "vio_bench: %s\n", result.status().ToString().c_str());
      return 1;
    }
    const vio::VioResult& r = result->vio;
    if (r.status == vio::VioStatus::kLost) ++lost;
    if (r.status == vio::VioStatus::kTracking) {
      p_est.push_back(r.state.T_M_I.t());
      p_true.push_back(frame.truth.T_M_I.t());
    }
    if (r.status == vio::VioStatus::kInitializing) continue;
    all.push_back(r.timing.total_ms);
    (r.is_keyframe ? keyframes : others).push_back(r.timing.total_ms);
  }
  nlohmann::json out;
  out["sequence"] = mono ? "synthetic_mono_752x480" : "synthetic_stereo_752x480";
  out["duration_s"] = duration_s;
  out["frames"] = scene.frames.size();
  out["frames_tracked"] = p_est.size();
  out["keyframes"] = keyframes.size();
  AddStats("ms_per_frame", all, &out);
  AddStats("ms_per_keyframe", keyframes, &out);
  AddStats("ms_per_non_keyframe", others, &out);
  if (p_est.size() >= 3) {
    const vio::testing::TrajectoryScore s = vio::testing::ScoreTrajectory(p_est, p_true, mono);
    out["distance_m"] = s.distance_m;
    out["ate_rmse_m"] = s.ate_rmse_m;
  }
  out["lost"] = lost;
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
  vio::OdometryOptions options;
  options.use_stereo = !mono;
  if (!ApplySettings(settings, &options)) return 2;
  auto odometry = vio::Odometry::Create(dataset->rig(), options);
  if (!odometry.ok()) {
    std::fprintf(stderr, "vio_bench: %s\n", odometry.status().ToString().c_str());
    return 1;
  }
  vio::Odometry& engine = **odometry;
  const longmap::sensors::Rig& rig = engine.rig();
  const bool stereo = rig.cameras.size() >= 2;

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
      if (!engine.AddImu(imu[next_imu]).ok()) return 1;
      ++next_imu;
    }
    auto result = engine.AddFrame(t_ns, images[f]);
    if (!result.ok()) {
      std::fprintf(stderr, "vio_bench: %s\n", result.status().ToString().c_str());
      return 1;
    }
    const vio::VioResult& r = result->vio;
    const vio::OdometryTiming& timing = result->timing;
    if (r.status == vio::VioStatus::kLost) ++lost;
    if (r.status == vio::VioStatus::kTracking) {
      ++tracked_frames;
      const std::optional<longmap::core::SE3> T_W_I =
          dataset->ground_truth() ? longmap::io::InterpolatePose(*dataset->ground_truth(), t_ns)
                                  : std::nullopt;
      if (T_W_I) {
        p_est.push_back(r.state.T_M_I.t());
        p_true.push_back(T_W_I->t());
      }
    }
    if (csv.is_open()) {
      csv << f << "," << vio::VioStatusName(r.status) << "," << (r.is_keyframe ? 1 : 0) << ","
          << timing.total_cpu_ms() << "," << timing.frontend_cpu_ms << ","
          << timing.estimator_cpu_ms << "," << r.timing.solve_ms << ","
          << r.timing.marginalization_ms << "," << r.num_tracked_landmarks << "," << r.num_landmarks
          << "," << result->features.size() << "," << result->stereo.size() << "\n";
    }
    if (r.status == vio::VioStatus::kInitializing) continue;
    all.push_back(timing.total_cpu_ms());
    (r.is_keyframe ? keyframes : others).push_back(timing.total_cpu_ms());
    frontend_ms.push_back(timing.frontend_cpu_ms);
    vio_ms.push_back(timing.estimator_cpu_ms);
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
  out["resets"] = engine.num_resets();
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

// VIO core speed on the synthetic sequence of tests/unit/vio (stereo by default): milliseconds
// per frame (AddFrame, one core), p50 / p99 / max, split into keyframes and the rest, and the
// ATE as a sanity check, printed as one JSON object.
//   vio_bench [--duration-s S] [--mono]

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/unit/vio/synthetic_vio_scene.h"
#include "tests/unit/vio/vio_run.h"

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace longmap::vio;
  testing::SceneOptions scene_options;
  scene_options.duration_s = 60.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--mono") == 0) {
      scene_options.stereo = false;
    } else if (std::strcmp(argv[i], "--duration-s") == 0 && i + 1 < argc) {
      scene_options.duration_s = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: vio_bench [--duration-s S] [--mono]\n");
      return 2;
    }
  }
  const testing::Scene scene = testing::MakeScene(scene_options);
  const testing::RunResult run = testing::RunEstimator(scene, VioOptions{});
  std::vector<double> all, keyframes, others;
  for (const VioResult& r : run.results) {
    if (r.status == VioStatus::kInitializing) continue;
    all.push_back(r.timing.total_ms);
    (r.is_keyframe ? keyframes : others).push_back(r.timing.total_ms);
  }
  nlohmann::json out;
  out["sequence"] = scene_options.stereo ? "synthetic_stereo_752x480" : "synthetic_mono_752x480";
  out["duration_s"] = scene_options.duration_s;
  out["frames"] = run.results.size();
  out["frames_tracked"] = run.p_est.size();
  out["keyframes"] = keyframes.size();
  out["ms_per_frame_p50"] = Percentile(all, 0.5);
  out["ms_per_frame_p99"] = Percentile(all, 0.99);
  out["ms_per_frame_max"] = all.empty() ? 0.0 : *std::max_element(all.begin(), all.end());
  out["ms_per_keyframe_p50"] = Percentile(keyframes, 0.5);
  out["ms_per_keyframe_p99"] = Percentile(keyframes, 0.99);
  out["ms_per_non_keyframe_p50"] = Percentile(others, 0.5);
  if (run.p_est.size() >= 3) {
    const testing::TrajectoryScore s =
        testing::ScoreTrajectory(run.p_est, run.p_true, !scene_options.stereo);
    out["distance_m"] = s.distance_m;
    out["ate_rmse_m"] = s.ate_rmse_m;
  }
  out["lost"] = run.num_lost;
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

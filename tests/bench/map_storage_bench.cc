// Map save/load at the paper's scale (Dymczyk et al.: 21k vertices, 435k landmarks, 7.3M
// observations with BRISK descriptors). Prints one JSON object; never run by ctest.
//
//   map_storage_bench [--scale S] [--dir DIR] [--keep]    build, save, load in a fresh process
//   map_storage_bench --load FILE                          load only (the child of the above)
// S scales the number of vertices (1.0 = paper scale); DIR holds the map file, deleted unless
// --keep (put --keep last). The machine may be shared: the JSON carries the CPU seconds next to
// the wall seconds, and the 1-minute load average when the load started.

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "shared/core/resource_usage.h"
#include "shared/map/storage.h"
#include "tests/unit/map/synthetic_map.h"

namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// User + system CPU seconds of this process so far: the machine may be shared, so wall time
// alone overstates the cost.
double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

}  // namespace

// The 1-minute load average (/proc/loadavg), or -1.
double LoadAverage1Min() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  double load = -1.0;
  if (f != nullptr) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1.0;
    std::fclose(f);
  }
  return load;
}

constexpr char kUsage[] =
    "usage: map_storage_bench [--scale S] [--dir DIR] [--keep]   build a synthetic map at S x the paper's\n"
    "                                                            scale (21k vertices), save it, load it\n"
    "                                                            in a fresh process; print JSON\n"
    "       map_storage_bench --load FILE                        load FILE only; print JSON\n";

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf("%s", kUsage);
      return 0;
    }
  }
  double scale = 1.0;
  std::string dir = std::filesystem::temp_directory_path().string();
  bool keep = false;
  for (int i = 1; i < argc; ++i) keep = keep || std::strcmp(argv[i], "--keep") == 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--scale") == 0) scale = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--dir") == 0) dir = argv[i + 1];
    if (std::strcmp(argv[i], "--load") == 0) {
      const double load_average = LoadAverage1Min();
      const auto start = std::chrono::steady_clock::now();
      const double cpu_start = CpuSeconds();
      const auto loaded = longmap::map::LoadMap(argv[i + 1]);
      const double cpu_s = CpuSeconds() - cpu_start;
      if (!loaded.ok()) {
        std::fprintf(stderr, "%s\n", loaded.status().ToString().c_str());
        return 1;
      }
      const nlohmann::json result = {{"load_s", Seconds(start)}, {"cpu_s", cpu_s}, {"peak_rss_mb", longmap::core::PeakRssMb()},
                                     {"observations", loaded->num_observations()},
                                     {"loadavg_1min", load_average}};
      std::printf("%s\n", result.dump().c_str());
      return 0;
    }
  }
  using longmap::testing::SyntheticMapOptions;
  // 21k vertices 0.5 m apart along a wall 4 +- 1 m away: each landmark is in view for ~8.5 m (the
  // wide-angle EuRoC lens), so ~17 vertices see it (7.3M / 435k), and 41.4 landmarks per metre
  // give 435k landmarks and ~350 observations per vertex.
  SyntheticMapOptions options;
  options.vertices_per_mission = static_cast<int>(21000 * scale);
  options.vertex_spacing_m = 0.5;
  options.landmarks_per_m = 41.4;
  options.clutter_fraction = 0.1;
  options.relative_pose_edges = false;  // a VIO map: IMU edges only
  longmap::map::IdGenerator ids(1);
  auto start = std::chrono::steady_clock::now();
  const longmap::map::Map map = longmap::testing::BuildSyntheticMap(options, &ids).map;
  const double build_s = Seconds(start);
  int64_t keypoints = 0;
  for (const auto& [id, v] : map.vertices()) {
    for (const auto& f : v.frames) keypoints += static_cast<int64_t>(f.size());
  }

  const std::string path = dir + "/longmap_bench_" + std::to_string(getpid()) + ".lmap";
  const double save_load_average = LoadAverage1Min();
  start = std::chrono::steady_clock::now();
  const double save_cpu_start = CpuSeconds();
  const longmap::core::Status saved = longmap::map::SaveMap(map, path);
  const double save_s = Seconds(start);
  const double save_cpu_s = CpuSeconds() - save_cpu_start;
  if (!saved.ok()) {
    std::fprintf(stderr, "save failed: %s\n", saved.ToString().c_str());
    return 1;
  }
  const double build_and_save_peak_rss_mb = longmap::core::PeakRssMb();

  // The load runs in a fresh process (this binary with --load) so that its peak RSS is the
  // loader's alone: a forked child would inherit the builder's resident pages.
  const std::string command = std::string("'") + argv[0] + "' --load '" + path + "'";
  std::FILE* pipe = popen(command.c_str(), "r");
  char line[4096] = {};
  const bool got = pipe != nullptr && std::fgets(line, sizeof(line), pipe) != nullptr;
  if (pipe != nullptr) pclose(pipe);
  nlohmann::json load;
  if (got) load = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  const uint64_t file_bytes = std::filesystem::file_size(path);
  if (!keep) std::filesystem::remove(path);
  if (!got || load.is_discarded() || load["observations"] != map.num_observations()) {
    std::fprintf(stderr, "load failed or lost observations\n");
    return 1;
  }
  const nlohmann::json summary = {
      {"benchmark", "map_storage"},
      {"scale", scale},
      {"vertices", map.num_vertices()},
      {"landmarks", map.num_landmarks()},
      {"observations", map.num_observations()},
      {"keypoints", keypoints},
      {"edges", map.num_edges()},
      {"build_s", build_s},
      {"save_s", save_s},
      {"save_cpu_s", save_cpu_s},
      {"save_loadavg_1min", save_load_average},
      {"load_s", load["load_s"]},
      {"load_cpu_s", load["cpu_s"]},
      {"load_loadavg_1min", load["loadavg_1min"]},
      {"file_bytes", file_bytes},
      {"file_mb", file_bytes / 1048576.0},
      {"build_and_save_peak_rss_mb", build_and_save_peak_rss_mb},
      {"load_process_peak_rss_mb", load["peak_rss_mb"]},
  };
  std::printf("%s\n", summary.dump().c_str());
  return 0;
}

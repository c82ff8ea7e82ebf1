// longmap bench-ba --synthetic: the full-batch VI problem at the paper's scale (Dymczyk et al.:
// 21k keyframes, 435k landmarks, 7.3M observations; 512.3 s per iteration, 12.9 GB), built in
// memory by mapper/synthetic/synthetic_vi_map.h, perturbed, then optimized. A benchmark: it
// prints JSON and is never run by ctest.
//
// The linear solver was chosen with it (VisualInertialOptions::linear_solver has the numbers).

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "mapper/synthetic/synthetic_vi_map.h"
#include "mapper/optimization/visual_inertial_optimizer.h"
#include "mapper/summarization/landmark_summarization.h"
#include "shared/core/resource_usage.h"
#include "shared/core/time.h"

namespace longmap::cli {
namespace {

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double SecondsSince(core::TimeNs start_ns) {
  return core::NsToSeconds(core::MonotonicClock::Instance().NowNs() - start_ns);
}

}  // namespace

int RunBenchBa(int argc, char** argv) {
  CLI::App app{
      "Benchmarks the full-batch VI optimizer on a synthetic map of the paper's scale: "
      "missions driving laps of one loop past landmarks, IMU between keyframes, pixel "
      "noise; the stored estimate is perturbed, then optimized for --iterations. Prints "
      "s_per_iteration (Ceres' minimizer time / iterations), peak_rss_mb (getrusage) and "
      "the cost. --iterations 0 only builds (and with --save writes) the map; "
      "--summarize-keep N also times `summarize` on it.",
      "longmap bench-ba"};
  bool synthetic = false, json = false;
  synthetic::SyntheticViMapOptions map_options;
  map_options.num_missions = 4;
  map_options.keyframes = 21000;
  map_options.landmarks = 435000;
  map_options.observations = 7300000;
  map_options.keyframe_spacing_m = 0.75;
  map_options.speed_mps = 1.5;
  map_options.position_noise_m = 0.05;
  map_options.rotation_noise_rad = 0.005;
  map_options.velocity_noise_mps = 0.05;
  map_options.landmark_noise_m = 0.05;
  map_options.keep_truth = false;
  optimization::VisualInertialOptions options;
  options.max_iterations = 2;
  std::string save;
  app.add_flag("--synthetic", synthetic, "benchmark on a synthetic map (the only mode)")
      ->required();
  app.add_option("--keyframes", map_options.keyframes, "keyframes over all missions")
      ->capture_default_str();
  app.add_option("--landmarks", map_options.landmarks,
                 "landmarks placed (those seen < 2 times dropped)")
      ->capture_default_str();
  app.add_option("--observations", map_options.observations, "observations in total")
      ->capture_default_str();
  app.add_option("--missions", map_options.num_missions, "missions (laps of the same loop)")
      ->capture_default_str();
  app.add_option("--seed", map_options.seed, "random seed")->capture_default_str();
  app.add_option("--iterations", options.max_iterations, "Levenberg-Marquardt iterations (0: none)")
      ->capture_default_str();
  std::string linear_solver = optimization::LinearSolverName(options.linear_solver);
  app.add_option("--linear-solver", linear_solver, "auto, sparse_schur or iterative_schur")
      ->capture_default_str();
  app.add_option("--threads", options.num_threads, "Ceres threads; 0: all hardware threads")
      ->capture_default_str();
  int64_t summarize_keep = 0;
  app.add_option("--summarize-keep", summarize_keep,
                 "then summarize the map to this many landmarks and time it (0: no)")
      ->capture_default_str();
  app.add_option("--save", save, "write the synthetic map (before optimization) to this file");
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  const core::Expected<optimization::LinearSolver> parsed_solver =
      optimization::LinearSolverFromName(linear_solver);
  if (!parsed_solver.ok()) {
    return Fail("bench-ba", "bench-ba option linear_solver: " + parsed_solver.status().message());
  }
  options.linear_solver = *parsed_solver;
  const bool optimize = options.max_iterations > 0;
  options.iterations_per_round = std::max(1, options.max_iterations);  // one round: no rejection
  if (optimize) {
    if (const core::Status valid = options.Validate(); !valid.ok())
      return Fail("bench-ba", valid.ToString());
  }
  const core::TimeNs start_ns = core::MonotonicClock::Instance().NowNs();
  map::IdGenerator ids(map_options.seed);
  core::Expected<synthetic::SyntheticViMap> synthetic_map =
      synthetic::BuildSyntheticViMap(map_options, &ids);
  if (!synthetic_map.ok()) return Fail("bench-ba", synthetic_map.status().ToString());
  map::Map& map = synthetic_map->map;
  const double generate_seconds = SecondsSince(start_ns);
  const map::MapStatistics stats = map::ComputeStatistics(map);
  std::fprintf(
      stderr,
      "bench-ba: built %ld keyframes, %ld landmarks (%ld good), %ld observations in %.1f s\n",
      stats.vertices, stats.landmarks, stats.good_landmarks, stats.observations, generate_seconds);
  if (!save.empty()) {
    if (const core::Status saved = SaveMapWithProgress(map, save); !saved.ok())
      return Fail("bench-ba", saved.ToString());
  }
  nlohmann::json result = {{"command", "bench-ba"},
                           {"keyframes", stats.vertices},
                           {"missions", stats.missions},
                           {"landmarks", stats.landmarks},
                           {"good_landmarks", stats.good_landmarks},
                           {"observations", stats.observations},
                           {"observations_per_keyframe", static_cast<double>(stats.observations) /
                                                             static_cast<double>(stats.vertices)},
                           {"generate_seconds", generate_seconds},
                           {"linear_solver", optimization::LinearSolverName(options.linear_solver)},
                           {"threads", options.num_threads}};
  if (optimize) {
    const auto report = optimization::OptimizeVisualInertial(&map, options);
    if (!report.ok()) return Fail("bench-ba", report.status().ToString());
    const double s_per_iteration =
        report->iterations > 0 ? report->minimizer_seconds / report->iterations : 0.0;
    result.update({{"reprojection_terms", report->reprojection_terms},
                   {"cross_mission_terms", report->cross_mission_terms},
                   {"imu_terms", report->imu_terms},
                   {"iterations", report->iterations},
                   {"s_per_iteration", s_per_iteration},
                   {"build_problem_seconds", report->build_seconds},
                   {"solve_seconds", report->solve_seconds},
                   {"minimizer_seconds", report->minimizer_seconds},
                   {"initial_cost", report->initial_cost},
                   {"final_cost", report->final_cost},
                   {"termination", report->termination},
                   {"history", nlohmann::json::array()}});
    for (const optimization::IterationRecord& r : report->history) {
      result["history"].push_back({{"iteration", r.iteration},
                                   {"cost", r.cost},
                                   {"iteration_time_s", r.iteration_time_s},
                                   {"linear_solver_iterations", r.linear_solver_iterations}});
    }
    std::printf(
        "bench-ba: %ld reprojection + %ld IMU terms, %d iterations, %.2f s per iteration, "
        "cost %.6e -> %.6e\n",
        report->reprojection_terms, report->imu_terms, report->iterations, s_per_iteration,
        report->initial_cost, report->final_cost);
  }
  if (summarize_keep > 0) {
    summarization::SummarizationOptions summarize;
    summarize.keep = summarize_keep;
    const double cpu_before_s = CpuSeconds();
    const auto report = summarization::SummarizeLandmarks(&map, summarize);
    result["summarize_cpu_seconds"] = CpuSeconds() - cpu_before_s;
    if (!report.ok()) return Fail("bench-ba", report.status().ToString());
    result.update({{"summarize_keep", summarize_keep},
                   {"summarize_candidates", report->candidates},
                   {"summarize_seconds", report->seconds},
                   {"summarize_keyframes_short_after", report->keyframes_short_after},
                   {"summarize_objective", report->objective},
                   {"summarize_greedy_objective", report->greedy_objective},
                   {"summarize_partitions", report->partitions},
                   {"summarize_partitions_proven_optimal", report->partitions_proven_optimal}});
    std::printf("bench-ba: summarized %ld candidates to %ld landmarks in %.1f s\n",
                report->candidates, report->kept, report->seconds);
  }
  result["seconds"] = SecondsSince(start_ns);
  result["peak_rss_mb"] = core::PeakRssMb();
  std::printf("bench-ba: peak RSS %.0f MB, %.1f s in total\n", core::PeakRssMb(), SecondsSince(start_ns));
  if (json) PrintJsonLine(result);
  return 0;
}

}  // namespace longmap::cli

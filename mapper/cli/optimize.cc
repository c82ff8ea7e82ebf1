// longmap optimize MAP -o OUT: full-batch visual-inertial optimization
// (mapper/optimization/visual_inertial_optimizer.h).

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "mapper/optimization/visual_inertial_optimizer.h"
#include "shared/core/progress.h"

namespace longmap::cli {

// {"round", "iteration", "cost", "cost_change", "gradient_max_norm", "step_successful",
//  "linear_solver_iterations", "iteration_time_s", "cumulative_time_s"} per Ceres iteration.
nlohmann::json IterationHistoryJson(const std::vector<optimization::IterationRecord>& history) {
  nlohmann::json out = nlohmann::json::array();
  for (const optimization::IterationRecord& r : history) {
    out.push_back({{"round", r.round},
                   {"iteration", r.iteration},
                   {"cost", r.cost},
                   {"cost_change", r.cost_change},
                   {"gradient_max_norm", r.gradient_max_norm},
                   {"step_successful", r.step_successful},
                   {"linear_solver_iterations", r.linear_solver_iterations},
                   {"iteration_time_s", r.iteration_time_s},
                   {"cumulative_time_s", r.cumulative_time_s}});
  }
  return out;
}

int RunOptimize(int argc, char** argv) {
  CLI::App app{
      "Full-batch visual-inertial optimization of every mission with a known base frame "
      "(maplab's optvi): reprojection terms of good landmarks under a robust loss, "
      "preintegrated IMU terms with bias random walk between consecutive vertices, gauge "
      "fixed at the first vertex (position and yaw) of each co-observation component. "
      "Runs in rounds; between rounds, observations reprojecting worse than "
      "--max-reprojection-error-px are unlinked and the IMU terms re-preintegrated. "
      "Prints the cost and time of every Ceres iteration.",
      "longmap optimize"};
  std::string path, out;
  bool json = false;
  optimization::VisualInertialOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--iterations", options.max_iterations, "Levenberg-Marquardt iterations in total")
      ->capture_default_str();
  app.add_option("--iterations-per-round", options.iterations_per_round,
                 "iterations between outlier rejections")
      ->capture_default_str();
  app.add_option("--max-reprojection-error-px", options.max_reprojection_error_px,
                 "observations reprojecting worse than this after a round are unlinked, px")
      ->capture_default_str();
  std::string loss = optimization::RobustLossName(options.loss);
  app.add_option("--loss", loss, "robust loss: cauchy, huber or none")->capture_default_str();
  app.add_option("--loss-scale", options.loss_scale, "robust loss scale, in keypoint sigmas")
      ->capture_default_str();
  app.add_flag("--optimize-base-frames", options.optimize_base_frames,
               "optimize T_G_M of missions other than each component's anchor");
  std::string linear_solver = optimization::LinearSolverName(options.linear_solver);
  app.add_option("--linear-solver", linear_solver, "auto, sparse_schur or iterative_schur")
      ->capture_default_str();
  app.add_option("--threads", options.num_threads, "Ceres threads; 0: all hardware threads")
      ->capture_default_str();
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  const core::Expected<optimization::RobustLoss> parsed_loss =
      optimization::RobustLossFromName(loss);
  if (!parsed_loss.ok()) {
    return Fail("optimize", "optimize option loss: " + parsed_loss.status().message());
  }
  options.loss = *parsed_loss;
  const core::Expected<optimization::LinearSolver> parsed_solver =
      optimization::LinearSolverFromName(linear_solver);
  if (!parsed_solver.ok()) {
    return Fail("optimize", "optimize option linear_solver: " + parsed_solver.status().message());
  }
  options.linear_solver = *parsed_solver;
  if (const core::Status valid = options.Validate(); !valid.ok())
    return Fail("optimize", valid.ToString());
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("optimize", map.status().ToString());
  core::ProgressOptions progress_options;
  progress_options.label = "iterations";
  progress_options.total = options.max_iterations;
  core::ProgressReporter progress(progress_options);
  const auto report = optimization::OptimizeVisualInertial(&*map, options, &progress);
  progress.Finish();
  if (!report.ok()) return Fail("optimize", path + ": " + report.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(*map, out); !saved.ok()) {
    return Fail("optimize", saved.ToString());
  }
  std::printf(
      "round iteration          cost   cost_change    |gradient|  step      time_s  "
      "cumulative_s\n");
  for (const optimization::IterationRecord& r : report->history) {
    std::printf("%5d %9d %13.6e %13.6e %13.6e  %-8s %7.3f %13.3f\n", r.round, r.iteration, r.cost,
                r.cost_change, r.gradient_max_norm, r.step_successful ? "accepted" : "rejected",
                r.iteration_time_s, r.cumulative_time_s);
  }
  for (const std::string& skipped : report->skipped_missions)
    std::printf("skipped mission %s\n", skipped.c_str());
  std::printf(
      "%s -> %s: %d missions, %ld vertices, %ld landmarks, %ld reprojection terms (%ld across "
      "missions), %ld IMU terms; cost %.6e -> %.6e in %d iterations over %d rounds (%.2f s); "
      "%ld observations rejected, %ld landmarks marked bad, mean reprojection error %.3f px\n",
      path.c_str(), out.c_str(), report->missions, report->vertices, report->landmarks,
      report->reprojection_terms, report->cross_mission_terms, report->imu_terms,
      report->initial_cost, report->final_cost, report->iterations, report->rounds,
      report->total_seconds, report->rejected_observations, report->landmarks_marked_bad,
      report->mean_reprojection_error_px);
  std::printf("gauge: %s\n", report->gauge.c_str());
  if (json) {
    PrintJsonLine({{"command", "optimize"},
                   {"map", path},
                   {"output", out},
                   {"missions", report->missions},
                   {"skipped_missions", report->skipped_missions},
                   {"vertices", report->vertices},
                   {"landmarks", report->landmarks},
                   {"reprojection_terms", report->reprojection_terms},
                   {"cross_mission_terms", report->cross_mission_terms},
                   {"imu_terms", report->imu_terms},
                   {"initial_cost", report->initial_cost},
                   {"final_cost", report->final_cost},
                   {"iterations", report->iterations},
                   {"rounds", report->rounds},
                   {"rejected_observations", report->rejected_observations},
                   {"landmarks_marked_bad", report->landmarks_marked_bad},
                   {"mean_reprojection_error_px", report->mean_reprojection_error_px},
                   {"build_seconds", report->build_seconds},
                   {"solve_seconds", report->solve_seconds},
                   {"seconds", report->total_seconds},
                   {"termination", report->termination},
                   {"gauge", report->gauge},
                   {"history", IterationHistoryJson(report->history)},
                   {"after", StatisticsJson(map::ComputeStatistics(*map))}});
  }
  return 0;
}

}  // namespace longmap::cli

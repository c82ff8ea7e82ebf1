// longmap posegraph: robust optimization of a 2D or 3D g2o pose graph. A thin shell over
// mapper/posegraph/; the definitions its --help prints are those of the library (residuals.h,
// g2o_io.h, factors.h).

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/posegraph/g2o_io.h"
#include "mapper/posegraph/initialization.h"
#include "mapper/posegraph/optimizer.h"
#include "mapper/posegraph/residuals.h"
#include "mapper/synthetic/synthetic_pose_graph.h"
#include "shared/core/log.h"
#include "shared/eval/alignment.h"
#include "shared/eval/ate.h"

namespace longmap::cli {
namespace {

constexpr const char* kCommand = "posegraph";

constexpr const char* kDefinitions = R"(Definitions:
  Residual  3D (EDGE_SE3:QUAT): r = Log(Z_ij^-1 * T_i^-1 * T_j) = [rho; phi] in R^6, the SE(3)
            logarithm, translation part first; Z_ij the measured T_i_j, T_i the pose of vertex i
            (p_world = T_i * p_i).
            2D (EDGE_SE2): r = [R(th_z)^T (R(th_i)^T (t_j - t_i) - t_z); wrap(th_j - th_i - th_z)],
            g2o's EDGE_SE2 error.
  Cost      F = 0.5 * sum over all edges of r^T Omega r, Omega the edge's information matrix;
            initial_cost and final_cost are F before and after the solve, every edge at full
            weight (switches and robust kernels ignored). initial/final_objective are what the
            solver minimized (see --robust).
  Omega     EDGE_SE2: as in the file, over [dx dy dth]. EDGE_SE3:QUAT: the file's information is
            over g2o's error [t; qx qy qz]; since q_xyz = phi / 2 to first order it is used as
            S Omega_file S, S = diag(1, 1, 1, 1/2, 1/2, 1/2) (rotation block / 4, cross terms / 2),
            which makes F agree with g2o's 0.5 chi2 near the optimum; the output file gets
            Omega_file back.
  Loops     an edge between non-consecutive ids (|i - j| != 1). Only loops are robustified.
  --robust  none: every edge at full weight. switchable (Sunderhauf & Protzel 2012): a switch
            s in [0, 1] per loop, term 0.5 s^2 r^T Omega r plus the prior 0.5 (1 - s)^2 / V
            (--switch-variance V; a loop alone settles at s = 1 / (1 + V r^T Omega r)); loops
            with s < 0.5 are reported as switched off. cauchy: the loops' terms become
            0.5 c^2 log(1 + r^T Omega r / c^2) (Ceres CauchyLoss, c = --cauchy-scale).
  --init    file: the VERTEX lines. odometry: compose the odometry edges from the first vertex.
            chordal (Carlone et al. 2015): rotations by linear least squares on the rotation
            matrices over all edges, projected to SO(3)/SO(2), then translations by linear
            least squares. auto (default): file when every vertex has a VERTEX line, else
            odometry.
  Gauge     FIX lines, else the smallest id, are held constant (one per connected component).
  --synthetic builds the input instead of reading it (a 2D grid walk or a 3D sphere with known
            truth, mapper/synthetic/synthetic_pose_graph.h) and reports the ATE against the
            truth (rigid Umeyama alignment, position RMSE in m).
Exit status 0 on success, 1 on any error (the message names the file and line).)";

double AteRmse(const posegraph::PoseGraph& graph, const std::vector<core::SE3>& truth) {
  std::vector<Eigen::Vector3d> p_est, p_gt;
  for (const auto& [id, vertex] : graph.vertices) {
    p_est.push_back(vertex.T_W_V.t());
    p_gt.push_back(truth[static_cast<size_t>(id)].t());
  }
  const core::Expected<eval::Sim3Transform> S = eval::AlignUmeyama(p_est, p_gt, false);
  if (!S.ok()) return -1.0;
  std::vector<Eigen::Vector3d> aligned;
  for (const Eigen::Vector3d& p : p_est) aligned.push_back(*S * p);
  return eval::ComputeAte(p_gt, aligned).stats_m.rmse;
}

bool AllVerticesHavePoses(const posegraph::PoseGraph& graph) {
  for (const auto& [id, vertex] : graph.vertices) {
    if (!vertex.has_pose) return false;
  }
  return true;
}

}  // namespace

int RunPosegraph(int argc, char** argv) {
  CLI::App app{
      "Optimizes a 2D (EDGE_SE2) or 3D (EDGE_SE3:QUAT) g2o pose graph, with robust "
      "loop closures (switchable constraints or Cauchy) and chordal initialization.",
      "longmap posegraph"};
  std::string input, output, robust = "none", init = "auto", synthetic, write_input;
  int max_iterations = 100, threads = 1, synthetic_vertices = 2500;
  double switch_variance = posegraph::kDefaultSwitchVariance, cauchy_scale = 1.0;
  double false_loops = 0.0;
  uint64_t seed = 1;
  bool json = false, verbose = false;
  app.add_option("input", input, "input g2o file");
  app.add_option("-o,--output", output, "output g2o file with the optimized poses");
  app.add_option("--robust", robust, "none|switchable|cauchy")
      ->check(CLI::IsMember({"none", "switchable", "cauchy"}))
      ->capture_default_str();
  app.add_option("--init", init, "auto|file|odometry|chordal")
      ->check(CLI::IsMember({"auto", "file", "odometry", "chordal"}))
      ->capture_default_str();
  AddSolverFlags(&app, &max_iterations, &threads, &verbose);
  app.add_option("--switch-variance", switch_variance, "variance V of the switch priors")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--cauchy-scale", cauchy_scale, "Cauchy scale c, in whitened residual units")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--synthetic", synthetic, "2d|3d: solve a synthetic graph instead of a file")
      ->check(CLI::IsMember({"2d", "3d"}));
  app.add_option("--vertices", synthetic_vertices, "--synthetic: number of vertices")
      ->check(CLI::Range(10, 100000000))
      ->capture_default_str();
  app.add_option("--false-loops", false_loops, "--synthetic: false loops per true loop")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--seed", seed, "--synthetic: random seed")->capture_default_str();
  app.add_option("--write-input", write_input, "--synthetic: also write the generated graph here");
  AddJsonFlag(&app, &json);
  app.footer(kDefinitions);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  if (synthetic.empty() == input.empty()) {
    return Fail(kCommand, "give either an input g2o file or --synthetic 2d|3d");
  }
  if (synthetic.empty() && output.empty()) return Fail(kCommand, "-o OUT.g2o is required");

  posegraph::PoseGraph graph;
  std::vector<core::SE3> truth;
  size_t synthetic_false_loops = 0;
  std::vector<bool> is_false_loop;
  if (!synthetic.empty()) {
    synthetic::SyntheticPoseGraphOptions options;
    options.dimension =
        synthetic == "2d" ? posegraph::GraphDimension::k2d : posegraph::GraphDimension::k3d;
    options.num_vertices = synthetic_vertices;
    options.false_loop_fraction = false_loops;
    options.seed = seed;
    if (options.dimension == posegraph::GraphDimension::k2d) options.loop_probability = 0.5;
    core::Expected<synthetic::SyntheticPoseGraph> made = synthetic::MakeSyntheticPoseGraph(options);
    if (!made.ok()) return Fail(kCommand, made.status().ToString());
    graph = std::move(made->graph);
    truth = std::move(made->truth);
    is_false_loop = std::move(made->is_false_loop);
    synthetic_false_loops = made->false_loops;
    if (!write_input.empty()) {
      if (const core::Status s = posegraph::WriteG2o(graph, write_input); !s.ok()) {
        return Fail(kCommand, s.ToString());
      }
    }
  } else {
    core::Expected<posegraph::PoseGraph> read = posegraph::ReadG2o(input);
    if (!read.ok()) return Fail(kCommand, read.status().ToString());
    graph = std::move(read).value();
  }
  for (posegraph::PoseGraphEdge& e : graph.edges) e.switch_variance = switch_variance;

  const posegraph::InitMethod init_method =
      init == "auto" ? (AllVerticesHavePoses(graph) ? posegraph::InitMethod::kFile
                                                    : posegraph::InitMethod::kOdometry)
                     : posegraph::InitMethodFromName(init).value();  // checked by CLI11
  const auto init_start = std::chrono::steady_clock::now();
  if (const core::Status s = posegraph::InitializePoseGraph(init_method, &graph); !s.ok()) {
    return Fail(kCommand, (input.empty() ? synthetic : input) + ": " + s.ToString());
  }
  const double init_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - init_start).count();
  const double initial_ate_m = truth.empty() ? -1.0 : AteRmse(graph, truth);

  posegraph::PoseGraphOptimizerOptions options;
  options.robust = posegraph::RobustKernelFromName(robust).value();  // checked by CLI11
  options.max_iterations = max_iterations;
  options.cauchy_scale = cauchy_scale;
  options.num_threads = threads;
  options.log_iterations = verbose;
  const core::Expected<posegraph::PoseGraphSolveSummary> solved =
      posegraph::OptimizePoseGraph(options, &graph);
  if (!solved.ok()) return Fail(kCommand, solved.status().ToString());
  const posegraph::PoseGraphSolveSummary& s = *solved;
  if (!output.empty()) {
    if (const core::Status w = posegraph::WriteG2o(graph, output); !w.ok()) {
      return Fail(kCommand, w.ToString());
    }
  }

  std::printf("%s %s graph: %zu vertices, %zu edges (%zu loops)\n",
              input.empty() ? "synthetic" : input.c_str(),
              posegraph::GraphDimensionName(graph.dimension), graph.vertices.size(),
              graph.edges.size(), s.loop_edges);
  std::printf("init %s (%.3f s), robust %s: cost %.9g -> %.9g in %d iterations, %.3f s (%s)\n",
              posegraph::InitMethodName(init_method), init_seconds, robust.c_str(), s.initial_cost,
              s.final_cost, s.iterations, s.seconds, s.converged ? "converged" : "not converged");
  if (options.robust == posegraph::RobustKernel::kSwitchable) {
    std::printf("loops switched off (s < 0.5): %zu of %zu\n", s.loops_switched_off, s.loop_edges);
  }
  double ate_m = -1.0;
  size_t false_loops_switched_off = 0;
  if (!truth.empty()) {
    ate_m = AteRmse(graph, truth);
    for (size_t k = 0; k < graph.edges.size(); ++k) {
      false_loops_switched_off += is_false_loop[k] && graph.edges[k].switch_value < 0.5;
    }
    std::printf("ATE rmse %.6f m (initial %.6f m), %zu false loops\n", ate_m, initial_ate_m,
                synthetic_false_loops);
  }
  if (!output.empty()) std::printf("wrote %s\n", output.c_str());

  if (json) {
    nlohmann::json summary = {
        {"command", kCommand},
        {"input", input.empty() ? "synthetic " + synthetic : input},
        {"output", output},
        {"dimension", posegraph::GraphDimensionName(graph.dimension)},
        {"vertices", graph.vertices.size()},
        {"edges", graph.edges.size()},
        {"loop_edges", s.loop_edges},
        {"robust", robust},
        {"init", posegraph::InitMethodName(init_method)},
        {"init_seconds", init_seconds},
        {"initial_cost", s.initial_cost},
        {"final_cost", s.final_cost},
        {"initial_objective", s.initial_objective},
        {"final_objective", s.final_objective},
        {"iterations", s.iterations},
        {"seconds", s.seconds},
        {"cpu_seconds", s.cpu_seconds},
        {"converged", s.converged},
        {"termination", s.termination},
        {"loops_switched_off", s.loops_switched_off},
    };
    if (!truth.empty()) {
      summary["ate_rmse_m"] = ate_m;
      summary["initial_ate_rmse_m"] = initial_ate_m;
      summary["false_loops"] = synthetic_false_loops;
      summary["false_loops_switched_off"] = false_loops_switched_off;
    }
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli

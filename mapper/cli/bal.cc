// longmap bal FILE: solves a "Bundle Adjustment in the Large" problem (mapper/bal/), the standard
// benchmark of the optimizer core.

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mapper/bal/bal_problem.h"
#include "mapper/bal/bal_solver.h"
#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"

namespace longmap::cli {
namespace {

constexpr const char* kCommand = "bal";

constexpr const char* kDefinitions = R"(Definitions:
  Format    "<cameras> <points> <observations>", then per observation "<camera> <point> <x> <y>",
            then 9 parameters per camera (Rodrigues r1 r2 r3, t1 t2 t3, f, k1, k2), then 3 per
            point (X Y Z); any whitespace between numbers.
  Model     P = R(r) X + t, p = -P / P.z, r(p) = 1 + k1 |p|^2 + k2 |p|^4, pixel = f r(p) p.
  Cost      0.5 * sum over observations of |pixel - observed|^2 (px^2), before (initial_cost)
            and after (final_cost) the solve. Levenberg-Marquardt over all cameras (intrinsics
            included) and points, points eliminated by the Schur complement.
Exit status 0 on success, 1 on any error (the message names the file, line and field).)";

}  // namespace

int RunBal(int argc, char** argv) {
  CLI::App app{"Bundle adjustment of a BAL problem file with Ceres.", "longmap bal"};
  std::string path, linear_solver = "sparse_schur", output;
  int max_iterations = 50, threads = 1;
  bool json = false, verbose = false;
  app.add_option("file", path, "BAL problem (text, uncompressed)")->required();
  app.add_option("--linear-solver", linear_solver, "sparse_schur|iterative_schur")
      ->check(CLI::IsMember({"sparse_schur", "iterative_schur"}))
      ->capture_default_str();
  AddSolverFlags(&app, &max_iterations, &threads, &verbose);
  app.add_option("-o,--output", output, "write the optimized problem here (BAL format)");
  AddJsonFlag(&app, &json);
  app.footer(kDefinitions);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  core::Expected<bal::BalProblem> problem = bal::ReadBalProblem(path);
  if (!problem.ok()) return Fail(kCommand, problem.status().ToString());
  bal::BalSolverOptions options;
  options.linear_solver = bal::BalLinearSolverFromName(linear_solver).value();  // checked by CLI11
  options.max_iterations = max_iterations;
  options.num_threads = threads;
  options.log_iterations = verbose;
  const core::Expected<bal::BalSolveSummary> solved = bal::SolveBalProblem(options, &*problem);
  if (!solved.ok()) return Fail(kCommand, path + ": " + solved.status().ToString());
  const bal::BalSolveSummary& s = *solved;
  if (!output.empty()) {
    if (const core::Status w = bal::WriteBalProblem(*problem, output); !w.ok()) {
      return Fail(kCommand, w.ToString());
    }
  }
  std::printf("%s: %zu cameras, %zu points, %zu observations\n", path.c_str(),
              problem->cameras.size(), problem->points.size(), problem->observations.size());
  std::printf("%s: cost %.9g -> %.9g px^2 in %d iterations, %.3f s (%s)\n", linear_solver.c_str(),
              s.initial_cost, s.final_cost, s.iterations, s.seconds,
              s.converged ? "converged" : "not converged");
  if (json) {
    PrintJsonLine({{"command", kCommand},
                   {"input", path},
                   {"cameras", problem->cameras.size()},
                   {"points", problem->points.size()},
                   {"observations", problem->observations.size()},
                   {"linear_solver", linear_solver},
                   {"initial_cost", s.initial_cost},
                   {"final_cost", s.final_cost},
                   {"iterations", s.iterations},
                   {"seconds", s.seconds},
                   {"cpu_seconds", s.cpu_seconds},
                   {"converged", s.converged},
                   {"termination", s.termination}});
  }
  return 0;
}

}  // namespace longmap::cli

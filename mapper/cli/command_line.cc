#include "mapper/cli/command_line.h"

namespace longmap::cli {

void AddJsonFlag(CLI::App* app, bool* json) {
  app->add_flag("--json", *json, "print one JSON object as the last line of stdout");
}

void AddSolverFlags(CLI::App* app, int* max_iterations, int* threads, bool* verbose) {
  app->add_option("--max-iterations", *max_iterations, "Levenberg-Marquardt iterations at most")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_option("--threads", *threads, "solver threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_flag("--verbose", *verbose, "a line per solver iteration on stderr");
}

std::optional<int> ParseCommandLine(CLI::App* app, int argc, char** argv) {
  try {
    app->parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app->exit(e);
  }
  return std::nullopt;
}

}  // namespace longmap::cli

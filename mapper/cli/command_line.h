#pragma once

// The CLI11 pieces every subcommand repeats: its --json flag, the solver flags of the commands
// that run a Ceres solve, and parsing argv with CLI11's --help / error exit.

#include <optional>

#include <CLI/CLI.hpp>

namespace longmap::cli {

// --json: "print one JSON object as the last line of stdout" (command.h's contract).
void AddJsonFlag(CLI::App* app, bool* json);

// --max-iterations (>= 0), --threads (>= 1), their defaults shown in --help, and --verbose (a line
// per solver iteration on stderr).
void AddSolverFlags(CLI::App* app, int* max_iterations, int* threads, bool* verbose);

// Parses argv into app. Returns the exit code the command must return now (0 after --help, CLI11's
// code after a parse error, with its message printed), or nullopt to go on.
std::optional<int> ParseCommandLine(CLI::App* app, int argc, char** argv);

}  // namespace longmap::cli

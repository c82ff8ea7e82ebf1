#pragma once

// The longmap command line: one file per subcommand, each a thin shell over the libraries
// (COLMAP's exe/ layout). A subcommand parses its flags with CLI11, prints human-readable results,
// and with --json prints one JSON object as the last line of stdout. Logs go to stderr.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace longmap::cli {

// argv[0] is the subcommand's name. Returns the process exit code.
using CommandFunction = int (*)(int argc, char** argv);

struct Command {
  const char* name;
  const char* summary;
  CommandFunction run;
};

// Every subcommand, in the order `longmap --help` lists them.
const std::vector<Command>& Commands();

// Prints `summary` as one line of JSON on stdout (the --json contract).
void PrintJsonLine(const nlohmann::json& summary);

// Prints "longmap <command>: <message>" on stderr and returns the failure exit code (1).
int Fail(const std::string& command, const std::string& message);

}  // namespace longmap::cli

// longmap: the offline toolkit. `longmap <command> --help` documents each command.

#include <cstdio>
#include <cstring>
#include <iostream>

#include "mapper/cli/command.h"

namespace longmap::cli {

void PrintJsonLine(const nlohmann::json& summary) {
  std::cout << summary.dump() << std::endl;
}

int Fail(const std::string& command, const std::string& message) {
  std::cerr << "longmap " << command << ": " << message << std::endl;
  return 1;
}

namespace {

void PrintUsage(std::FILE* out) {
  std::fprintf(out, "usage: longmap <command> [options]   (longmap <command> --help)\n\ncommands:\n");
  for (const Command& c : Commands()) std::fprintf(out, "  %-18s %s\n", c.name, c.summary);
}

}  // namespace
}  // namespace longmap::cli

int main(int argc, char** argv) {
  using longmap::cli::Commands;
  if (argc < 2) {
    longmap::cli::PrintUsage(stderr);
    return 2;
  }
  if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    longmap::cli::PrintUsage(stdout);
    return 0;
  }
  for (const auto& command : Commands()) {
    if (std::strcmp(argv[1], command.name) == 0) return command.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "longmap: unknown command '%s'\n\n", argv[1]);
  longmap::cli::PrintUsage(stderr);
  return 2;
}

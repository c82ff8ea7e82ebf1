// longmap join MAP... -o OUT: missions of several maps side by side, unaligned
// (mapper/join/join.h).

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "mapper/join/join.h"

namespace longmap::cli {

int RunJoin(int argc, char** argv) {
  CLI::App app{"Puts the missions of several maps into one, side by side and unaligned (each "
               "keeps its base frame). Ids are unique across sessions; a collision is an error.",
               "longmap join"};
  std::vector<std::string> paths;
  std::string out;
  bool json = false;
  app.add_option("maps", paths, "input map files")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  map::Map joined;
  for (const std::string& path : paths) {
    core::Expected<map::Map> map = LoadMapWithProgress(path);
    if (!map.ok()) return Fail("join", map.status().ToString());
    const core::Status status = join::JoinMaps(std::move(map).value(), &joined);
    if (!status.ok()) return Fail("join", path + ": " + status.ToString());
  }
  if (const core::Status saved = SaveMapWithProgress(joined, out); !saved.ok()) return Fail("join", saved.ToString());
  std::printf("%zu maps -> %s: %zu missions, %zu vertices, %zu landmarks\n", paths.size(), out.c_str(),
              joined.num_missions(), joined.num_vertices(), joined.num_landmarks());
  if (json) {
    nlohmann::json summary = StatisticsJson(map::ComputeStatistics(joined));
    summary["command"] = "join";
    summary["maps"] = paths;
    summary["output"] = out;
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli

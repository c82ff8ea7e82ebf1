// longmap check MAP: the full consistency check (shared/map/consistency.h); exit 1 and the first
// inconsistency on a broken map.

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "shared/map/consistency.h"

namespace longmap::cli {

int RunCheck(int argc, char** argv) {
  CLI::App app{"Checks a map: links in both directions, no dangling ids, finite numbers, edges "
               "between consecutive vertices. Exit 0 if consistent, 1 with the first problem.",
               "longmap check"};
  std::string path;
  bool json = false;
  app.add_option("map", path, "map file")->required();
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  nlohmann::json summary = {{"command", "check"}, {"map", path}};
  core::Status status;
  const core::Expected<map::Map> map = LoadMapWithProgress(path);
  status = map.ok() ? map::CheckConsistency(*map) : map.status();
  if (!status.ok() && map.ok()) status = status.WithContext(path);
  summary["consistent"] = status.ok();
  if (!status.ok()) {
    summary["error"] = status.ToString();
    if (json) PrintJsonLine(summary);
    return Fail("check", status.ToString());
  }
  std::printf("%s: consistent (%zu vertices, %zu landmarks, %zu observations, %zu edges)\n", path.c_str(),
              map->num_vertices(), map->num_landmarks(), map->num_observations(), map->num_edges());
  if (json) PrintJsonLine(summary);
  return 0;
}

}  // namespace longmap::cli

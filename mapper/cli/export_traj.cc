// longmap export-traj MAP -o FILE: a mission's vertex poses as a TUM or EuRoC trajectory.

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "shared/io/trajectory.h"

namespace longmap::cli {
namespace {

// A mission by its 32-digit hex id or its name.
core::Expected<map::MissionId> FindMission(const map::Map& map, const std::string& key) {
  for (const map::MissionId& id : map.mission_ids()) {
    if (id.Hex() == key || map.mission(id).name == key) return id;
  }
  std::string known;
  for (const map::MissionId& id : map.mission_ids()) known += " " + id.Hex() + " (" + map.mission(id).name + ")";
  return core::NotFound("no mission '" + key + "'; the map has:" + known);
}

}  // namespace

int RunExportTraj(int argc, char** argv) {
  CLI::App app{"Writes the vertex poses T_G_I of one mission (G: the map's global frame, through the "
               "mission's T_G_M, known or not) as a trajectory file. With --ground-truth, writes "
               "the dataset ground truth T_W_I carried by the vertices instead. EuRoC files also "
               "carry velocity (in G) and biases.",
               "longmap export-traj"};
  std::string path, out, format_name = "tum", mission_key;
  bool json = false;
  bool ground_truth = false;
  app.add_option("map", path, "map file")->required();
  app.add_option("-o,--output", out, "trajectory file to write")->required();
  app.add_option("--format", format_name, "tum|euroc")->check(CLI::IsMember({"tum", "euroc"}))->capture_default_str();
  app.add_option("--mission", mission_key, "mission id (32 hex digits) or name; needed if the map has several");
  app.add_flag("--ground-truth", ground_truth, "export the vertices' ground-truth poses");
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  const core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("export-traj", map.status().ToString());
  map::MissionId mission;
  if (!mission_key.empty()) {
    const auto found = FindMission(*map, mission_key);
    if (!found.ok()) return Fail("export-traj", path + ": " + found.status().ToString());
    mission = *found;
  } else if (map->num_missions() == 1) {
    mission = map->mission_ids()[0];
  } else {
    return Fail("export-traj", path + ": the map has " + std::to_string(map->num_missions()) +
                                   " missions; choose one with --mission");
  }
  const io::TrajectoryFormat format = io::TrajectoryFormatFromName(format_name).value();  // checked by CLI11
  io::Trajectory trajectory;
  trajectory.source_format = format;
  const map::Mission& m = map->mission(mission);
  for (const map::VertexId& id : map->MissionVertices(mission)) {
    const map::Vertex& v = map->vertex(id);
    io::StampedPose pose;
    pose.t_ns = v.t_ns;
    if (ground_truth) {
      if (!v.T_W_I_ground_truth) {
        return Fail("export-traj", path + ": vertex " + id.Hex() + " has no ground-truth pose");
      }
      pose.T_W_B = *v.T_W_I_ground_truth;
    } else {
      pose.T_W_B = m.T_G_M * v.T_M_I;
      pose.v_W = m.T_G_M.q() * v.v_M;
      pose.gyro_bias = v.gyro_bias;
      pose.accel_bias = v.accel_bias;
    }
    trajectory.poses.push_back(pose);
  }
  if (const core::Status written = io::WriteTrajectory(out, trajectory, format); !written.ok()) {
    return Fail("export-traj", written.ToString());
  }
  std::printf("%s: mission %s '%s': %zu poses -> %s (%s)\n", path.c_str(), mission.Hex().c_str(), m.name.c_str(),
              trajectory.poses.size(), out.c_str(), format_name.c_str());
  if (json) {
    PrintJsonLine({{"command", "export-traj"},
                   {"map", path},
                   {"output", out},
                   {"format", format_name},
                   {"mission", mission.Hex()},
                   {"ground_truth", ground_truth},
                   {"poses", trajectory.poses.size()}});
  }
  return 0;
}

}  // namespace longmap::cli

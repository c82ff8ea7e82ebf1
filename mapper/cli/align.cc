// longmap align MAP -o OUT: rigid alignment of missions (mapper/alignment/mission_alignment.h).

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/alignment/mission_alignment.h"
#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "shared/core/progress.h"

namespace longmap::cli {
namespace {

nlohmann::json PoseJson(const core::SE3& T) {
  const Eigen::Quaterniond& q = T.q();
  return {{"t", {T.t().x(), T.t().y(), T.t().z()}}, {"q_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace

int RunAlign(int argc, char** argv) {
  CLI::App app{"Anchors every mission whose base frame is unknown to the known ones (the first "
               "mission if none is): each vertex frame of the mission is localized against a "
               "known mission's good landmarks, each success is an estimate of T_G_M, and a RANSAC "
               "over them (yaw + translation unless --six-dof) followed by least squares on the "
               "inliers gives T_G_M. Breadth first, so a mission overlapping only one other still "
               "anchors; missions that overlap nothing stay unknown and are listed.",
               "longmap align"};
  std::string path, out, projection_file;
  bool json = false;
  bool six_dof = false;
  alignment::MissionAlignmentOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--projection", projection_file,
                 "descriptor projection file (train-projection); default: learned from the map's tracks");
  app.add_option("--vertex-stride", options.vertex_stride, "query every n-th vertex")->capture_default_str();
  app.add_option("--ransac-iterations", options.ransac.max_iterations, "RANSAC hypotheses at most")
      ->capture_default_str();
  app.add_option("--max-translation-m", options.ransac.max_translation_m, "RANSAC inlier gate, m")
      ->capture_default_str();
  app.add_option("--max-rotation-deg", options.ransac.max_rotation_deg, "RANSAC inlier gate, deg")
      ->capture_default_str();
  app.add_option("--min-inlier-ratio", options.ransac.min_inlier_ratio, "fraction of localized frames")
      ->capture_default_str();
  app.add_flag("--six-dof", six_dof, "estimate roll and pitch too (missions not gravity aligned)");
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  options.ransac.yaw_only = !six_dof;
  if (const core::Status valid = options.Validate(); !valid.ok()) return Fail("align", valid.ToString());
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("align", map.status().ToString());
  auto projection = loop_closure::LoadOrTrainProjection(*map, projection_file);
  if (!projection.ok()) return Fail("align", projection.status().ToString());

  core::ProgressOptions progress_options;
  progress_options.label = "frames localized";
  core::ProgressReporter progress(progress_options);
  auto report = alignment::AlignMissions(&*map, options, &*projection, &progress);
  progress.Finish();
  if (!report.ok()) return Fail("align", path + ": " + report.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(*map, out); !saved.ok()) return Fail("align", saved.ToString());

  std::printf("%s -> %s: %zu missions aligned, %zu known before, %zu unaligned\n", path.c_str(), out.c_str(),
              report->aligned.size(), report->known_before.size(), report->unaligned.size());
  for (const map::MissionId& id : report->unaligned) std::printf("  unaligned: %s\n", id.Hex().c_str());
  if (json) {
    nlohmann::json pairs = nlohmann::json::array();
    for (const alignment::PairAlignment& p : report->pairs) {
      pairs.push_back({{"database_mission", p.database_mission.Hex()},
                       {"query_mission", p.query_mission.Hex()},
                       {"queried_frames", p.queried_frames},
                       {"localized_frames", p.localized_frames},
                       {"no_matches", p.no_matches},
                       {"covisibility_rejected", p.covisibility_rejected},
                       {"pose_rejected", p.pose_rejected},
                       {"ransac_inliers", p.ransac_inliers},
                       {"inlier_ratio", p.inlier_ratio},
                       {"accepted", p.accepted},
                       {"T_G_M", PoseJson(p.T_G_M)}});
    }
    auto hexes = [](const std::vector<map::MissionId>& ids) {
      nlohmann::json a = nlohmann::json::array();
      for (const map::MissionId& id : ids) a.push_back(id.Hex());
      return a;
    };
    PrintJsonLine({{"command", "align"},
                   {"map", path},
                   {"output", out},
                   {"missions", map->num_missions()},
                   {"aligned", hexes(report->aligned)},
                   {"known_before", hexes(report->known_before)},
                   {"unaligned", hexes(report->unaligned)},
                   {"pairs", pairs}});
  }
  return 0;
}

}  // namespace longmap::cli

// longmap sim city|render: simulated datasets (shared/sim).
//   city:   a multi-session walk through a procedural city, DIR/session_00 ... as ASL folders.
//   render: images rendered along a given trajectory, in a world built around it.

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "shared/sim/city_dataset.h"
#include "shared/sim/render_dataset.h"

namespace longmap::cli {
namespace {

nlohmann::json SessionJson(const std::string& path, const sim::SessionSummary& s) {
  return {{"path", path},
          {"frames", s.frames},
          {"images", s.images},
          {"imu_samples", s.imu_samples},
          {"distance_m", s.distance_m},
          {"seconds", s.seconds},
          {"render_ms_per_image", s.render_ms_per_image}};
}

int RunCity(const sim::CityDatasetOptions& options, const std::string& out, bool json) {
  const core::Expected<sim::CityDatasetSummary> summary = sim::GenerateCityDataset(out, options);
  if (!summary.ok()) return Fail("sim city", summary.status().ToString());
  nlohmann::json sessions = nlohmann::json::array();
  for (const sim::CitySessionSummary& s : summary->sessions) {
    nlohmann::json j = SessionJson(s.path, s.session);
    j["appearance_change"] = s.appearance_change;
    j["route_nodes"] = s.route_nodes;
    sessions.push_back(j);
    std::printf(
        "%s: %lld frames x %lld cameras, %lld IMU samples, %.1f m, change %.2f, %.1f s "
        "(%.1f ms/image)\n",
        s.path.c_str(), static_cast<long long>(s.session.frames),
        static_cast<long long>(s.session.frames > 0 ? s.session.images / s.session.frames : 0),
        static_cast<long long>(s.session.imu_samples), s.session.distance_m, s.appearance_change,
        s.session.seconds, s.session.render_ms_per_image);
  }
  std::printf("%zu sessions in %.1f s (city %.1f s)\n", summary->sessions.size(), summary->seconds,
              summary->city_seconds);
  if (json) {
    PrintJsonLine({{"command", "sim city"},
                   {"out", out},
                   {"seed", options.seed},
                   {"sessions", sessions},
                   {"city_seconds", summary->city_seconds},
                   {"seconds", summary->seconds}});
  }
  return 0;
}

}  // namespace

int RunSim(int argc, char** argv) {
  CLI::App app{
      "Simulated datasets: a multi-session city walk, or images rendered along a given "
      "trajectory. Output folders are ASL / EuRoC datasets (mav0/cam0, cam1, imu0, "
      "state_groundtruth_estimate0). Same arguments, byte-identical output.",
      "longmap sim"};
  app.require_subcommand(1);
  bool json = false;

  sim::CityDatasetOptions city;
  std::string city_out;
  std::string route = "own";
  bool mono = false;
  bool stereo = false;
  CLI::App* city_cmd = app.add_subcommand("city", "a procedural city walked in N sessions");
  city_cmd->add_option("--out", city_out, "output folder (gets session_00 ... )")->required();
  city_cmd->add_option("--sessions", city.sessions, "number of sessions")->capture_default_str();
  city_cmd->add_option("--seed", city.seed, "seed of the city, routes and noise")
      ->capture_default_str();
  city_cmd->add_option("--duration-s", city.duration_s, "length of each session (s)")
      ->capture_default_str();
  city_cmd->add_flag("--stereo", stereo, "cam0 and cam1 (default)");
  city_cmd->add_flag("--mono", mono, "cam0 only");
  city_cmd
      ->add_option("--appearance-change", city.appearance_change,
                   "change of the last session in [0, 1]; session k gets A*k/(N-1)")
      ->capture_default_str();
  city_cmd
      ->add_option("--route", route,
                   "own: each session its own route from a common depot street, shared: one route")
      ->capture_default_str();
  city_cmd->add_option("--threads", city.render.num_threads, "render threads")
      ->capture_default_str();
  city_cmd->add_flag("--json", json, "print one JSON object as the last line of stdout");

  sim::RenderDatasetOptions render;
  std::string render_out;
  CLI::App* render_cmd = app.add_subcommand(
      "render", "images along a given trajectory, in a textured room built around it");
  render_cmd
      ->add_option("--groundtruth", render.groundtruth_path,
                   "trajectory of the body: EuRoC ground-truth csv or TUM")
      ->required();
  render_cmd->add_option("--out", render_out, "output ASL folder")->required();
  render_cmd->add_option("--calib", render.calib_path,
                         "rig calibration (EuRoC sensor.yaml, Kalibr, maplab, or the sim form of "
                         "config/sensors/sim.yaml); default: the sim rig");
  render_cmd->add_option("--imu", render.imu_path,
                         "imu0/data.csv to copy instead of synthesizing the IMU");
  render_cmd->add_option("--seed", render.seed, "seed of the room and noise")
      ->capture_default_str();
  render_cmd->add_option("--appearance-change", render.appearance_change, "in [0, 1]")
      ->capture_default_str();
  render_cmd->add_option("--threads", render.render.num_threads, "render threads")
      ->capture_default_str();
  render_cmd->add_flag("--json", json, "print one JSON object as the last line of stdout");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (city_cmd->parsed()) {
    if (mono && stereo) return Fail("sim city", "--mono and --stereo exclude each other");
    city.stereo = !mono;
    const core::Expected<sim::RouteMode> mode = sim::RouteModeFromName(route);
    if (!mode.ok()) return Fail("sim city", "--route: " + mode.status().message());
    city.route = *mode;
    city.city.num_threads = city.render.num_threads;
    return RunCity(city, city_out, json);
  }

  const core::Expected<sim::RenderDatasetSummary> summary =
      sim::GenerateRenderedDataset(render_out, render);
  if (!summary.ok()) return Fail("sim render", summary.status().ToString());
  std::printf("%s: %lld frames, %lld IMU samples (%s), %.1f m, %.1f s (%.1f ms/image)\n",
              render_out.c_str(), static_cast<long long>(summary->session.frames),
              static_cast<long long>(summary->session.imu_samples),
              summary->imu_copied ? "copied" : "synthesized", summary->session.distance_m,
              summary->session.seconds, summary->session.render_ms_per_image);
  if (json) {
    nlohmann::json j = SessionJson(render_out, summary->session);
    j["command"] = "sim render";
    j["imu_copied"] = summary->imu_copied;
    j["room_size_m"] = {summary->room_size_m.x(), summary->room_size_m.y(),
                        summary->room_size_m.z()};
    PrintJsonLine(j);
  }
  return 0;
}

}  // namespace longmap::cli

// longmap ingest DATASET -o MAP: VIO over an ASL recording into a single-session map
// (mapper/ingest/ingest.h).

#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/map_io.h"
#include "mapper/ingest/ingest.h"
#include "shared/core/progress.h"
#include "shared/core/resource_usage.h"
#include "shared/io/calibration.h"
#include "shared/io/trajectory.h"

namespace longmap::cli {
namespace {

io::Trajectory VertexTrajectory(const ingest::IngestResult& r) {
  io::Trajectory trajectory;
  trajectory.source_format = io::TrajectoryFormat::kTum;
  for (const map::VertexId& id : r.map.MissionVertices(r.mission_id)) {
    const map::Vertex& v = r.map.vertex(id);
    io::StampedPose pose;
    pose.t_ns = v.t_ns;
    pose.T_W_B = v.T_M_I;
    trajectory.poses.push_back(pose);
  }
  return trajectory;
}

nlohmann::json SummaryJson(const std::string& dataset, const std::string& out,
                           const ingest::IngestResult& r) {
  const ingest::IngestTimings& t = r.timings;
  nlohmann::json j = {{"command", "ingest"},
                      {"dataset", dataset},
                      {"output", out},
                      {"mission", r.mission_id.Hex()},
                      {"cameras", r.map.mission(r.mission_id).rig.cameras.size()},
                      {"frames", r.frames},
                      {"vertices", r.map.num_vertices()},
                      {"frames_lost", r.frames_lost},
                      {"frames_without_state", r.frames_no_state},
                      {"unpaired_frames", r.unpaired_frames},
                      {"resets", r.num_resets},
                      {"segments", r.segment_starts.size()},
                      {"landmarks", r.map.num_landmarks()},
                      {"good_landmarks", r.landmarks.good},
                      {"bad_landmarks", r.landmarks.bad},
                      {"tracks", r.landmarks.tracks},
                      {"observations", r.map.num_observations()},
                      {"observations_dropped", r.landmarks.observations_dropped},
                      {"mean_reprojection_error_px", r.landmarks.mean_reprojection_error_px},
                      {"imu_edges", r.map.num_edges()},
                      {"distance_m", r.distance_m},
                      {"ms_per_frame_p50", core::Percentile(t.frame_ms, 0.5)},
                      {"ms_per_frame_p99", core::Percentile(t.frame_ms, 0.99)},
                      {"cpu_ms_per_frame_p50", core::Percentile(t.frame_cpu_ms, 0.5)},
                      {"cpu_ms_per_frame_p99", core::Percentile(t.frame_cpu_ms, 0.99)},
                      {"frontend_ms_p50", core::Percentile(t.frontend_ms, 0.5)},
                      {"vio_ms_p50", core::Percentile(t.vio_ms, 0.5)},
                      {"vio_ms_p99", core::Percentile(t.vio_ms, 0.99)},
                      {"decode_ms_p50", core::Percentile(t.decode_ms, 0.5)},
                      {"descriptors_ms_p50", core::Percentile(t.descriptors_ms, 0.5)}};
  if (r.accuracy) {
    j["ate_rmse_m"] = r.accuracy->ate_rmse_m;
    j["ate_max_m"] = r.accuracy->ate_max_m;
    j["ate_percent"] = r.accuracy->ate_percent;
    j["ate_alignment"] = eval::AlignmentMethodName(r.accuracy->alignment);
    j["ate_scale"] = r.accuracy->scale;
    j["ground_truth_distance_m"] = r.accuracy->ground_truth_distance_m;
  }
  return j;
}

}  // namespace

int RunIngest(int argc, char** argv) {
  CLI::App app{"Runs the visual-inertial odometry over an ASL / EuRoC dataset and writes a "
               "single-session map: one vertex per frame with a VIO state, IMU edges with the raw "
               "samples, landmarks triangulated from the feature tracks with their BRISK "
               "descriptors, and the dataset's ground truth on the vertices when it has one.",
               "longmap ingest"};
  std::string dataset_path, out, calib, config, traj;
  bool mono = false;
  bool one_core = false;
  bool json = false;
  app.add_option("dataset", dataset_path, "ASL dataset folder (holding mav0/, or mav0/ itself)")
      ->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--calib", calib,
                 "rig calibration (EuRoC, Kalibr or maplab); default: the dataset's sensor.yaml");
  app.add_option("--config", config, "ingest options yaml (see config/mapper/ingest.yaml)");
  app.add_option("--traj", traj, "also write the vertex trajectory T_M_I as TUM to this file");
  app.add_flag("--one-core", one_core,
               "OpenCV single-threaded, for per-core timings (the speed targets are per core)");
  app.add_flag("--mono", mono, "camera 0 only (mono VIO), even on a stereo dataset");
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  ingest::IngestOptions options;
  if (!config.empty()) {
    core::Expected<ingest::IngestOptions> loaded = ingest::LoadIngestOptions(config);
    if (!loaded.ok()) return Fail("ingest", loaded.status().ToString());
    options = *loaded;
  }
  if (mono) options.vio.use_stereo = false;
  if (one_core) cv::setNumThreads(1);
  core::Expected<io::AslDataset> dataset = io::AslDataset::Open(dataset_path);
  if (!dataset.ok()) return Fail("ingest", dataset.status().ToString());
  sensors::Rig rig = dataset->rig();
  if (!calib.empty()) {
    core::Expected<sensors::Rig> read = io::ReadRigCalibration(calib);
    if (!read.ok()) return Fail("ingest", read.status().ToString());
    rig = *read;
  }

  core::ProgressOptions progress_options;
  progress_options.label = "frames";
  progress_options.total = static_cast<int64_t>(dataset->frames(0).size());
  core::ProgressReporter progress(progress_options);
  const std::string name = std::filesystem::path(dataset_path).lexically_normal().filename().string();
  core::Expected<ingest::IngestResult> result =
      ingest::IngestDataset(*dataset, rig, options, name, &progress);
  progress.Finish();
  if (!result.ok()) return Fail("ingest", result.status().ToString());

  if (const core::Status saved = SaveMapWithProgress(result->map, out); !saved.ok()) {
    return Fail("ingest", saved.ToString());
  }
  if (!traj.empty()) {
    const core::Status written =
        io::WriteTrajectory(traj, VertexTrajectory(*result), io::TrajectoryFormat::kTum);
    if (!written.ok()) return Fail("ingest", written.ToString());
  }
  const nlohmann::json summary = SummaryJson(dataset_path, out, *result);
  std::printf("%s -> %s: %lld frames, %zu vertices (%zu segments), %zu landmarks, %zu "
              "observations, %.1f m, %.2f / %.2f ms per frame (p50 / p99)",
              dataset_path.c_str(), out.c_str(), static_cast<long long>(result->frames),
              result->map.num_vertices(), result->segment_starts.size(),
              result->map.num_landmarks(), result->map.num_observations(), result->distance_m,
              summary["ms_per_frame_p50"].get<double>(), summary["ms_per_frame_p99"].get<double>());
  if (result->accuracy) {
    std::printf(", ATE %.3f m (%.2f%% of %.1f m, %s)", result->accuracy->ate_rmse_m,
                result->accuracy->ate_percent, result->accuracy->ground_truth_distance_m,
                eval::AlignmentMethodName(result->accuracy->alignment));
  }
  std::printf("\n");
  if (json) PrintJsonLine(summary);
  return 0;
}

}  // namespace longmap::cli

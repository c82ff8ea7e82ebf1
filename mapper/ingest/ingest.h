#pragma once

// `longmap ingest`: an ASL recording -> a single-session map (maplab's ROVIOLI in VIO mode).
//
// Per frame (cam0 timestamps; with stereo, the frames cam1 has at the same time):
//   1. decode the images, feed the IMU samples up to the frame to the VIO engine (vio::Odometry,
//      the daemon's engine, configured by the `vio:` options);
//   2. the engine's front end tracks (KLT in cam0 seeded by the gyro, stereo matches in cam1) and
//      its estimator gives the state at the frame;
//   3. a frame with a state becomes a vertex: pose, velocity, biases from the VIO, every camera's
//      tracked keypoints with their BRISK descriptor (a keypoint BRISK cannot describe, within
//      its pattern radius of the border, is left out) and track id, and the dataset's ground
//      truth T_W_I interpolated at the frame time when the dataset has it;
//   4. an IMU edge joins it to the previous vertex, holding every raw sample in [t_prev, t].
// After the last frame every track becomes a landmark (ingest_landmarks.h): triangulated from
// all its observations at the VIO poses, observations that do not fit dropped, maplab's quality
// rules applied (landmarks stay, marked good or bad).
//
// Failure and reinitialization: frames on which the VIO has no state (initializing, lost) get
// no vertex. The VIO reinitializes from the last good position and yaw, so every vertex lives in
// the one mission frame M, but the poses on the two sides of a gap were not estimated together:
// a *segment* is a run of vertices between gaps, and IngestResult::segment_starts lists the
// first vertex of each. What the map holds then:
//   - vertices of all segments in one mission, in time order;
//   - the IMU edge across a gap exists and holds all raw samples of the gap (they were measured;
//     a batch optimizer can use them to re-join the segments), but the VIO's estimates on the
//     two sides do not satisfy it;
//   - a landmark never spans segments: a track that lives through a reset becomes one landmark
//     per segment (triangulating across the seam would mix two estimates).
//
// The map is built in memory; saving it (atomically) is the caller's (map::SaveMap).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mapper/ingest/ingest_landmarks.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/core/yaml_options.h"
#include "shared/eval/alignment.h"
#include "shared/features/brisk_describer.h"
#include "shared/io/asl_dataset.h"
#include "shared/map/map.h"
#include "shared/sensors/rig.h"
#include "shared/vio/odometry.h"

namespace longmap::ingest {

struct IngestOptions {
  // The VIO engine, read from `vio:` by the reader the daemon uses (vio::ReadOdometryOptions);
  // mono is vio.use_stereo = false. The one default that differs from the engine's: the map
  // keeps no per-frame state covariance, so estimator.compute_covariance starts off here (it
  // costs ~11 ms per keyframe; the daemon needs it for rt/longmap/odom), and
  // `vio: {estimator: {compute_covariance: true}}` turns it on.
  vio::OdometryOptions vio = [] {
    vio::OdometryOptions o;
    o.estimator.compute_covariance = false;
    return o;
  }();
  features::BriskDescriberOptions brisk;
  TrackLandmarkOptions landmarks;
  double max_ground_truth_gap_s = 0.05;  // ground truth is interpolated between two poses at
                                         // most this far apart, else the vertex gets none (s)
  uint64_t id_seed = 0;  // seed of the map's ids; 0: from entropy (real sessions must never
                         // share ids), fixed in tests for reproducible maps

  core::Status Validate() const;
};

// Reads the keys of config/mapper/ingest.yaml (every key optional, defaults as above; an unknown
// key is an error naming the file, line and key).
core::Status ReadIngestOptions(core::YamlOptionsReader* reader, IngestOptions* options);
core::Expected<IngestOptions> LoadIngestOptions(const std::string& path);

// Per-frame wall times (ms) of the stages, one entry per processed frame, and the CPU time of
// this thread for frontend + vio (vio::OdometryTiming says why both).
struct IngestTimings {
  std::vector<double> decode_ms;       // PNG decoding of all cameras
  std::vector<double> frontend_ms;     // tracking + stereo matching
  std::vector<double> vio_ms;          // the engine's estimator
  std::vector<double> frame_ms;        // frontend + vio: the VIO's cost per frame
  std::vector<double> frame_cpu_ms;    // the same as CPU time of the calling thread
  std::vector<double> descriptors_ms;  // BRISK of the vertex's keypoints (map building only)
};

// Against the vertices' ground truth, aligned by `alignment` (SE3 for stereo, Sim3 for mono).
struct TrajectoryAccuracy {
  eval::AlignmentMethod alignment = eval::AlignmentMethod::kSe3;
  int64_t num_poses = 0;  // vertices with ground truth
  double ate_rmse_m = 0.0;
  double ate_max_m = 0.0;
  double ground_truth_distance_m = 0.0;  // path length of the ground truth at those vertices
  double ate_percent = 0.0;              // 100 * ate_rmse_m / ground_truth_distance_m
  double scale = 1.0;                    // of the Sim3 alignment
};

struct IngestResult {
  map::Map map;
  map::MissionId mission_id;
  int64_t frames = 0;          // frames processed
  int64_t frames_lost = 0;     // frames the VIO reported kLost
  int64_t frames_no_state = 0; // frames without a vertex (initializing or lost)
  int64_t unpaired_frames = 0; // stereo: cam0 / cam1 frames without a partner, skipped
  int num_resets = 0;
  std::vector<map::VertexId> segment_starts;
  TrackLandmarkStats landmarks;
  double distance_m = 0.0;  // path length of the estimated vertex positions
  std::optional<TrajectoryAccuracy> accuracy;  // when the dataset has ground truth
  IngestTimings timings;
};

// Runs the VIO engine over the dataset with `rig` (the dataset's own, or one read with --calib)
// and builds the map. `mission_name` is stored on the mission. `progress` counts frames.
// Errors: invalid options or rig, a rig that does not fit the dataset (camera count, image size),
// unreadable images, no frame with a state.
core::Expected<IngestResult> IngestDataset(const io::AslDataset& dataset, const sensors::Rig& rig,
                                           const IngestOptions& options,
                                           const std::string& mission_name = "",
                                           core::ProgressReporter* progress = nullptr);

// ATE of a mission's vertices against their T_W_I_ground_truth (evaluation only). Fails with
// fewer than 3 vertices with ground truth.
core::Expected<TrajectoryAccuracy> EvaluateMissionAccuracy(const map::Map& map,
                                                           const map::MissionId& mission_id,
                                                           eval::AlignmentMethod alignment);

}  // namespace longmap::ingest

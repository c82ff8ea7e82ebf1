#pragma once

// The `--report FILE.json` of longmapd, written on exit (SIGTERM or end of replay), atomically.
// Keys (issue #8):
//   frames_in          synchronized frames the sensor thread published
//   frames_processed   frames VIO finished
//   frames_dropped     frames lost between sensor and VIO (queue overflow; sequence gaps)
//   poses_published    DDS poses written
//   localized_fraction poses published while localized, over all poses after the first
//                      localization (0 when never localized)
//   latency_ms         frame publication -> DDS pose publication {count p50 p90 p99 max mean}
//   stages             the same per stage: driver_to_vio (queueing), vio (tracking + estimator),
//                      output (odometry -> DDS write), localization_query (BRISK + query)
//   pose_record        with --record-poses: the two pose files and what went into them
//                      {path, odom_path, map_poses, odom_poses, dropped, unmapped, error}; null
//                      without
//   ready_s            process start -> READY=1 (map loaded, pipeline up, sensors streaming)
//   map_load_s         loading and validating the localization map at start
//   peak_rss_mb        the process's peak resident memory (the mapped map's resident pages count)
//   vio                tracking frames, resets, and the landmarks with a factor per tracking frame
//                      (mean, max: what the `vio:` landmark budget bounds)
//   ...                plus counters of every queue, the fusion, VIO and the replay (replay.loops:
//                      loops of a looped replay begun).
//
// No accuracy. The daemon keeps no poses and no ground truth (DESIGN.md, Engines): a run is
// scored after the fact from its recorded poses, against the dataset's ground truth, e.g.
//   longmapd ... --replay DATASET --map MAP.loc --record-poses run.csv
//   GT=DATASET/mav0/state_groundtruth_estimate0/data.csv
//   longmap eval-traj --gt $GT --est run.csv --locmap MAP.loc   # map frame, through the map's
//                                                               # ground-truth alignment
//   longmap eval-traj --gt $GT --est run.odom.csv               # VIO poses, SE(3)-aligned
// (what the report's "ate" and "ate_odom" of earlier versions gave).

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/latency_stats.h"
#include "daemon/t_g_m_fusion.h"
#include "shared/core/status.h"

namespace longmap::daemon {

struct PoseRecordSummary {
  std::string path;       // map-frame poses
  std::string odom_path;  // VIO poses
  uint64_t map_poses = 0;
  uint64_t odom_poses = 0;
  uint64_t dropped = 0;   // the recorder's ring was full: not written
  uint64_t unmapped = 0;  // no source time for the stamp: not written
  std::string error;      // why the files were not written, "" when they were
};

struct DaemonReport {
  uint64_t frames_in = 0;
  uint64_t frames_processed = 0;
  uint64_t frames_dropped = 0;
  uint64_t imu_batches_dropped = 0;
  uint64_t odometry_dropped = 0;   // at the output thread
  uint64_t keyframes_skipped = 0;  // query candidates replaced by newer ones (by design)
  uint64_t localization_results_dropped = 0;
  uint64_t sync_unmatched_frames = 0;  // camera frames without a stereo partner
  uint64_t poses_published = 0;
  uint64_t poses_localized = 0;  // published while localized
  uint64_t poses_after_first_localization = 0;
  uint64_t vio_tracking_frames = 0;
  double vio_mean_tracked_landmarks = 0.0;  // landmarks with a factor per tracking frame
  int vio_max_tracked_landmarks = 0;
  uint64_t vio_resets = 0;
  uint64_t localization_queries = 0;
  uint64_t localization_successes = 0;  // the localizer found a pose
  uint64_t map_reloads = 0;
  uint64_t map_reloads_rejected = 0;
  FusionCounters fusion;
  LatencySummary latency;  // end to end
  LatencySummary driver_to_vio;
  LatencySummary vio;
  LatencySummary output;
  LatencySummary localization_query;
  std::optional<PoseRecordSummary> pose_record;
  double duration_s = 0.0;
  double replay_rate = 0.0;  // negative for a live source
  uint64_t replay_late_items = 0;
  double replay_max_lateness_ms = 0.0;
  int replay_loops = 0;     // loops begun (0 for a live source)
  std::string exit_reason;  // "end_of_replay", "sigterm", "error: ..."
  double ready_s = 0.0;     // 0 when never ready
  double map_load_s = 0.0;  // 0 without a map
  double peak_rss_mb = 0.0;

  double localized_fraction() const {
    return poses_after_first_localization == 0
               ? 0.0
               : static_cast<double>(poses_localized) /
                     static_cast<double>(poses_after_first_localization);
  }
};

nlohmann::json ToJson(const DaemonReport& report);
core::Status WriteReport(const std::string& path, const DaemonReport& report);

}  // namespace longmap::daemon

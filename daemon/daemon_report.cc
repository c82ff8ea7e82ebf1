#include "daemon/daemon_report.h"

#include "shared/core/atomic_file.h"

namespace longmap::daemon {
namespace {

nlohmann::json PoseRecordJson(const std::optional<PoseRecordSummary>& record) {
  if (!record) return nullptr;
  return {{"path", record->path},           {"odom_path", record->odom_path},
          {"map_poses", record->map_poses}, {"odom_poses", record->odom_poses},
          {"dropped", record->dropped},     {"unmapped", record->unmapped},
          {"error", record->error}};
}

}  // namespace

nlohmann::json ToJson(const DaemonReport& r) {
  nlohmann::json j;
  j["frames_in"] = r.frames_in;
  j["frames_processed"] = r.frames_processed;
  j["frames_dropped"] = r.frames_dropped;
  j["poses_published"] = r.poses_published;
  j["localized_fraction"] = r.localized_fraction();
  j["latency_ms"] = ToJson(r.latency);
  j["stages"] = {{"driver_to_vio", ToJson(r.driver_to_vio)},
                 {"vio", ToJson(r.vio)},
                 {"output", ToJson(r.output)},
                 {"localization_query", ToJson(r.localization_query)}};
  j["pose_record"] = PoseRecordJson(r.pose_record);
  j["drops"] = {{"frames", r.frames_dropped},
                {"imu_batches", r.imu_batches_dropped},
                {"odometry", r.odometry_dropped},
                {"localization_results", r.localization_results_dropped},
                {"keyframes_skipped", r.keyframes_skipped},
                {"sync_unmatched_frames", r.sync_unmatched_frames}};
  j["poses_localized"] = r.poses_localized;
  j["poses_after_first_localization"] = r.poses_after_first_localization;
  j["vio"] = {{"tracking_frames", r.vio_tracking_frames},
              {"mean_tracked_landmarks", r.vio_mean_tracked_landmarks},
              {"max_tracked_landmarks", r.vio_max_tracked_landmarks},
              {"resets", r.vio_resets}};
  j["localization"] = {{"queries", r.localization_queries},
                       {"successes", r.localization_successes},
                       {"map_reloads", r.map_reloads},
                       {"map_reloads_rejected", r.map_reloads_rejected}};
  j["fusion"] = {{"results", r.fusion.results},
                 {"accepted", r.fusion.accepted},
                 {"bootstraps", r.fusion.bootstraps},
                 {"rejected_inliers", r.fusion.rejected_inliers},
                 {"rejected_tilt", r.fusion.rejected_tilt},
                 {"rejected_jump", r.fusion.rejected_jump},
                 {"rejected_gate", r.fusion.rejected_gate}};
  j["replay"] = {{"rate", r.replay_rate},
                 {"late_items", r.replay_late_items},
                 {"max_lateness_ms", r.replay_max_lateness_ms},
                 {"loops", r.replay_loops}};
  j["duration_s"] = r.duration_s;
  j["exit_reason"] = r.exit_reason;
  j["ready_s"] = r.ready_s;
  j["map_load_s"] = r.map_load_s;
  j["peak_rss_mb"] = r.peak_rss_mb;
  return j;
}

core::Status WriteReport(const std::string& path, const DaemonReport& report) {
  return core::WriteFileAtomically(path, ToJson(report).dump(2) + "\n")
      .WithContext("writing the report " + path);
}

}  // namespace longmap::daemon

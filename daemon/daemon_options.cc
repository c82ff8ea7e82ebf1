#include "daemon/daemon_options.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "daemon/topics.h"
#include "shared/core/atomic_file.h"
#include "shared/core/yaml_options.h"
#include "shared/loc/frame_localizer_options_io.h"
#include "shared/vio/odometry_options_io.h"

namespace longmap::daemon {
namespace {

// "key 'fusion.min_inliers' must be >= 1, got 0".
template <typename T>
core::Status Bad(const std::string& key, const std::string& rule, const T& value) {
  std::ostringstream out;
  out << "key '" << key << "' must be " << rule << ", got " << value;
  return core::InvalidArgument(out.str());
}

#define LONGMAP_REQUIRE(cond, key, rule, value) \
  do {                                          \
    if (!(cond)) return Bad(key, rule, value);  \
  } while (0)

void ReadThread(core::YamlOptionsReader& reader, ThreadOptions* options) {
  reader.Read("cpus", &options->cpus);
  reader.Read("priority", &options->priority);
}

std::string Resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || base_dir.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(base_dir) / path).lexically_normal().string();
}

}  // namespace

core::Status ThreadOptions::Validate(const std::string& name) const {
  for (int cpu : cpus) LONGMAP_REQUIRE(cpu >= 0 && cpu < 1024, name + ".cpus", "in [0, 1024)", cpu);
  LONGMAP_REQUIRE(priority >= 0 && priority <= 99, name + ".priority",
                  "in [0, 99] (0 = SCHED_OTHER)", priority);
  return core::Status::Ok();
}

core::Status QueueOptions::Validate() const {
  // iceoryx 2.0.3 subscriber queues hold at most 256 samples; frames are big shared-memory chunks
  // and the RouDi pool (config/roudi.toml) is sized for 16 waiting frames.
  LONGMAP_REQUIRE(frames >= 1 && frames <= 16, "queues.frames", "in [1, 16]", frames);
  LONGMAP_REQUIRE(imu_batches >= 1 && imu_batches <= 256, "queues.imu_batches", "in [1, 256]",
                  imu_batches);
  LONGMAP_REQUIRE(odometry >= 1 && odometry <= 256, "queues.odometry", "in [1, 256]", odometry);
  LONGMAP_REQUIRE(keyframes >= 1 && keyframes <= 16, "queues.keyframes", "in [1, 16]", keyframes);
  LONGMAP_REQUIRE(localization >= 1 && localization <= 256, "queues.localization", "in [1, 256]",
                  localization);
  LONGMAP_REQUIRE(imu_batch_size >= 1 && imu_batch_size <= kMaxImuPerBatch, "queues.imu_batch_size",
                  "in [1, " + std::to_string(kMaxImuPerBatch) + "]", imu_batch_size);
  return core::Status::Ok();
}

core::Status LocalizationOptions::Validate() const {
  LONGMAP_REQUIRE(std::isfinite(rate_hz) && rate_hz >= 0.0 && rate_hz <= 100.0,
                  "localization.rate_hz", "in [0, 100]", rate_hz);
  return core::Status::Ok();
}

core::Status FusionOptions::Validate() const {
  LONGMAP_REQUIRE(min_inliers >= 3, "fusion.min_inliers", ">= 3", min_inliers);
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  LONGMAP_REQUIRE(positive(max_tilt_deg), "fusion.max_tilt_deg", "> 0", max_tilt_deg);
  LONGMAP_REQUIRE(positive(max_translation_jump_m), "fusion.max_translation_jump_m", "> 0",
                  max_translation_jump_m);
  LONGMAP_REQUIRE(positive(max_rotation_jump_deg), "fusion.max_rotation_jump_deg", "> 0",
                  max_rotation_jump_deg);
  LONGMAP_REQUIRE(positive(gate_chi2), "fusion.gate_chi2", "> 0", gate_chi2);
  LONGMAP_REQUIRE(positive(min_position_sigma_m), "fusion.min_position_sigma_m", "> 0",
                  min_position_sigma_m);
  LONGMAP_REQUIRE(positive(min_rotation_sigma_deg), "fusion.min_rotation_sigma_deg", "> 0",
                  min_rotation_sigma_deg);
  LONGMAP_REQUIRE(
      std::isfinite(drift_position_sigma_m_per_sqrt_s) && drift_position_sigma_m_per_sqrt_s >= 0.0,
      "fusion.drift_position_sigma_m_per_sqrt_s", ">= 0", drift_position_sigma_m_per_sqrt_s);
  LONGMAP_REQUIRE(std::isfinite(drift_rotation_sigma_deg_per_sqrt_s) &&
                      drift_rotation_sigma_deg_per_sqrt_s >= 0.0,
                  "fusion.drift_rotation_sigma_deg_per_sqrt_s", ">= 0",
                  drift_rotation_sigma_deg_per_sqrt_s);
  LONGMAP_REQUIRE(bootstrap_results >= 1, "fusion.bootstrap_results", ">= 1", bootstrap_results);
  LONGMAP_REQUIRE(positive(bootstrap_agreement_m), "fusion.bootstrap_agreement_m", "> 0",
                  bootstrap_agreement_m);
  LONGMAP_REQUIRE(positive(bootstrap_agreement_deg), "fusion.bootstrap_agreement_deg", "> 0",
                  bootstrap_agreement_deg);
  LONGMAP_REQUIRE(max_consecutive_rejections >= 2, "fusion.max_consecutive_rejections", ">= 2",
                  max_consecutive_rejections);
  LONGMAP_REQUIRE(positive(localized_timeout_s), "fusion.localized_timeout_s", "> 0",
                  localized_timeout_s);
  return core::Status::Ok();
}

core::Status DaemonOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(threads.sensor.Validate("threads.sensor"));
  LONGMAP_RETURN_IF_ERROR(threads.vio.Validate("threads.vio"));
  LONGMAP_RETURN_IF_ERROR(threads.localization.Validate("threads.localization"));
  LONGMAP_RETURN_IF_ERROR(threads.output.Validate("threads.output"));
  LONGMAP_RETURN_IF_ERROR(queues.Validate());
  LONGMAP_RETURN_IF_ERROR(vio.Validate().WithContext("vio"));
  LONGMAP_RETURN_IF_ERROR(localization.Validate());
  LONGMAP_RETURN_IF_ERROR(localizer.Validate().WithContext("localizer"));
  LONGMAP_REQUIRE(localizer.camera_index == 0, "localizer.camera_index",
                  "0 (the VIO thread tracks camera 0)", localizer.camera_index);
  LONGMAP_REQUIRE(localizer.max_keypoints <= kMaxKeypoints, "localizer.max_keypoints",
                  "<= " + std::to_string(kMaxKeypoints) + " (KeyframeFeaturesMsg's capacity)",
                  localizer.max_keypoints);
  LONGMAP_RETURN_IF_ERROR(fusion.Validate());
  LONGMAP_REQUIRE(std::isfinite(replay_rate) && replay_rate >= 0.0, "replay_rate",
                  ">= 0 (0 = as fast as the pipeline takes it)", replay_rate);
  LONGMAP_REQUIRE(replay_loops >= 1, "replay_loops", ">= 1 (1 = play once)", replay_loops);
  LONGMAP_REQUIRE(replay_loops == 1 || !replay.empty(), "replay_loops",
                  "1 unless a replay dataset is given (a source config sets replay.loops)",
                  replay_loops);
  LONGMAP_REQUIRE(source.empty() != replay.empty(), "source",
                  "set (a sensor source config) unless a replay dataset is given",
                  "'" + source + "'");
  LONGMAP_REQUIRE(std::isfinite(roudi.wait_timeout_s) && roudi.wait_timeout_s >= 0.0,
                  "roudi.wait_timeout_s", ">= 0", roudi.wait_timeout_s);
  LONGMAP_REQUIRE(!roudi.socket_path.empty(), "roudi.socket_path", "a path", "''");
  LONGMAP_REQUIRE(!roudi.runtime_name.empty() && roudi.runtime_name.size() <= 90,
                  "roudi.runtime_name", "1..90 characters", "'" + roudi.runtime_name + "'");
  LONGMAP_REQUIRE(!topics.iceoryx_service.empty() && topics.iceoryx_service.size() <= 90,
                  "topics.iceoryx_service", "1..90 characters", "'" + topics.iceoryx_service + "'");
  for (const auto& [key, value] : {std::pair{"topics.pose", topics.pose},
                                   {"topics.odom", topics.odom},
                                   {"topics.status", topics.status}}) {
    LONGMAP_REQUIRE(!value.empty(), key, "a DDS topic name", "''");
  }
  LONGMAP_REQUIRE(dds.domain >= 0 && dds.domain <= 232, "dds.domain", "in [0, 232]", dds.domain);
  LONGMAP_REQUIRE(dds.history_depth >= 1 && dds.history_depth <= 1000, "dds.history_depth",
                  "in [1, 1000]", dds.history_depth);
  LONGMAP_REQUIRE(std::isfinite(dds.status_rate_hz) && dds.status_rate_hz > 0.0,
                  "dds.status_rate_hz", "> 0", dds.status_rate_hz);
  LONGMAP_REQUIRE(std::isfinite(watchdog.stall_timeout_s) && watchdog.stall_timeout_s > 0.0,
                  "watchdog.stall_timeout_s", "> 0", watchdog.stall_timeout_s);
  return core::Status::Ok();
}

core::Expected<DaemonOptions> ParseDaemonOptions(const std::string& yaml,
                                                 const std::string& source) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlString(yaml, source));
  DaemonOptions o;
  o.config_path = source;
  core::YamlOptionsReader r(root, source);
  r.Read("source", &o.source);
  r.Read("map", &o.map);
  r.Read("record_poses", &o.record_poses);
  r.Read("lock_memory", &o.lock_memory);
  r.Read("exit_at_end", &o.exit_at_end);
  {
    core::YamlOptionsReader& t = r.Child("threads");
    ReadThread(t.Child("sensor"), &o.threads.sensor);
    ReadThread(t.Child("vio"), &o.threads.vio);
    ReadThread(t.Child("localization"), &o.threads.localization);
    ReadThread(t.Child("output"), &o.threads.output);
  }
  {
    core::YamlOptionsReader& q = r.Child("queues");
    q.Read("frames", &o.queues.frames);
    q.Read("imu_batches", &o.queues.imu_batches);
    q.Read("odometry", &o.queues.odometry);
    q.Read("keyframes", &o.queues.keyframes);
    q.Read("localization", &o.queues.localization);
    q.Read("imu_batch_size", &o.queues.imu_batch_size);
  }
  LONGMAP_RETURN_IF_ERROR(vio::ReadOdometryOptions(&r.Child("vio"), &o.vio));
  r.Child("localization").Read("rate_hz", &o.localization.rate_hz);
  loc::ReadFrameLocalizerOptions(&r.Child("localizer"), &o.localizer);
  {
    core::YamlOptionsReader& f = r.Child("fusion");
    FusionOptions& x = o.fusion;
    f.Read("min_inliers", &x.min_inliers);
    f.Read("max_tilt_deg", &x.max_tilt_deg);
    f.Read("max_translation_jump_m", &x.max_translation_jump_m);
    f.Read("max_rotation_jump_deg", &x.max_rotation_jump_deg);
    f.Read("gate_chi2", &x.gate_chi2);
    f.Read("min_position_sigma_m", &x.min_position_sigma_m);
    f.Read("min_rotation_sigma_deg", &x.min_rotation_sigma_deg);
    f.Read("drift_position_sigma_m_per_sqrt_s", &x.drift_position_sigma_m_per_sqrt_s);
    f.Read("drift_rotation_sigma_deg_per_sqrt_s", &x.drift_rotation_sigma_deg_per_sqrt_s);
    f.Read("bootstrap_results", &x.bootstrap_results);
    f.Read("bootstrap_agreement_m", &x.bootstrap_agreement_m);
    f.Read("bootstrap_agreement_deg", &x.bootstrap_agreement_deg);
    f.Read("max_consecutive_rejections", &x.max_consecutive_rejections);
    f.Read("localized_timeout_s", &x.localized_timeout_s);
  }
  {
    core::YamlOptionsReader& x = r.Child("roudi");
    x.Read("socket_path", &o.roudi.socket_path);
    x.Read("wait_timeout_s", &o.roudi.wait_timeout_s);
    x.Read("runtime_name", &o.roudi.runtime_name);
  }
  {
    core::YamlOptionsReader& x = r.Child("topics");
    x.Read("iceoryx_service", &o.topics.iceoryx_service);
    x.Read("pose", &o.topics.pose);
    x.Read("odom", &o.topics.odom);
    x.Read("status", &o.topics.status);
    x.Read("map_frame", &o.topics.map_frame);
    x.Read("odom_frame", &o.topics.odom_frame);
    x.Read("body_frame", &o.topics.body_frame);
  }
  {
    core::YamlOptionsReader& x = r.Child("dds");
    x.Read("domain", &o.dds.domain);
    x.Read("history_depth", &o.dds.history_depth);
    x.Read("status_rate_hz", &o.dds.status_rate_hz);
  }
  r.Child("watchdog").Read("stall_timeout_s", &o.watchdog.stall_timeout_s);
  LONGMAP_RETURN_IF_ERROR(r.Finish());

  const std::string base_dir = std::filesystem::path(source).parent_path().string();
  o.source = Resolve(base_dir, o.source);
  o.map = Resolve(base_dir, o.map);
  o.record_poses = Resolve(base_dir, o.record_poses);
  return o;
}

core::Expected<DaemonOptions> LoadDaemonOptions(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const std::string text, core::ReadFileToString(path));
  return ParseDaemonOptions(text, path);
}

}  // namespace longmap::daemon

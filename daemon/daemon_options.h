#pragma once

// longmapd's configuration (config/daemon.yaml): one options struct per concern, each field with
// its default and unit, loaded strictly (core::YamlOptionsReader: an unknown or ill-typed key is
// an error naming file, line and key). The command line (--map, --replay, --rate, --loops,
// --record-poses) overrides the few fields it names, then Validate() checks the whole.

#include <cstdint>
#include <string>
#include <vector>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/loc/frame_localizer_options.h"
#include "shared/vio/odometry.h"

namespace longmap::daemon {

// Where one pipeline thread runs. Empty cpus: wherever the kernel likes. priority 0: SCHED_OTHER;
// 1..99: SCHED_FIFO at that priority (needs CAP_SYS_NICE or LimitRTPRIO; without it the thread
// logs once and runs on with normal scheduling).
struct ThreadOptions {
  std::vector<int> cpus;  // CPU ids (0-based) the thread is pinned to
  int priority = 0;       // SCHED_FIFO priority, 0 = SCHED_OTHER

  core::Status Validate(const std::string& name) const;
};

struct ThreadsOptions {
  ThreadOptions sensor;        // replay or driver publisher (the sink runs on it)
  ThreadOptions vio;           // feature tracking + VIO: the latency-critical one
  ThreadOptions localization;  // map queries, asynchronous
  ThreadOptions output;        // T_G_M fusion, DDS publication, watchdog
};

// Capacities of the iceoryx subscriber queues between the threads. When a consumer falls behind,
// the oldest sample is dropped (and counted from sequence gaps), so memory never grows. With
// replay rate 0 the camera and IMU topics block the producer instead: "as fast as the pipeline
// accepts without dropping".
struct QueueOptions {
  int frames = 4;           // synchronized camera frames waiting for VIO (count; <= 16)
  int imu_batches = 64;     // IMU batches waiting for VIO (count)
  int odometry = 32;        // VIO poses waiting for the output thread (count)
  int keyframes = 1;        // frames waiting for a localization query: 1 = always the newest
  int localization = 8;     // localization results waiting for the output thread (count)
  int imu_batch_size = 20;  // IMU samples per batch at most (count; <= kMaxImuPerBatch); a
                            // batch is also published whenever a frame goes out

  core::Status Validate() const;
};

// The daemon's scheduling of localization; the engine itself is `localizer:` (DaemonOptions).
struct LocalizationOptions {
  double rate_hz = 4.0;  // queries per second at most (Hz); 0 disables localization

  core::Status Validate() const;
};

// T_G_M fusion (t_g_m_fusion.h). Sigmas are 1-sigma.
struct FusionOptions {
  int min_inliers = 20;                 // a result with fewer RANSAC inliers is rejected (count)
  double max_tilt_deg = 3.0;            // G and M are both gravity aligned: T_G_M's rotation
                                        // must be a yaw; a larger roll/pitch is rejected (deg)
  double max_translation_jump_m = 2.0;  // hard limit of a result's distance from the estimate (m)
  double max_rotation_jump_deg = 10.0;  // ... and of its angle (deg)
  double gate_chi2 = 22.46;             // Mahalanobis gate on the 6-dof innovation (chi2, 6 dof,
                                        // p = 0.999)
  double min_position_sigma_m = 0.05;   // floor of a result's position sigma: RANSAC
                                        // covariances ignore map error (m)
  double min_rotation_sigma_deg = 0.5;  // floor of its rotation sigma (deg)
  double drift_position_sigma_m_per_sqrt_s = 0.02;  // VIO drift as a random walk of T_G_M
  double drift_rotation_sigma_deg_per_sqrt_s = 0.05;
  int bootstrap_results = 2;             // agreeing results needed for the first estimate (count)
  double bootstrap_agreement_m = 0.5;    // "agreeing": T_G_M candidates this close (m) ...
  double bootstrap_agreement_deg = 3.0;  // ... and within this angle (deg)
  int max_consecutive_rejections = 6;    // this many rejected results that agree with each
                                         // other replace the estimate (VIO reset, wrong start)
  double localized_timeout_s = 30.0;     // "localized" while the last accepted result is younger
                                         // (s); older: stale

  core::Status Validate() const;
};

struct RoudiOptions {
  std::string socket_path = "/tmp/roudi";  // RouDi's unix socket (iceoryx hard-codes /tmp)
  double wait_timeout_s = 5.0;             // wait this long for RouDi, then exit (s); 0: check once
  std::string runtime_name = "longmapd";   // iceoryx runtime name, unique on the host
};

struct TopicOptions {
  std::string iceoryx_service = "longmap";   // iceoryx service of every internal topic
  std::string pose = "rt/longmap/pose";      // DDS geometry_msgs/PoseStamped, frame "map"
  std::string odom = "rt/longmap/odom";      // DDS nav_msgs/Odometry, frame "odom"
  std::string status = "rt/longmap/status";  // DDS longmap_msgs/Status
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string body_frame = "base_link";
};

struct DdsOptions {
  int domain = 0;               // DDS domain id (= ROS_DOMAIN_ID)
  int history_depth = 10;       // KEEP_LAST depth of every writer (ROS 2's default profile)
  double status_rate_hz = 2.0;  // status messages per second (Hz)
};

struct WatchdogOptions {
  // WATCHDOG=1 is sent only while poses keep coming: no pose for this long although frames are
  // waiting counts as a stuck pipeline (s).
  double stall_timeout_s = 1.0;
};

struct DaemonOptions {
  std::string config_path;   // the file it was read from ("" for defaults), for messages
  std::string source;        // sensor source config (drivers/source_config.h); relative
                             // to the config file; --replay replaces it
  std::string replay;        // ASL dataset folder to replay (--replay)
  double replay_rate = 1.0;  // replay speed (--rate); 0 = as fast as the pipeline takes it
  std::string map;           // localization map (--map); "" runs VIO only
  std::string record_poses;  // stream the published poses to this file (--record-poses; see
                             // pose_recorder.h: map-frame poses here, odom beside); "" = off
  int replay_loops = 1;      // --replay: play the dataset this many times (--loops; >= 1)
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) at start (CAP_IPC_LOCK)
  bool exit_at_end = true;   // replay: shut down once the recording is played and drained
  ThreadsOptions threads;
  QueueOptions queues;
  vio::OdometryOptions vio;  // the VIO engine (`vio:`, shared/vio/odometry_options_io.h: the same
                             // keys as config/mapper/ingest.yaml's)
  LocalizationOptions localization;
  // The localization engine, read by the same reader as `longmap localize --config`; longmapd
  // adds two limits: camera_index 0 (VIO tracks camera 0) and max_keypoints <= kMaxKeypoints.
  loc::FrameLocalizerOptions localizer;
  FusionOptions fusion;
  RoudiOptions roudi;
  TopicOptions topics;
  DdsOptions dds;
  WatchdogOptions watchdog;

  core::Status Validate() const;
};

// Defaults overlaid with the file's keys; relative paths become relative to the file's folder.
core::Expected<DaemonOptions> LoadDaemonOptions(const std::string& path);
// The same from yaml text; `source` names it in messages and anchors relative paths.
core::Expected<DaemonOptions> ParseDaemonOptions(const std::string& yaml,
                                                 const std::string& source);

}  // namespace longmap::daemon

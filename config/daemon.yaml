# longmapd's configuration (daemon/daemon_options.h documents every key; unknown keys are
# errors). Values below are the defaults unless marked. Relative paths are relative to this file.

# The sensor source (drivers/replay/source_config.h: an ASL folder, a ROS1 bag or live devices).
# Required unless `longmapd --replay DATASET` is given.
source: ""
# Localization map from `longmap export-loc`; "" runs VIO only. --map overrides.
map: ""
# Stream the published poses to this EuRoC csv as they go out, for scoring after the run
# (`longmap eval-traj`; the daemon keeps no poses): map-frame poses here, every VIO (odom) pose in
# the same name with ".odom" before the extension (poses.csv -> poses.odom.csv). Stamped on the
# source's clock (replay: the recording's). Written to a temporary, renamed at a clean exit.
# "" records nothing. --record-poses overrides.
record_poses: ""
lock_memory: false       # mlockall at start (needs CAP_IPC_LOCK or LimitMEMLOCK=infinity)
exit_at_end: true        # replay: stop once the recording is played and every frame handled

# Per thread: CPUs to pin to ([] = any) and SCHED_FIFO priority (0 = normal scheduling). Without
# CAP_SYS_NICE / LimitRTPRIO the daemon logs that once per thread and runs on.
threads:
  sensor:       {cpus: [], priority: 0}
  vio:          {cpus: [], priority: 0}
  localization: {cpus: [], priority: 0}
  output:       {cpus: [], priority: 0}

# Bounded queues between the threads (samples); overflow drops the oldest and is counted.
queues:
  frames: 4
  imu_batches: 64
  odometry: 32
  keyframes: 1           # 1: a slow query always takes the newest frame next
  localization: 8
  imu_batch_size: 20     # IMU samples per batch (a batch also goes out before every frame)

localization:
  rate_hz: 4.0           # queries per second at most; 0 disables localization
  max_keypoints: 500     # tracked features described and queried per frame
  min_keypoints: 30      # fewer valid descriptors: no query

# T_G_M fusion and its gates (daemon/t_g_m_fusion.h).
fusion:
  min_inliers: 20
  max_tilt_deg: 3.0
  max_translation_jump_m: 2.0
  max_rotation_jump_deg: 10.0
  gate_chi2: 22.46       # 6 dof, p = 0.999
  min_position_sigma_m: 0.05
  min_rotation_sigma_deg: 0.5
  drift_position_sigma_m_per_sqrt_s: 0.02
  drift_rotation_sigma_deg_per_sqrt_s: 0.05
  bootstrap_results: 2
  bootstrap_agreement_m: 0.5
  bootstrap_agreement_deg: 3.0
  max_consecutive_rejections: 6
  localized_timeout_s: 30.0

roudi:
  socket_path: /tmp/roudi  # iceoryx hard-codes /tmp
  wait_timeout_s: 5.0      # then exit with a clear message (iceoryx itself would abort at 60 s)
  runtime_name: longmapd

topics:
  iceoryx_service: longmap
  pose: rt/longmap/pose      # geometry_msgs/PoseStamped (ROS 2 /longmap/pose)
  odom: rt/longmap/odom      # nav_msgs/Odometry
  status: rt/longmap/status  # longmap_msgs/Status
  map_frame: map
  odom_frame: odom
  body_frame: base_link

dds:
  domain: 0                # = ROS_DOMAIN_ID
  history_depth: 10        # KEEP_LAST depth (RELIABLE, VOLATILE)
  status_rate_hz: 2.0

watchdog:
  stall_timeout_s: 1.0     # no pose for this long while frames wait = stuck: WATCHDOG=1 stops

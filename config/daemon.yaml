# longmapd's configuration (daemon/daemon_options.h documents every key; unknown keys are
# errors). Values below are the defaults unless marked. Relative paths are relative to this file.

# The sensor source (drivers/replay/source_config.h: an ASL folder, a ROS1 bag or live devices).
# Required unless `longmapd --replay DATASET` is given.
source: ""
# Localization map from `longmap export-loc`; "" runs VIO only. --map overrides.
map: ""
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

# The daemon's scheduling of localization queries (the engine itself is `localizer:` below).
localization:
  rate_hz: 4.0           # queries per second at most; 0 disables localization

# The localization engine (shared/loc/frame_localizer_options.h), the same section that
# `longmap localize --config this-file` reads, so offline recall is measured with this tuning.
localizer:
  camera_index: 0        # camera queried (longmapd: 0, the camera VIO tracks)
  keypoints: tracked     # tracked: VIO's tracked features, longest tracks first; detected:
                         # GridDetector on the image, as `longmap localize` (no tracks) does
  max_keypoints: 500     # tracked features described and queried per frame (<= 600)
  min_keypoints: 30      # fewer keypoints with a descriptor and a bearing: no query
  detector:              # keypoints of a frame queried without tracks
    max_features: 700    # budget per image
    grid_cols: 4         # cells across the width ...
    grid_rows: 2         # ... and the height, capacity max_features / cells each
    nms_radius_px: 8.0   # minimum distance between corners (px)
    fast_threshold: 20   # FAST threshold (grey levels)
    min_fast_threshold: 7  # retry threshold in cells short of corners (grey levels)
    border_px: 13        # no corner closer to the border (px; BRISK needs 13)
  brisk:
    pattern_scale: 1.0   # BRISK sampling pattern scale
    keypoint_size_px: 7.0  # scale given to tracked points (px; FAST's circle)
  retrieval:             # inverted multi-index (shared/loc/inverted_multi_index.h)
    num_neighbors: -1    # neighbours per keypoint; -1: from the map's size (maplab)
    words_per_half: 8    # nearest words per half searched
    max_cells: 64        # non-empty cells visited at most ...
    max_candidates: 400  # ... or until this many candidates
    ranking: hamming     # hamming | projected_l2: how candidates are re-ranked
    max_hamming_distance: 512  # farther neighbours are dropped (bits; 512 keeps all)
  covisibility:          # shared/loc/covisibility_filter.h
    keyframe_fraction: 0.25    # best-scoring fraction of matched keyframes kept
    min_keyframes: 4           # ... at least this many
    min_component_matches: 10  # the largest component needs more matches
  ransac:                # P3P RANSAC + refinement (shared/loc/absolute_pose_ransac.h)
    pixel_sigma: 2.0     # inlier threshold (px)
    max_iterations: 1000
    confidence: 0.999    # of drawing one all-inlier sample
    min_inliers: 10      # inlier keypoints to accept (fusion.min_inliers gates again)
    min_inlier_ratio: 0.2
    refine: true         # LM refinement on the inliers
    seed: 42             # sampling seed: the same frame gives the same pose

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

# longmapd's configuration (daemon/daemon_options.h documents every key; unknown keys are
# errors). Values below are the defaults unless marked. Relative paths are relative to this file.

# The sensor source (drivers/source_config.h: an ASL folder, a ROS1 bag or live devices).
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

# The VIO engine (shared/vio/odometry.h; the keys: shared/vio/odometry_options_io.h). The same
# keys as the `vio:` section of config/mapper/ingest.yaml: a robot's tuning is written once.
vio:
  use_stereo: true           # false: camera 0 alone (mono VIO), even on a stereo rig
  frontend:                  # KLT in camera 0, stereo matches in camera 1 (visual_frontend.h)
    gyro_prediction: true    # seed KLT and the 2-point RANSAC with the gyro's rotation
    reject_outliers: true    # the 2-point RANSAC on every frame's tracks
    min_track_distance_px: 2.0   # two tracks closer than this: the younger is dropped (px)
    detector:                # FAST corners on a grid (shared/features/grid_detector.h)
      max_features: 700      # tracked + new features per image (maplab's budget)
      grid_cols: 4           # cells across the width
      grid_rows: 2           # cells across the height
      nms_radius_px: 8.0     # minimum distance of a new corner to any feature (px)
      fast_threshold: 20     # FAST threshold (grey levels)
      min_fast_threshold: 7  # retry threshold in cells short of corners (grey levels)
      border_px: 13          # no new corner closer to the border (px; BRISK's finest scale)
    pyramid:                 # built once per image, also used by the stereo matching
      window_size_px: 11     # largest KLT window it serves (px, odd)
      max_level: 3           # coarsest level (0-based)
    klt:                     # frame-to-frame tracking (shared/features/klt_tracker.h)
      window_size_px: 9      # window per pyramid level (px, odd; <= pyramid.window_size_px)
      max_level: 2           # coarsest pyramid level used (0-based)
      max_forward_backward_error_px: 0.5  # round-trip limit (px); <= 0: no backward pass
    ransac:                  # 2-point RANSAC of the tracks (shared/features/relative_pose_ransac.h)
      threshold_px: 1.0      # epipolar inlier threshold (px)
      max_iterations: 200    # cap on its iterations
    stereo:                  # camera 0 -> camera 1 matching (shared/features/stereo_matcher.h)
      depth_prior_m: 3.0     # depth that seeds a new track's search (m)
      max_epipolar_error_px: 1.0  # distance from the epipolar line (px)
      klt:                   # the search from the depth prior
        window_size_px: 9
        max_level: 3
        max_forward_backward_error_px: 0.5
      seeded_klt:            # the search from the track's previous disparity
        window_size_px: 9
        max_level: 1
        max_forward_backward_error_px: 0.5
  estimator:                 # the sliding-window estimator (shared/vio/vio_estimator.h)
    max_keyframes: 10        # keyframes in the window
    default_sigma_px: 1.0    # pixel noise of an observation (px)
    compute_covariance: true  # the marginal state covariance on rt/longmap/odom (~11 ms per
                             # keyframe; off by default in `longmap ingest`)
    keyframes:               # shared/vio/keyframe_selector.h
      min_parallax_px: 12.0  # rotation-compensated parallax that makes a keyframe (px)
      min_shared_ratio: 0.75 # fraction of the last keyframe's tracks still seen, below: keyframe
      max_interval_s: 0.5    # longest time between keyframes (s)
      min_interval_s: 0.0    # shortest (s); 0 allows every frame
    landmarks:               # shared/vio/window_landmarks.h
      max_landmarks: 200     # initialized landmarks the newest frame tracks; beyond it no new ones
      max_window_landmarks: 400  # all initialized landmarks of the window, ended tracks included
      stereo:                # initialization from the stereo pair
        min_parallax_deg: 0.15
        min_distance_m: 0.1
        max_distance_m: 100.0
        max_ray_error_deg: 0.5   # every ray passes within this of the point (deg)
      motion:                # initialization from the window's frames
        min_parallax_deg: 1.0
        min_distance_m: 0.1
        max_distance_m: 100.0
        max_ray_error_deg: 0.5
    optimizer:               # shared/vio/window_optimizer.h
      huber_px: 1.5          # Huber threshold of the reprojection error (px)
      max_iterations: 2      # LM iterations of a window solve (stereo)
      max_mono_iterations: 5 # LM iterations of a window solve (mono: its scale converges slowly)
      max_newest_only_iterations: 4  # LM iterations of a newest-frame-only solve
      max_reprojection_error_px: 3.0 # observations beyond this are removed from the window (px)
      min_distance_m: 0.1    # landmarks nearer than this are dropped (m)
      max_gyro_bias_drift_radps: 0.01  # re-integrate an IMU term whose gyro bias moved this far
                                       # (rad/s)
      max_accel_bias_drift_mps2: 0.1   # likewise for the accel bias (m/s^2)
    health:                  # when tracking counts as lost
      min_tracked_landmarks: 8   # fewer in a frame counts as a weak frame
      max_weak_frames: 10    # consecutive weak frames before tracking is lost
      max_speed_mps: 30.0    # faster is implausible (m/s)
      max_gyro_bias_radps: 0.3   # larger is implausible (rad/s)
      max_accel_bias_mps2: 3.0   # larger is implausible (m/s^2)
      max_imu_chi2: 500.0    # chi2 (15 dof) of the newest IMU term that counts as bad
      max_bad_imu_frames: 3  # consecutive bad frames before tracking is lost
  init:                      # the estimator's start (shared/vio/initializer.h)
    max_dead_reckoning_s: 5.0  # a re-start carries the last good state this long on the IMU (s)
    static_start:            # the rig stands still
      window_s: 0.5          # IMU span that must look still (s)
      max_image_motion_px: 2.0   # median track motion over that span (px)
      min_features: 8        # tracks that must confirm it
      imu:                   # shared/vio/initialization.h
        max_accel_std_mps2: 0.1      # per-axis std of the accel (m/s^2)
        max_gyro_std_radps: 0.02     # per-axis std of the gyro (rad/s)
        max_gravity_error_mps2: 0.5  # | |mean accel| - |g| | (m/s^2)
        min_samples: 50      # samples in the window
    dynamic_start:           # under way: vision, then aligned to the IMU
      window_s: 1.0          # frames spanned by a stereo start (s)
      mono_window_s: 2.0     # ... by a mono start (s)
      min_mono_accel_std_mps2: 0.25  # excitation a mono start needs (m/s^2)
      frames: 8              # frames of the window used (<= estimator.max_keyframes)
      attempt_stride: 2      # try every this many frames
      refinement_rounds: 4   # window optimizations after the alignment
      bootstrap:             # vision alone (shared/vio/visual_bootstrap.h)
        min_parallax_px: 20.0    # mono: median parallax first -> last frame (px)
        min_points: 20       # points each frame's position solve sees
        max_iterations: 10   # bundle adjustment iterations
        max_rms_whitened_error: 2.0  # after the bundle adjustment (sigmas)
      alignment:             # visual-inertial alignment (shared/vio/initialization.h)
        max_gravity_error: 0.3         # relative error of |g| before refinement
        min_scale: 0.001               # smaller scale is degenerate
        max_scale_relative_sigma: 0.5  # mono: a scale less certain is refused
        gravity_refinement_iterations: 4
        accel_bias_weight: 0.1         # prior weight on the accel bias; 0 disables its estimate
    prior:                   # the start's uncertainty (1 sigma)
      position_sigma_m: 0.001
      yaw_sigma_rad: 0.001
      tilt_sigma_rad: 0.03
      velocity_sigma_mps: 0.2
      velocity_sigma_mono_mps: 1.0   # mono's start velocity carries its scale error
      gyro_bias_sigma_radps: 0.005
      accel_bias_sigma_mps2: 0.2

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

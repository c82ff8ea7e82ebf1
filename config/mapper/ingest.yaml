# Options of `longmap ingest` (mapper/ingest.h, IngestOptions). Every key is optional; the values
# here are the defaults. An unknown key is an error.

use_stereo: true             # false: camera 0 alone (mono VIO), even on a stereo dataset
max_ground_truth_gap_s: 0.05 # ground truth is interpolated between poses at most this far apart (s)
id_seed: 0                   # seed of the map's ids; 0: from entropy (never share ids across maps)

features:                    # front end (shared/features, shared/vio/visual_frontend.h)
  max_features: 700          # tracked + new features per image (maplab's budget)
  grid_cols: 4               # detector cells across the width
  grid_rows: 2               # detector cells across the height
  nms_radius_px: 8.0         # minimum distance of a new corner to any feature (px)
  fast_threshold: 20         # FAST threshold (grey levels)
  min_fast_threshold: 7      # retry threshold in cells short of corners (grey levels)
  klt_window_size_px: 9      # KLT window per pyramid level (px, odd)
  klt_max_level: 2           # coarsest KLT pyramid level (0-based)
  max_forward_backward_error_px: 0.5  # KLT round-trip limit (px)
  ransac_threshold_px: 1.0   # epipolar inlier threshold of the 2-point RANSAC (px)
  min_track_distance_px: 2.0 # two tracks closer than this: the younger is dropped (px)
  gyro_prediction: true      # seed KLT and the RANSAC with the gyro's rotation
  stereo_depth_prior_m: 3.0  # depth that seeds the stereo KLT search (m)
  stereo_max_epipolar_error_px: 1.0  # stereo epipolar limit (px)

vio:                         # estimator (shared/vio/vio_estimator.h)
  max_keyframes: 10          # keyframes in the sliding window
  default_sigma_px: 1.0      # pixel noise of an observation (px)
  max_landmarks: 200         # initialized landmarks the newest frame tracks; beyond it no new ones
  max_window_landmarks: 400  # all initialized landmarks of the window, ended tracks included
  keyframe_min_parallax_px: 12.0   # rotation-compensated parallax that makes a keyframe (px)
  keyframe_min_shared_ratio: 0.75  # fraction of the last keyframe's tracks still seen
  keyframe_max_interval_s: 0.5     # longest time between keyframes (s)
  huber_px: 1.5              # Huber threshold of the reprojection error (px)
  max_iterations: 2          # LM iterations of a window solve (stereo)
  max_mono_iterations: 5     # LM iterations of a window solve (mono: its scale converges slowly)
  max_newest_only_iterations: 4    # LM iterations of a newest-frame-only solve
  max_reprojection_error_px: 3.0   # observations beyond this are removed from the window (px)
  init_window_s: 1.0         # stereo dynamic initialization window (s)
  mono_init_window_s: 2.0    # mono dynamic initialization window (s)
  min_tracked_landmarks: 8   # fewer in a frame counts as a weak frame
  max_weak_frames: 10        # consecutive weak frames before tracking is lost
  max_speed_mps: 30.0        # faster is implausible: tracking is lost (m/s)

landmarks:                   # landmarks from tracks (mapper/ingest_landmarks.h)
  min_observations: 2        # observations a landmark keeps at least
  min_vertices: 2            # distinct observing vertices
  min_ray_angle_deg: 0.1     # linear triangulation rejects less parallax (deg)
  max_reprojection_error_px: 3.0   # observations beyond this are dropped (px)
  max_refinement_iterations: 10    # LM iterations per landmark
  min_observers: 4           # quality: fewer observations is bad (maplab)
  min_observation_angle_deg: 5.0   # quality: less parallax is bad (deg)
  min_distance_m: 0.05       # quality: closest observer nearer than this is bad (m)
  max_distance_m: 40.0       # quality: farther than this is bad (m)

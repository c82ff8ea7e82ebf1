# longmap build: the multi-session map-building pipeline (mapper/build_pipeline/build_pipeline.h).
# The values here are the built-in defaults (`longmap build` without --pipeline uses the same);
# every key is optional, and an unknown or ill-typed key is an error naming this file and line.
# The input maps are always joined first; then these steps run in this order (a step may repeat).
steps: [keyframe, filter_landmarks, align, relax, merge_landmarks, retriangulate, optimize,
        filter_landmarks, summarize]
projection_file: ""  # descriptor projection (train-projection); "": learned from the map's tracks
id_seed: 0           # ids of the new loop-closure edges; 0: from entropy

keyframe:                          # maplab's kfh (mapper/keyframing/keyframing.h)
  kf_distance_m: 0.75              # m
  kf_rotation_deg: 20.0            # deg
  kf_every_nth: 10                 # consecutive dropped vertices that force a keyframe
  kf_min_shared_landmarks: 20      # landmarks co-observed with the last keyframe
  keep_loop_closure_vertices: true
  kf_min_landmark_observations: 0  # > 0: extra keyframes so a landmark keeps this many observers

filter_landmarks:                  # maplab's elq (mapper/landmark_quality/landmark_quality.h)
  min_observers: 4
  min_observation_angle_deg: 5.0   # deg
  min_distance_m: 0.05             # m
  max_distance_m: 40.0             # m
  remove_bad: false                # true: delete bad landmarks instead of marking them

align:                             # maplab's aam (mapper/alignment/mission_alignment.h)
  database_min_observers: 4        # observations a database landmark needs
  database_good_landmarks_only: true
  num_words: 1000                  # index words per half (clamped to sqrt(observations))
  num_neighbors: -1                # -1: maplab's automatic count
  max_hamming_distance: 512        # bits; 512 keeps every neighbour
  covisibility_min_component_matches: 10
  ransac_pixel_sigma: 2.0          # px, PnP inlier threshold
  ransac_min_inliers: 10           # PnP
  ransac_min_inlier_ratio: 0.2     # PnP
  vertex_stride: 1                 # query every n-th vertex
  min_localized_frames: 3
  ransac_iterations: 2000          # over the per-frame T_G_M estimates
  max_translation_m: 2.0           # m
  max_rotation_deg: 10.0           # deg
  min_inlier_ratio: 0.2
  min_inliers: 3
  yaw_only: true                   # false: full 6-DoF
  floor_translation_sigma_m: 0.05  # m, per-estimate covariance floor
  floor_rotation_sigma_deg: 0.5    # deg

relax:                             # maplab's relax (mapper/loop_closure/relaxation.h)
  database_min_observers: 4
  database_good_landmarks_only: true
  num_words: 1000
  num_neighbors: -1
  max_hamming_distance: 512
  covisibility_min_component_matches: 10
  ransac_pixel_sigma: 2.0
  ransac_min_inliers: 10
  ransac_min_inlier_ratio: 0.2
  min_time_separation_s: 10.0      # s, same-mission keyframes closer in time are excluded
  within_missions: true
  across_missions: true
  vertex_stride: 1
  edge_min_inliers: 20             # loop-edge gate (maplab lc_edge_min_inlier_count)
  edge_min_inlier_ratio: 0.5       # loop-edge gate (maplab lc_edge_min_inlier_ratio)
  edge_floor_translation_sigma_m: 0.02  # m
  edge_floor_rotation_sigma_deg: 0.2    # deg
  switch_variance: 0.01            # prior variance of each loop edge's switch variable
  odometry_from_imu_edges: true    # links with only an IMU edge get their VIO relative pose
  imu_odometry_translation_sigma_m: 0.05  # m, per such edge
  imu_odometry_rotation_sigma_rad: 0.01   # rad, per such edge
  robust: switchable               # none, switchable or cauchy
  cauchy_scale: 1.0
  max_iterations: 100
  keep_loop_closure_edges: true

merge_landmarks:                   # maplab's lc (mapper/landmark_merging/landmark_merging.h)
  max_distance_m: 1.0              # m, largest distance in G between merged landmarks
  quality:
    min_observers: 4
    min_observation_angle_deg: 5.0
    min_distance_m: 0.05
    max_distance_m: 40.0

retriangulate:                     # maplab's rtl (mapper/triangulation/triangulation.h)
  min_observations: 2
  max_iterations: 10
  min_ray_angle_deg: 0.1           # deg
  quality:
    min_observers: 4
    min_observation_angle_deg: 5.0
    min_distance_m: 0.05
    max_distance_m: 40.0

optimize:                          # maplab's optvi (mapper/optimization/visual_inertial_optimizer.h)
  max_iterations: 30
  iterations_per_round: 10
  max_reprojection_error_px: 10.0  # px
  loss: cauchy                     # cauchy, huber or none
  loss_scale: 3.0                  # keypoint sigmas
  optimize_base_frames: false
  linear_solver: auto              # auto (sparse_schur below 300 vertices), sparse_schur or
                                   # iterative_schur
  num_threads: 0                   # 0: all hardware threads
  quality:
    min_observers: 4
    min_observation_angle_deg: 5.0
    min_distance_m: 0.05
    max_distance_m: 40.0

summarize:                         # maplab's lsparsify (mapper/summarization/landmark_summarization.h)
  keep: 0                          # landmarks to keep; 0: the step is skipped
  min_per_keyframe: 30
  # observations (maplab's) or fewest_descriptors. On own-route sessions fewest_descriptors with
  # min_per_keyframe 150 kept 95 % of the full map's recall at 10000 landmarks, maplab's 66 %
  # (landmark_summarization.h).
  score: observations
  partition_size: 5000
  seconds_per_partition: 5.0       # s
  exact: true

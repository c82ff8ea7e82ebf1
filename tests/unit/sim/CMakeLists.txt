longmap_add_test(sim_test
  city_test.cc imu_synth_test.cc noise_texture_test.cc renderer_test.cc route_test.cc
  sampled_trajectory_test.cc sim_rig_test.cc synthetic_descriptors_test.cc walk_trajectory_test.cc
  LIBS longmap::sim longmap::sim_loc opencv_features2d opencv_video opencv_calib3d)
target_compile_definitions(sim_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

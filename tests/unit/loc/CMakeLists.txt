longmap_add_test(loc_test
  absolute_pose_ransac_test.cc binary_descriptor_test.cc
  covisibility_filter_test.cc descriptor_projection_test.cc frame_localizer_test.cc
  frame_localizer_options_io_test.cc inverted_multi_index_test.cc kmeans_test.cc
  localization_map_test.cc localizer_test.cc p3p_test.cc pose_refinement_test.cc
  LIBS longmap::loc longmap::sim_loc longmap_synthetic_map)
target_compile_definitions(loc_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

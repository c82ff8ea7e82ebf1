longmap_add_test(mapper_test
  join_test.cc keyframing_test.cc landmark_quality_test.cc triangulation_test.cc
  LIBS longmap::mapper longmap_synthetic_map)

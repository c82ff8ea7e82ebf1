longmap_add_test(core_test
  atomic_file_test.cc binary_container_test.cc progress_test.cc se3_test.cc so3_test.cc status_test.cc text_test.cc
  random_test.cc resource_usage_test.cc time_test.cc union_find_test.cc yaml_options_test.cc
  LIBS longmap::core)

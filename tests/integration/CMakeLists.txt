# Integration tests (pipelines end to end) are added with the pipelines.
longmap_add_test(eval_traj_cli_test eval_traj_cli_test.cc
  LIBS longmap::io nlohmann_json::nlohmann_json)
add_dependencies(eval_traj_cli_test longmap)  # ctest must never run a stale binary
longmap_add_test(map_cli_test map_cli_test.cc
  LIBS longmap::map longmap::io longmap_synthetic_map nlohmann_json::nlohmann_json)
add_dependencies(map_cli_test longmap)

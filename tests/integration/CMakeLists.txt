# Integration tests (pipelines end to end) are added with the pipelines.
longmap_add_test(eval_traj_cli_test eval_traj_cli_test.cc
  LIBS longmap::io nlohmann_json::nlohmann_json)
add_dependencies(eval_traj_cli_test longmap)  # ctest must never run a stale binary
longmap_add_test(map_cli_test map_cli_test.cc
  LIBS longmap::map longmap::io longmap_synthetic_map nlohmann_json::nlohmann_json)
add_dependencies(map_cli_test longmap)
longmap_add_test(sim_cli_test sim_cli_test.cc LIBS longmap::io nlohmann_json::nlohmann_json)
add_dependencies(sim_cli_test longmap)
longmap_add_test(record_replay_cli_test record_replay_cli_test.cc ../unit/drivers/replay_test_data.cc
  LIBS longmap::drivers_record nlohmann_json::nlohmann_json)
target_compile_definitions(record_replay_cli_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(record_replay_cli_test longmap)

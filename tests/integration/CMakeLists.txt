# Integration tests (pipelines end to end) are added with the pipelines.
longmap_add_test(eval_traj_cli_test eval_traj_cli_test.cc
  LIBS longmap::io longmap::map longmap_synthetic_map nlohmann_json::nlohmann_json)
add_dependencies(eval_traj_cli_test longmap)  # ctest must never run a stale binary
longmap_add_test(map_cli_test map_cli_test.cc
  LIBS longmap::map longmap::io longmap_synthetic_map nlohmann_json::nlohmann_json)
add_dependencies(map_cli_test longmap)
longmap_add_test(sim_cli_test sim_cli_test.cc LIBS longmap::io nlohmann_json::nlohmann_json)
add_dependencies(sim_cli_test longmap)
longmap_add_test(record_replay_cli_test record_replay_cli_test.cc ../unit/drivers/replay_test_data.cc
  LIBS longmap::drivers_v4l2 longmap::drivers_usb_imu longmap::io nlohmann_json::nlohmann_json)
target_compile_definitions(record_replay_cli_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(record_replay_cli_test longmap)
# longmapd end to end with its own iox-roudi: RESOURCE_LOCK "iceoryx" (tests/unit/daemon), and
# RUN_SERIAL: a real-time replay that shares its two cores with another test would drop frames
# for reasons that are not the daemon's.
# daemon_rss_test (resident memory flat over a 10x looped replay, with and without
# --record-poses) takes about a minute per case: labelled "long", run by `make test-long`.
foreach(test daemon_replay_test daemon_rss_test)
  add_executable(${test} ${test}.cc daemon_test_support.cc)
  target_link_libraries(${test} PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${test} PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LONGMAP_TEST_DATA_DIR="${CMAKE_BINARY_DIR}/tests/data")
  target_include_directories(${test} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(${test} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_dependencies(${test} longmapd longmap)
endforeach()
gtest_discover_tests(daemon_replay_test DISCOVERY_TIMEOUT 60
                     PROPERTIES RESOURCE_LOCK iceoryx RUN_SERIAL TRUE TIMEOUT 600
                                ENVIRONMENT "LONGMAP_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
gtest_discover_tests(daemon_rss_test DISCOVERY_TIMEOUT 60
                     PROPERTIES RESOURCE_LOCK iceoryx RUN_SERIAL TRUE TIMEOUT 900 LABELS long
                                ENVIRONMENT "LONGMAP_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
longmap_add_test(ingest_cli_test ingest_cli_test.cc LIBS longmap::io nlohmann_json::nlohmann_json)
add_dependencies(ingest_cli_test longmap)
longmap_add_test(build_cli_test build_cli_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(build_cli_test longmap)
longmap_add_test(posegraph_cli_test posegraph_cli_test.cc
  LIBS longmap::mapper_synthetic nlohmann_json::nlohmann_json)
add_dependencies(posegraph_cli_test longmap)
longmap_add_test(optimize_cli_test optimize_cli_test.cc
  LIBS longmap::mapper_synthetic longmap::map nlohmann_json::nlohmann_json)
add_dependencies(optimize_cli_test longmap)
longmap_add_test(localize_cli_test localize_cli_test.cc
  LIBS longmap::map longmap_synthetic_map nlohmann_json::nlohmann_json)
add_dependencies(localize_cli_test longmap)
longmap_add_test(same_frame_localization_test same_frame_localization_test.cc
  LIBS longmap::daemon_core longmap::io nlohmann_json::nlohmann_json)
add_dependencies(same_frame_localization_test longmap)

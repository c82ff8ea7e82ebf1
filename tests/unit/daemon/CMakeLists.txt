# daemon/ tests. The pure parts need nothing running. Tests that touch iceoryx (an embedded RouDi
# here, iox-roudi in tests/integration/daemon_*) hold the ctest RESOURCE_LOCK "iceoryx": RouDi's
# /tmp lock and /dev/shm names clash with any other RouDi (../shared/reference/ipc.md 1.5).
longmap_add_test(daemon_core_test
  daemon_options_test.cc latency_stats_test.cc t_g_m_fusion_test.cc daemon_report_test.cc
  thread_setup_test.cc odom_covariance_test.cc pose_recorder_test.cc
  LIBS longmap::daemon_core longmap::sim_loc longmap_vio_synthetic)
target_compile_definitions(daemon_core_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Registered by hand (not longmap_add_test) for the RESOURCE_LOCK.
add_executable(daemon_ipc_test ipc_test.cc)
target_link_libraries(daemon_ipc_test PRIVATE longmap_testing GTest::gtest_main longmap::daemon
                      iceoryx_posh::iceoryx_posh_roudi)
set_target_properties(daemon_ipc_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(daemon_ipc_test DISCOVERY_TIMEOUT 60 PROPERTIES RESOURCE_LOCK iceoryx)

longmap_add_test(daemon_systemd_test systemd_units_test.cc LIBS longmap::core)
target_compile_definitions(daemon_systemd_test PRIVATE
  LONGMAP_TEST_UNIT_DIR="${PROJECT_BINARY_DIR}/systemd/test")
add_dependencies(daemon_systemd_test longmapd)

# longmapd links no synthetic-data code (shared/sim's localization maps and benchmark,
# mapper/synthetic): checked on the built binary's symbols.
add_test(NAME daemon_links_no_synthetic_data
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DBINARY=$<TARGET_FILE:longmapd>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/no_synthetic_symbols.cmake)

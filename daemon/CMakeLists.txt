# daemon/: longmapd. Three libraries so that each test links only what it exercises:
#   longmap_daemon_core  the pure parts: options, fusion, latency, report, map swap, pose files
#   longmap_dds          Cyclone DDS types (idlc, build time) + a C++ layer; `longmap echo` too
#   longmap_daemon       the thread graph over iceoryx, sd_notify, the pipeline
# and the executable longmapd.
add_subdirectory(dds)

longmap_add_library(daemon_core
  SOURCES daemon_options.cc latency_stats.cc t_g_m_fusion.cc daemon_report.cc
          localization_stage.cc thread_setup.cc odom_covariance.cc pose_recorder.cc
  DEPS longmap::core longmap::sensors longmap::features longmap::vio longmap::loc longmap::io
       nlohmann_json::nlohmann_json Threads::Threads)

longmap_add_library(daemon
  SOURCES ipc.cc notifier.cc sensor_publisher.cc vio_worker.cc localization_worker.cc
          output_worker.cc pipeline.cc map_loader.cc
  DEPS longmap::daemon_core longmap::dds longmap::drivers longmap::drivers_replay
       longmap::drivers_record longmap::io iceoryx_posh::iceoryx_posh
       PkgConfig::SYSTEMD)

add_executable(longmapd main.cc)
target_link_libraries(longmapd PRIVATE longmap::daemon CLI11::CLI11)

include(GNUInstallDirs)
install(TARGETS longmapd longmap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

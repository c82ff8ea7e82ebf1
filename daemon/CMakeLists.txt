# daemon/: longmapd. Two libraries so that each test links only what it exercises:
#   longmap_daemon_core  the pure parts: options, fusion, latency, report, the localization query,
#                        pose files
#   longmap_daemon       the thread graph over iceoryx, sd_notify, the pipeline
# and the executable longmapd. Its DDS outputs are ros_dds/ (longmap_ros_dds).

longmap_add_library(daemon_core
  SOURCES daemon_options.cc latency_stats.cc t_g_m_fusion.cc daemon_report.cc
          keyframe_localization.cc thread_setup.cc odom_covariance.cc pose_recorder.cc
  DEPS longmap::core longmap::sensors longmap::features longmap::vio longmap::loc longmap::io
       nlohmann_json::nlohmann_json Threads::Threads)

longmap_add_library(daemon
  SOURCES ipc.cc notifier.cc sensor_publisher.cc vio_worker.cc localization_worker.cc
          output_worker.cc pipeline.cc
  DEPS longmap::daemon_core longmap::ros_dds longmap::drivers longmap::drivers_replay
       longmap::drivers_factory longmap::io iceoryx_posh::iceoryx_posh
       PkgConfig::SYSTEMD)

add_executable(longmapd main.cc)
target_link_libraries(longmapd PRIVATE longmap::daemon CLI11::CLI11)

include(GNUInstallDirs)
install(TARGETS longmapd longmap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

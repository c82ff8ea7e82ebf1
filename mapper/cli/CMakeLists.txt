add_executable(longmap main.cc commands.cc
  eval_traj.cc
  check.cc export_traj.cc filter_landmarks.cc join.cc keyframe.cc map_io.cc retriangulate.cc stats.cc)
target_link_libraries(longmap PRIVATE longmap::core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_sources(longmap PRIVATE sim.cc)
target_link_libraries(longmap PRIVATE longmap::sim)
target_link_libraries(longmap PRIVATE longmap::eval)
target_link_libraries(longmap PRIVATE longmap::mapper longmap::map longmap::io)
target_sources(longmap PRIVATE devices.cc record.cc)
target_link_libraries(longmap PRIVATE longmap::drivers_record)

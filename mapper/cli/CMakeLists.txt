add_executable(longmap main.cc commands.cc
  eval_traj.cc)
target_link_libraries(longmap PRIVATE longmap::core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(longmap PRIVATE longmap::eval)

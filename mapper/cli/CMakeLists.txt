# The `longmap` command: a dispatcher (main.cc, commands.cc) plus one file per subcommand.
add_executable(longmap
  main.cc
  commands.cc
  align.cc
  bal.cc
  bench_ba.cc
  bench_loc.cc
  build.cc
  check.cc
  command_line.cc
  devices.cc
  echo.cc
  eval_traj.cc
  export_loc.cc
  export_traj.cc
  filter_landmarks.cc
  ingest.cc
  join.cc
  keyframe.cc
  localize.cc
  map_io.cc
  merge_landmarks.cc
  optimize.cc
  posegraph.cc
  record.cc
  relax.cc
  retriangulate.cc
  sim.cc
  stats.cc
  summarize.cc
  train_projection.cc)
# The synthetic-data libraries (sim_loc, mapper_synthetic) are for the benchmark commands
# (bench-loc, bench-ba, posegraph --synthetic, train-projection --synthetic).
target_link_libraries(longmap PRIVATE
  longmap::core longmap::ros_dds longmap::drivers_factory longmap::drivers_record longmap::eval
  longmap::features longmap::io longmap::loc longmap::map longmap::mapper longmap::sim
  longmap::sim_loc longmap::mapper_synthetic CLI11::CLI11 nlohmann_json::nlohmann_json)
set_source_files_properties(export_loc.cc PROPERTIES COMPILE_DEFINITIONS
  LONGMAP_DEFAULT_PROJECTION="${PROJECT_SOURCE_DIR}/config/loc/brisk_projection_sim.lmproj")

# The project's source of synthetic truth, in two libraries so that each consumer links only the
# layer it needs (DESIGN.md: core <- sensors <- io, sim, ... <- loc):
#   longmap_sim      the rendered world: city, trajectories, renderer, IMU synthesis, sessions;
#                    below map/ and loc/, so drivers/sim can make a live source of it
#   longmap_sim_loc  paper-scale synthetic localization maps, their descriptors and the
#                    localization benchmark; above loc/, whose types it fills
# No engine library (vio, map, loc, ...) links either. drivers/sim makes a live source of
# longmap_sim; longmapd never links longmap_sim_loc (tests/unit/daemon:
# daemon_links_no_synthetic_data).
longmap_add_library(sim
  SOURCES appearance.cc city.cc city_dataset.cc grid.cc imu_synth.cc noise.cc render_dataset.cc
          renderer.cc room.cc route.cc sampled_trajectory.cc sensor_model.cc session.cc
          sim_rig.cc sun_visibility.cc texture.cc texture_generator.cc walk_trajectory.cc world.cc
  DEPS longmap::core longmap::sensors longmap::io opencv_core opencv_imgproc Threads::Threads)

longmap_add_library(sim_loc
  SOURCES synthetic_descriptors.cc synthetic_map.cc localization_benchmark.cc
  DEPS longmap::core longmap::loc Eigen3::Eigen nlohmann_json::nlohmann_json)

longmap_add_library(sim
  SOURCES appearance.cc city.cc city_dataset.cc grid.cc imu_synth.cc noise.cc render_dataset.cc
          renderer.cc room.cc route.cc sampled_trajectory.cc sensor_model.cc session.cc
          sim_rig.cc sun_visibility.cc texture.cc texture_generator.cc walk_trajectory.cc world.cc
  DEPS longmap::core longmap::sensors longmap::io opencv_core opencv_imgproc Threads::Threads)

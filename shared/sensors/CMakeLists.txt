longmap_add_library(sensors
  SOURCES camera.cc fov.cc imu.cc pinhole_equidistant.cc pinhole_radtan.cc rig.cc
  DEPS longmap::core Eigen3::Eigen)

longmap_add_library(vio
  SOURCES imu_preintegration.cc
  DEPS longmap::core longmap::sensors)

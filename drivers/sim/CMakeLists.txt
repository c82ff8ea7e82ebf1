# drivers/sim: the simulator (shared/sim) as a live SensorSource, for running longmapd or
# `longmap record` with no hardware.
longmap_add_library(drivers_sim
  SOURCES sim_frames.cc sim_source.cc
  DEPS longmap::drivers longmap::drivers_replay longmap::sim Threads::Threads)

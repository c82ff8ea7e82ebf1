longmap_add_library(map
  SOURCES consistency.cc map.cc statistics.cc storage.cc
  DEPS longmap::core longmap::sensors)

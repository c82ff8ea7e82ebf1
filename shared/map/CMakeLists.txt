# GLOBAL: tests and benchmarks use zlib too (and static consumers link it).
find_package(ZLIB REQUIRED GLOBAL)

longmap_add_library(map
  SOURCES consistency.cc map.cc statistics.cc storage.cc
  DEPS longmap::core longmap::sensors ZLIB::ZLIB)

# Synthetic maps for tests and benchmarks (tests/ only: production libraries never link it).
add_library(longmap_synthetic_map synthetic_map.cc)
target_link_libraries(longmap_synthetic_map PUBLIC longmap::map longmap_build_options)

longmap_add_test(map_test
  consistency_test.cc map_test.cc storage_test.cc
  LIBS longmap::map longmap_synthetic_map ZLIB::ZLIB)

# Benchmarks print JSON; they are built, never run by ctest.
if(NOT TARGET longmap_synthetic_map)  # defined by tests/unit/map when tests are built
  add_library(longmap_synthetic_map ${PROJECT_SOURCE_DIR}/tests/unit/map/synthetic_map.cc)
  target_include_directories(longmap_synthetic_map PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(longmap_synthetic_map PUBLIC longmap::map longmap_build_options)
endif()

# Map save/load at the paper's scale: map_storage_bench [--scale S] [--dir DIR].
add_executable(map_storage_bench map_storage_bench.cc)
target_link_libraries(map_storage_bench PRIVATE longmap_synthetic_map nlohmann_json::nlohmann_json)

# Localization engine at the paper's scale: loc_bench [--scale paper|small] [--queries N].
add_executable(loc_bench loc_bench.cc)
target_link_libraries(loc_bench PRIVATE longmap::sim_loc nlohmann_json::nlohmann_json)

# Visual front end per 752x480 stereo frame (one thread): features_bench --benchmark_format=json.
find_package(benchmark REQUIRED)
add_executable(features_bench features_bench.cc
               ${PROJECT_SOURCE_DIR}/tests/unit/features/textured_scene.cc)
target_link_libraries(features_bench PRIVATE longmap::features opencv_imgproc benchmark::benchmark)

# The VIO engine per frame (vio::Odometry, one thread) on the synthetic sequence or a dataset:
# vio_bench [--duration-s S] [--mono] | vio_bench --dataset DIR (its header comment says more).
if(NOT TARGET longmap_vio_synthetic)  # defined by tests/unit/vio when tests are built
  add_library(longmap_vio_synthetic ${PROJECT_SOURCE_DIR}/tests/unit/vio/synthetic_vio_scene.cc
                                    ${PROJECT_SOURCE_DIR}/tests/unit/vio/vio_run.cc)
  target_include_directories(longmap_vio_synthetic PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(longmap_vio_synthetic PUBLIC longmap::vio longmap::eval longmap_build_options)
endif()
add_executable(vio_bench vio_bench.cc)
target_link_libraries(vio_bench PRIVATE longmap_vio_synthetic nlohmann_json::nlohmann_json)

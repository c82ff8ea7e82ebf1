# GLOBAL: tests and benchmarks use zlib too (and static consumers link it).
find_package(ZLIB REQUIRED GLOBAL)

longmap_add_library(core
  SOURCES atomic_file.cc binary_container.cc log.cc mapped_file.cc progress.cc resource_usage.cc
          se3.cc so3.cc status.cc text.cc time.cc yaml_options.cc
  DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog ZLIB::ZLIB)

longmap_add_library(core
  SOURCES atomic_file.cc log.cc progress.cc resource_usage.cc se3.cc so3.cc status.cc text.cc time.cc
          yaml_options.cc
  DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog)

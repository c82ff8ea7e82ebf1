# Localization engine: projected descriptors, inverted multi-index, covisibility filter, P3P
# RANSAC; the localization map exported from a map::Map. No OpenCV: the engine works on plain
# descriptors and unit bearings.
longmap_add_library(loc
  SOURCES
    absolute_pose_ransac.cc
    binary_descriptor.cc
    binary_io.cc
    covisibility_filter.cc
    descriptor_projection.cc
    inverted_multi_index.cc
    kmeans.cc
    localization_database.cc
    localization_map.cc
    localization_map_io.cc
    localizer.cc
    mapped_file.cc
    p3p.cc
    pose_refinement.cc
    thread_cpu_clock.cc
  DEPS longmap::core longmap::sensors longmap::map Eigen3::Eigen
       nlohmann_json::nlohmann_json)

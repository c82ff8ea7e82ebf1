# Localization engine: projected descriptors, inverted multi-index, covisibility filter, P3P
# RANSAC; the localization map exported from a map::Map. The core (Localizer down) works on plain
# descriptors and unit bearings; FrameLocalizer, the engine's entry point, takes the image and
# describes it with shared/features (OpenCV).
longmap_add_library(loc
  SOURCES
    absolute_pose_ransac.cc
    binary_descriptor.cc
    covisibility_filter.cc
    descriptor_projection.cc
    frame_localizer.cc
    frame_localizer_options.cc
    frame_localizer_options_io.cc
    inverted_multi_index.cc
    kmeans.cc
    localization_database.cc
    localization_map.cc
    localization_map_handle.cc
    localization_map_io.cc
    localizer.cc
    p3p.cc
    pose_refinement.cc
    thread_cpu_clock.cc
  DEPS longmap::core longmap::sensors longmap::features longmap::map Eigen3::Eigen
       nlohmann_json::nlohmann_json)

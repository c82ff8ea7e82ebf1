# Localization engine: projected descriptors, inverted multi-index, covisibility filter, P3P
# RANSAC. No OpenCV: the engine works on plain descriptors and unit bearings.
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
    localizer.cc
    p3p.cc
    pose_refinement.cc
    synthetic_descriptors.cc
    synthetic_map.cc
  DEPS longmap::core longmap::sensors Eigen3::Eigen)

longmap_add_library(eval
  SOURCES alignment.cc association.cc ate.cc error_statistics.cc map_alignment.cc rpe.cc
          trajectory_evaluation.cc
  DEPS longmap::core longmap::io longmap::loc)

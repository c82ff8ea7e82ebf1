longmap_add_library(io
  SOURCES asl_dataset.cc asl_dataset_writer.cc calibration.cc calibration_yaml.cc
          euroc_calibration.cc euroc_rig_file.cc kalibr_calibration.cc maplab_calibration.cc trajectory.cc
  DEPS longmap::core longmap::sensors opencv_imgcodecs opencv_imgproc yaml-cpp)

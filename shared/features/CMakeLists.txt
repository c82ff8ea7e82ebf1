longmap_add_library(features
  SOURCES brisk_describer.cc feature_options_io.cc feature_prediction.cc feature_tracker.cc
          grid_detector.cc image_pyramid.cc klt_tracker.cc relative_pose_ransac.cc
          stereo_matcher.cc
  DEPS longmap::core longmap::sensors
       opencv_core opencv_imgproc opencv_features2d opencv_video opencv_calib3d)

longmap_add_test(features_test
  brisk_describer_test.cc feature_tracker_test.cc grid_detector_test.cc klt_tracker_test.cc
  relative_pose_ransac_test.cc stereo_matcher_test.cc textured_scene.cc
  LIBS longmap::features opencv_imgproc)

longmap_add_test(sensors_test
  camera_test.cc fov_test.cc imu_test.cc pinhole_equidistant_test.cc pinhole_radtan_test.cc
  rig_test.cc
  LIBS longmap::sensors opencv_core opencv_calib3d)

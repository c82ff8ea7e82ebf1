longmap_add_test(io_test
  asl_dataset_test.cc asl_dataset_writer_test.cc calibration_test.cc euroc_calibration_test.cc
  kalibr_calibration_test.cc maplab_calibration_test.cc trajectory_test.cc
  LIBS longmap::io)

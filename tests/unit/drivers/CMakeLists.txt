# drivers/ tests: everything runs against fakes at the seams (fake_v4l2: the V4L2 system calls,
# fake_usb: libusb, core::ManualClock: time), never against hardware.
longmap_add_test(drivers_test
  clock_mapping_test.cc imu_merger_test.cc frame_synchronizer_test.cc
  LIBS longmap::drivers)

longmap_add_test(drivers_v4l2_test
  v4l2_camera_test.cc fake_v4l2.cc
  LIBS longmap::drivers_v4l2)

longmap_add_test(drivers_usb_imu_test
  motion_module_test.cc fisheye_event_matcher_test.cc fake_usb.cc
  LIBS longmap::drivers_usb_imu)

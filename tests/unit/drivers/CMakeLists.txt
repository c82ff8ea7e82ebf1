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

# drivers/replay: ASL folders and ROS1 bags written in the tests, and the recorder.
# rosbag_fixture.cc writes bags through the ROS1 message headers, which only build as C++17
# (drivers/replay/rosbag_reader.h).
longmap_add_test(drivers_replay_test
  playback_schedule_test.cc replay_source_test.cc rosbag_replay_test.cc dataset_recorder_test.cc
  replay_test_data.cc rosbag_fixture.cc
  LIBS longmap::drivers_replay longmap::drivers_record longmap_rosbag_storage)
set_source_files_properties(rosbag_fixture.cc PROPERTIES COMPILE_OPTIONS "-std=gnu++17")

# drivers/source_config.h (the source factory) and the rigs of config/sensors/ it reads.
longmap_add_test(drivers_factory_test source_config_test.cc sensor_config_test.cc replay_test_data.cc
  LIBS longmap::drivers_factory)
target_compile_definitions(drivers_factory_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# drivers/sim: the simulator as a live source, against fakes and against `longmap sim city`.
longmap_add_test(drivers_sim_test sim_source_test.cc replay_test_data.cc
  LIBS longmap::drivers_factory)
target_compile_definitions(drivers_sim_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# drivers/: sensor sources behind one interface (sensor_source.h). The hardware-free core (clock
# mapping, IMU merging, frame synchronization) is longmap_drivers; each backend is its own
# library so a consumer links only the system libraries it uses; longmap_drivers_factory (below)
# builds any of them from a config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

longmap_add_library(drivers
  SOURCES sensor_source.cc clock_mapping.cc imu_merger.cc frame_synchronizer.cc
  DEPS longmap::core longmap::sensors)

# V4L2 through raw system calls (v4l2/syscalls.h), not libv4l2: we convert formats ourselves.
longmap_add_library(drivers_v4l2
  SOURCES v4l2/syscalls.cc v4l2/pixel_format.cc v4l2/discovery.cc v4l2/v4l2_camera.cc
          v4l2/v4l2_source.cc
  DEPS longmap::drivers Threads::Threads)

longmap_add_library(drivers_usb_imu
  SOURCES usb_imu/motion_packet.cc usb_imu/hw_monitor.cc usb_imu/libusb_backend.cc
          usb_imu/motion_module_reader.cc usb_imu/zr300_imu_source.cc
          usb_imu/fisheye_event_matcher.cc
  DEPS longmap::drivers PkgConfig::LIBUSB Threads::Threads)

add_subdirectory(replay)  # ASL / ROS1-bag replay and the recorder
add_subdirectory(sim)  # the simulator as a live source

# The drivers' front, above every backend: the source factory (config -> source, source_config.h)
# and device discovery (devices.h). longmapd and the robot-side commands of `longmap` (record,
# devices) reach the backends through it.
longmap_add_library(drivers_factory
  SOURCES source_config.cc devices.cc
  DEPS longmap::drivers_replay longmap::drivers_v4l2 longmap::drivers_usb_imu longmap::drivers_sim
       longmap::io)

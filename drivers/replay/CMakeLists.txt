# drivers/replay: ASL-folder and ROS1-bag replay as a SensorSource (longmap_drivers_replay), and
# the recorder behind `longmap record` (longmap_drivers_record: the dataset-writing sink; the
# source it records comes from the source factory, ../source_config.h).

# ROS1 bags through Debian's librosbag-storage-dev (../shared/reference/rosbag.md). Its
# rosbag_storage.pc names pluginlib, which has no .pc file, and bag.h includes the ROS 2
# pluginlib headers one folder deeper: so the include folders and libraries are listed here.
# Debian packages: librosbag-storage-dev libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev
# pluginlib-dev libclass-loader-dev librcpputils-dev.
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h)
find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
find_path(CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader)
find_path(RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils)
find_path(AMENT_INDEX_CPP_INCLUDE_DIR ament_index_cpp/get_resource.hpp PATH_SUFFIXES ament_index_cpp)
set(_rosbag_libraries "")
foreach(_lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge boost_filesystem)
  find_library(ROSBAG_LIB_${_lib} ${_lib})
  list(APPEND _rosbag_libraries ${ROSBAG_LIB_${_lib}})
endforeach()
foreach(_var ROSBAG_INCLUDE_DIR SENSOR_MSGS_INCLUDE_DIR PLUGINLIB_INCLUDE_DIR CLASS_LOADER_INCLUDE_DIR
        RCPPUTILS_INCLUDE_DIR RCUTILS_INCLUDE_DIR AMENT_INDEX_CPP_INCLUDE_DIR
        ROSBAG_LIB_rosbag_storage ROSBAG_LIB_roscpp_serialization ROSBAG_LIB_rostime
        ROSBAG_LIB_cpp_common ROSBAG_LIB_console_bridge ROSBAG_LIB_boost_filesystem)
  if(NOT ${_var})
    message(FATAL_ERROR "drivers/replay: ${_var} not found; install the Debian packages "
            "librosbag-storage-dev libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev "
            "pluginlib-dev libclass-loader-dev librcpputils-dev")
  endif()
endforeach()
# Everything a translation unit needs to read or write bags; SYSTEM so that the ROS headers'
# warnings do not fail a -Werror build. Such a unit must be compiled as C++17 (below).
add_library(longmap_rosbag_storage INTERFACE)
target_include_directories(longmap_rosbag_storage SYSTEM INTERFACE
  ${ROSBAG_INCLUDE_DIR} ${SENSOR_MSGS_INCLUDE_DIR} ${PLUGINLIB_INCLUDE_DIR}
  ${CLASS_LOADER_INCLUDE_DIR} ${RCPPUTILS_INCLUDE_DIR} ${RCUTILS_INCLUDE_DIR}
  ${AMENT_INDEX_CPP_INCLUDE_DIR})
target_link_libraries(longmap_rosbag_storage INTERFACE ${_rosbag_libraries})

longmap_add_library(drivers_replay
  SOURCES replay_clock.cc playback_schedule.cc playback_source.cc asl_replay_data.cc rosbag_reader.cc rosbag_replay_data.cc
          replay_source.cc
  DEPS longmap::drivers longmap::io Threads::Threads)
target_link_libraries(longmap_drivers_replay PRIVATE longmap_rosbag_storage)
# The generated ROS1 message headers use std::allocator<void>::rebind, removed in C++20; the
# one file that includes them is built as C++17 (the last -std flag wins).
set_source_files_properties(rosbag_reader.cc PROPERTIES COMPILE_OPTIONS "-std=gnu++17")

longmap_add_library(drivers_record SOURCES dataset_recorder.cc DEPS longmap::drivers longmap::io)

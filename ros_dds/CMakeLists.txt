# ros_dds/: longmapd's output messages on Cyclone DDS, ROS 2-compatible. The types are generated
# from longmap_msgs.idl by idlc at build time, and dds_io.h is the C++ layer over them: longmapd
# writes through it and `longmap echo` reads through it, so both binaries link this library and
# neither reaches into the other's folder. The generated C is compiled here only: consumers see
# dds_io.h.
idlc_generate(TARGET longmap_msgs_idl FILES longmap_msgs.idl WARNINGS no-implicit-extensibility)

longmap_add_library(ros_dds SOURCES dds_io.cc DEPS longmap::core CycloneDDS::ddsc Eigen3::Eigen)
target_link_libraries(longmap_ros_dds PRIVATE longmap_msgs_idl)
# The generated header is included as "ros_dds/longmap_msgs.h".
target_include_directories(longmap_ros_dds PRIVATE ${PROJECT_BINARY_DIR})

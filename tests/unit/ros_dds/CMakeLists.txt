# ros_dds/ tests: a writer and a reader of each topic over loopback DDS (config/cyclonedds.xml).
longmap_add_test(ros_dds_test dds_io_test.cc LIBS longmap::ros_dds)
target_compile_definitions(ros_dds_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

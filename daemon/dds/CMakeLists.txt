# The DDS output types, generated from longmap_msgs.idl by idlc at build time, and the C++ layer
# over them (dds_io.h). The generated C is compiled here only: consumers see dds_io.h.
idlc_generate(TARGET longmap_msgs_idl FILES longmap_msgs.idl WARNINGS no-implicit-extensibility)

longmap_add_library(dds SOURCES dds_io.cc DEPS longmap::core CycloneDDS::ddsc Eigen3::Eigen)
target_link_libraries(longmap_dds PRIVATE longmap_msgs_idl)
# The generated header is included as "daemon/dds/longmap_msgs.h".
target_include_directories(longmap_dds PRIVATE ${PROJECT_BINARY_DIR})

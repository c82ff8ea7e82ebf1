# Unit tests mirror the source tree: one folder per library.
add_subdirectory(core)
add_subdirectory(sensors)
add_subdirectory(io)
add_subdirectory(map)
add_subdirectory(eval)
add_subdirectory(drivers)

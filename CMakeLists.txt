cmake_minimum_required(VERSION 3.25)
project(longmap VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the daemon's latency and the mapper's throughput are only meaningful there.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "" FORCE)

option(LONGMAP_WERROR "Treat warnings as errors (on in CI)" OFF)
option(LONGMAP_ASAN "Build with AddressSanitizer" OFF)
option(LONGMAP_UBSAN "Build with UndefinedBehaviorSanitizer" OFF)
option(LONGMAP_TSAN "Build with ThreadSanitizer" OFF)
option(LONGMAP_BUILD_TESTS "Build unit and integration tests" ON)
option(LONGMAP_BUILD_BENCHMARKS "Build benchmarks" ON)

if(LONGMAP_ASAN AND LONGMAP_TSAN)
  message(FATAL_ERROR "LONGMAP_ASAN and LONGMAP_TSAN cannot be combined")
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d video calib3d)
find_package(Ceres 2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# longmapd (daemon/): iceoryx for the threads' topics, libsystemd for sd_notify; Cyclone DDS for
# the outputs (ros_dds/, also read by `longmap echo`; its idlc-generated types are C, hence the
# language).
enable_language(C)
find_package(iceoryx_posh CONFIG REQUIRED)
find_package(CycloneDDS CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# Compile options shared by every longmap target, kept out of CMAKE_CXX_FLAGS on purpose.
add_library(longmap_build_options INTERFACE)
target_compile_features(longmap_build_options INTERFACE cxx_std_20)
target_compile_options(longmap_build_options INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${LONGMAP_WERROR}>:-Werror>)
set(_longmap_sanitizers "")
if(LONGMAP_ASAN)
  list(APPEND _longmap_sanitizers address)
endif()
if(LONGMAP_UBSAN)
  list(APPEND _longmap_sanitizers undefined)
endif()
if(LONGMAP_TSAN)
  list(APPEND _longmap_sanitizers thread)
endif()
if(_longmap_sanitizers)
  list(JOIN _longmap_sanitizers "," _longmap_sanitize_flag)
  target_compile_options(longmap_build_options INTERFACE -fsanitize=${_longmap_sanitize_flag}
                         -fno-omit-frame-pointer)
  target_link_options(longmap_build_options INTERFACE -fsanitize=${_longmap_sanitize_flag})
endif()

# longmap_add_library(<folder> SOURCES ... DEPS ...): one library per folder of shared/, named
# longmap_<folder> with alias longmap::<folder>. Include paths are rooted at the repository so that
# every include names its folder: #include "shared/core/se3.h".
function(longmap_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(longmap_${name} ${ARG_SOURCES})
  add_library(longmap::${name} ALIAS longmap_${name})
  target_include_directories(longmap_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(longmap_${name} PUBLIC longmap_build_options ${ARG_DEPS})
endfunction()

add_subdirectory(shared)
add_subdirectory(ros_dds)
add_subdirectory(drivers)
add_subdirectory(mapper)
add_subdirectory(daemon)
add_subdirectory(systemd)

if(LONGMAP_BUILD_TESTS OR LONGMAP_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()

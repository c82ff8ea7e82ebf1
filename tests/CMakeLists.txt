find_package(GTest REQUIRED)

# Test helpers (Jacobian checker, pose matchers); production libraries never link this.
add_library(longmap_testing testing/cli_test.cc testing/jacobian_check.cc testing/pose_matchers.cc)
target_include_directories(longmap_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(longmap_testing PUBLIC longmap::core GTest::gtest nlohmann_json::nlohmann_json)

# longmap_add_test(<name> <source>... LIBS <libs>): one gtest binary, registered with ctest per case.
include(GoogleTest)
function(longmap_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE longmap_testing GTest::gtest_main ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "LONGMAP_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endfunction()

if(LONGMAP_BUILD_TESTS)
  add_subdirectory(unit)
  add_subdirectory(integration)
endif()
if(LONGMAP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

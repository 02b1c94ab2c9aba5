find_package(GTest REQUIRED)
include(GoogleTest)

add_library(cforb_testing STATIC testing/test_data.cc)
target_link_libraries(cforb_testing PUBLIC GTest::gtest Eigen3::Eigen)
target_include_directories(cforb_testing PUBLIC ${PROJECT_SOURCE_DIR})

# cforb_add_test(name SOURCES a_test.cc ... LIBS cforb ...): one executable per unit, discovered by ctest.
function(cforb_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} cforb_testing GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "CFORB_TOOLS_DIR=${CMAKE_BINARY_DIR}/tools;CFORB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(synth)
add_subdirectory(features)
add_subdirectory(solvers)
add_subdirectory(odometry)
add_subdirectory(cli)

find_package(GTest REQUIRED)
include(GoogleTest)

add_library(cforb_testing STATIC testing/test_data.cc)
target_link_libraries(cforb_testing PUBLIC GTest::gtest Eigen3::Eigen)
target_include_directories(cforb_testing PUBLIC ${PROJECT_SOURCE_DIR})

# cforb_add_test(name SOURCES a_test.cc ... LIBS cforb ...): one executable per unit, discovered by ctest.
# SLOW marks a test that takes minutes: it gets a 15-minute timeout and the label `slow`, which the sanitizer
# pass of scripts/test.sh leaves out.
function(cforb_add_test name)
  cmake_parse_arguments(ARG "SLOW" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} cforb_testing GTest::gtest_main)
  set(extra_properties)
  if(ARG_SLOW)
    set(extra_properties LABELS slow TIMEOUT 900)
  endif()
  # ENVIRONMENT last: gtest_discover_tests flattens its "a;b" value into the property list.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES ${extra_properties}
    ENVIRONMENT "CFORB_TOOLS_DIR=${CMAKE_BINARY_DIR}/tools;CFORB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(synth)
add_subdirectory(features)
add_subdirectory(solvers)
add_subdirectory(odometry)
add_subdirectory(cli)
add_subdirectory(cluster)

find_package(GTest REQUIRED)
include(GoogleTest)

add_library(cforb_testing STATIC testing/test_data.cc)
target_link_libraries(cforb_testing PUBLIC GTest::gtest Eigen3::Eigen)
target_include_directories(cforb_testing PUBLIC ${PROJECT_SOURCE_DIR})

# Every test process shares the synthetic worlds' textures through this on-disk cache (cforb/synth/texture.h)
# instead of drawing them again (about 1 s of CPU per world).
set(CFORB_TEXTURE_CACHE_DIR ${CMAKE_BINARY_DIR}/texture_cache CACHE PATH "synthetic texture cache of the tests")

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
  # ENVIRONMENT last: gtest_discover_tests flattens its "a;b" value into the property list (CMake 3.25), so only
  # its first entry reaches the test; the texture cache goes in a one-entry ENVIRONMENT_MODIFICATION instead.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES ${extra_properties}
    ENVIRONMENT_MODIFICATION "CFORB_TEXTURE_CACHE_DIR=set:${CFORB_TEXTURE_CACHE_DIR}"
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

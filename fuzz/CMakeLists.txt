# libFuzzer targets for the text parsers (scripts/fuzz.sh builds and runs them). Needs clang.
#
# The parsers are compiled here once more, with coverage instrumentation, instead of linking the whole `cforb`
# library: they only need Eigen (and OpenCV's headers, through stereo_sequence.h), so the fuzz build stays small and
# every parser line is instrumented.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CFORB_BUILD_FUZZERS needs clang (configure with CC=clang CXX=clang++)")
endif()

set(CFORB_FUZZ_SANITIZERS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_library(cforb_fuzz_parsers STATIC
  ${PROJECT_SOURCE_DIR}/cforb/io/error.cc
  ${PROJECT_SOURCE_DIR}/cforb/io/text_file.cc
  ${PROJECT_SOURCE_DIR}/cforb/io/trajectory_io.cc
  ${PROJECT_SOURCE_DIR}/cforb/io/kitti_calib.cc
  ${PROJECT_SOURCE_DIR}/cforb/io/tsukuba.cc)
target_include_directories(cforb_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cforb_fuzz_parsers PUBLIC Eigen3::Eigen)
target_compile_options(cforb_fuzz_parsers PUBLIC ${CFORB_FUZZ_SANITIZERS})
target_link_options(cforb_fuzz_parsers PUBLIC -fsanitize=address,undefined)

add_custom_target(cforb_fuzzers)
foreach(name kitti_calib kitti_poses times tum tsukuba_track)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE cforb_fuzz_parsers)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(cforb_fuzzers fuzz_${name})
endforeach()

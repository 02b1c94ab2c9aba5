cmake_minimum_required(VERSION 3.25)
project(CFORB VERSION 0.1.0 LANGUAGES CXX)

# Release with -O3 unless the user asks otherwise: VO accuracy work is measured on optimised builds.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "" FORCE)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CFORB_NATIVE "Compile with -march=native (binaries then only run on this CPU)" OFF)
option(CFORB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CFORB_BUILD_TOOLS "Build the command-line tools" ON)
option(CFORB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(CFORB_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(CFORB_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(CFORB_BUILD_PYTHON "Build the cforb Python module when pybind11 is found" ON)

if(CFORB_NATIVE)
  add_compile_options(-march=native)
endif()
if(CFORB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Eigen turns its glibc "malloc is already aligned" shortcut off under ASan and switches to its own aligned
  # allocator, while Debian's libceres keeps the shortcut: an Eigen object allocated inside libceres and freed in
  # our code (ceres::GradientChecker's results) then reads outside its block. Keep both sides on plain malloc.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

include(GNUInstallDirs)
add_subdirectory(solvers)
add_subdirectory(cforb)
if(CFORB_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(CFORB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(CFORB_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(CFORB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Not in sanitizer or fuzzer trees: an instrumented module cannot be loaded by an uninstrumented interpreter.
if(CFORB_BUILD_PYTHON AND NOT CFORB_SANITIZE AND NOT CFORB_BUILD_FUZZERS)
  # Debian's pybind11 and numpy belong to /usr/bin/python3; a pyenv or venv python earlier on PATH would build a
  # module that cannot import numpy. -DPython_EXECUTABLE=... picks another interpreter.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    set(CFORB_PYTHON_INSTALL_DIR
      ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
      CACHE STRING "Where cmake --install puts the cforb Python package, relative to the prefix")
    set(CFORB_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 or the Python headers not found: the cforb Python module is not built")
  endif()
endif()

# Installed package: find_package(CFORB) gives CFORB::solvers and CFORB::cforb.
include(CMakePackageConfigHelpers)
install(EXPORT CFORBTargets NAMESPACE CFORB:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/CFORB)
configure_package_config_file(cmake/CFORBConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/CFORBConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/CFORB)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/CFORBConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/CFORBConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/CFORBConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/CFORB)

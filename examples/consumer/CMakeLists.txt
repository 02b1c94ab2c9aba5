# A separate project using an installed CFORB: proves find_package(CFORB) and the exported targets work.
cmake_minimum_required(VERSION 3.25)
project(cforb_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(CFORB 0.1 REQUIRED)
add_executable(cforb_consumer main.cc)
target_link_libraries(cforb_consumer PRIVATE CFORB::cforb)
# The solvers alone, without OpenCV: what a researcher with another frontend links.
add_executable(cforb_solvers_consumer solvers_only.cc)
target_link_libraries(cforb_solvers_consumer PRIVATE CFORB::solvers)

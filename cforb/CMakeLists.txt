# Frontend, pipeline, dataset IO, synthetic world, evaluation. Each sub-folder adds its sources.
add_library(cforb)
add_library(CFORB::cforb ALIAS cforb)
set_target_properties(cforb PROPERTIES EXPORT_NAME cforb)
target_include_directories(cforb PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/CFORB>)
target_link_libraries(cforb PUBLIC cforb_solvers opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d
  Eigen3::Eigen glog::glog Threads::Threads)
add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(synth)
add_subdirectory(features)
add_subdirectory(odometry)
install(TARGETS cforb EXPORT CFORBTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/CFORB/cforb FILES_MATCHING PATTERN "*.h")

# Pose solvers: Eigen, Ceres and glog only. Never link or include OpenCV here.
add_library(cforb_solvers
  ceres_ransac.cc
  disparity_offset.cc
  gauss_newton_ransac.cc
  pose_solver.cc
  ransac.cc
  sliding_window_ba.cc
  stereo_geometry.cc
  window_lm.cc
)
add_library(CFORB::solvers ALIAS cforb_solvers)
set_target_properties(cforb_solvers PROPERTIES EXPORT_NAME solvers)
target_include_directories(cforb_solvers PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/CFORB>)
target_link_libraries(cforb_solvers PUBLIC Eigen3::Eigen Ceres::ceres glog::glog)
install(TARGETS cforb_solvers EXPORT CFORBTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/CFORB/solvers FILES_MATCHING PATTERN "*.h")

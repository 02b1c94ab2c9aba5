# Solver tests link cforb_solvers only (never cforb): building them proves the solvers need no OpenCV.
get_target_property(_cforb_solvers_libs cforb_solvers LINK_LIBRARIES)
get_target_property(_cforb_solvers_interface cforb_solvers INTERFACE_LINK_LIBRARIES)
foreach(_lib IN LISTS _cforb_solvers_libs _cforb_solvers_interface)
  if(_lib MATCHES "[Oo]pen[Cc][Vv]|opencv_")
    message(FATAL_ERROR "cforb_solvers must not link OpenCV, but links ${_lib}")
  endif()
endforeach()

add_library(cforb_solvers_synthetic STATIC synthetic_stereo.cc)
target_link_libraries(cforb_solvers_synthetic PUBLIC cforb_solvers)

cforb_add_test(solvers_geometry_test SOURCES stereo_geometry_test.cc LIBS cforb_solvers_synthetic cforb_solvers)
cforb_add_test(pose_solvers_test SOURCES pose_solvers_test.cc LIBS cforb_solvers_synthetic cforb_solvers)
cforb_add_test(solvers_reprojection_cost_test SOURCES stereo_reprojection_cost_test.cc LIBS cforb_solvers)
cforb_add_test(sliding_window_ba_test SOURCES sliding_window_ba_test.cc LIBS cforb_solvers_synthetic cforb_solvers)
cforb_add_test(solvers_ceres_ransac_test SOURCES ceres_ransac_test.cc LIBS cforb_solvers_synthetic cforb_solvers)
cforb_add_test(solvers_window_lm_test SOURCES window_lm_test.cc LIBS cforb_solvers_synthetic cforb_solvers)
cforb_add_test(solvers_disparity_offset_test SOURCES disparity_offset_test.cc LIBS cforb_solvers_synthetic cforb_solvers)

target_sources(cforb PRIVATE
  error.cc
  text_file.cc
  trajectory_io.cc
  kitti_calib.cc
  tsukuba.cc
  stereo_sequence.cc
  rectification.cc
  calibration_file.cc
  raw_datasets.cc
)
# Raw (unrectified) datasets: OpenCV's rectification and yaml-cpp for EuRoC / Kalibr YAML (docs/datasets.md).
target_link_libraries(cforb PRIVATE opencv_calib3d yaml-cpp)

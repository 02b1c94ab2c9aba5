target_sources(cforb PRIVATE
  error.cc
  text_file.cc
  trajectory_io.cc
  kitti_calib.cc
  tsukuba.cc
  stereo_sequence.cc
)

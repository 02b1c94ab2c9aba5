target_sources(cforb PRIVATE
  stereo_odometry.cc
)

target_sources(cforb PRIVATE
  builder.cc
  indoor_world.cc
  scene.cc
  street_world.cc
  synthetic_world.cc
  texture.cc
)
target_sources(cforb PRIVATE synthetic_sequence.cc)  # StereoSequence adapter (lead)
target_sources(cforb PRIVATE euroc_layout.cc)  # unrectified EuRoC-layout writer (issue 11)

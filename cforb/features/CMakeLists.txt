target_sources(cforb PRIVATE
  bucketing.cc
  circular_matcher.cc
  feature_extractor.cc
  feature_grid.cc
  stereo_frontend.cc
  stereo_matcher.cc
)
target_sources(cforb PRIVATE freak.cc)

target_sources(cforb PRIVATE
  bucketing.cc
  circular_matcher.cc
  feature_extractor.cc
  fast9.cc
  feature_grid.cc
  orb_corners.cc
  stereo_frontend.cc
  stereo_matcher.cc
  worker.cc
)
target_sources(cforb PRIVATE freak.cc)
# The Harris ranking must match OpenCV's build bit for bit, and FREAK's box means the portable build's, also under
# CFORB_NATIVE (see orb_corners.cc, freak.cc).
set_source_files_properties(orb_corners.cc freak.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

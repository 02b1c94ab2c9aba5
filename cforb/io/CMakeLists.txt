target_sources(cforb PRIVATE
  error.cc
)

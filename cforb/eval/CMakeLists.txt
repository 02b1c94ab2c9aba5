target_sources(cforb PRIVATE
)

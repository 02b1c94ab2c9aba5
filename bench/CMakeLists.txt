# Google Benchmark programs: speed lives here, never in tests.
function(cforb_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cforb benchmark::benchmark)
endfunction()

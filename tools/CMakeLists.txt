# Command-line tools: the only place gflags lives.
function(cforb_add_tool name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cforb gflags)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

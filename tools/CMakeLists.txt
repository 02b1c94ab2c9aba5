# Command-line tools: the only place gflags lives.
# --help / --helpshort of every tool (tool_help.h): its own flags first, grouped, glog's behind --helpfull.
add_library(cforb_tool_help STATIC tool_help.cc)
target_include_directories(cforb_tool_help PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cforb_tool_help PUBLIC gflags)
function(cforb_add_tool name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cforb gflags cforb_tool_help)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
# What cforb_run, cforb_compare and cforb_bias share, compiled once. An OBJECT library (not a static one) so every
# object is linked: run_flags.cc is only reached through its flags' static registration.
add_library(cforb_run_common OBJECT
  run_flags.cc        # the shared flags: names, defaults, help texts
  run_config.cc       # those flags turned into a checked RunConfig
  open_datasets.cc    # KITTI / Tsukuba / cached synthetic sequences of a RunConfig
  batch_runner.cc     # StereoOdometry over the sequences, several at a time
  result_writers.cc   # per-frame rows, evaluation reports, plots
)
target_link_libraries(cforb_run_common PRIVATE cforb gflags)
cforb_add_tool(cforb_train_freak cforb_train_freak.cc)
cforb_add_tool(cforb_eval cforb_eval.cc)
cforb_add_tool(cforb_run cforb_run.cc)
cforb_add_tool(cforb_compare cforb_compare.cc)
cforb_add_tool(cforb_synth cforb_synth.cc)
cforb_add_tool(cforb_bias cforb_bias.cc)
# Grid expansion, the job manifest and the pooled table of cforb_sweep: no gflags, unit-tested on its own.
add_library(cforb_sweep_grid STATIC sweep_grid.cc)
target_link_libraries(cforb_sweep_grid PUBLIC cforb)
target_include_directories(cforb_sweep_grid PUBLIC ${PROJECT_SOURCE_DIR})
cforb_add_tool(cforb_sweep cforb_sweep.cc)
target_link_libraries(cforb_sweep PRIVATE cforb_sweep_grid)
foreach(tool cforb_run cforb_compare cforb_bias cforb_sweep)
  target_link_libraries(${tool} PRIVATE cforb_run_common)
endforeach()

# Tests of cli; add one cforb_add_test() per unit.
# reliability: the bad-input matrix and the determinism check run the real tools from CFORB_TOOLS_DIR.
cforb_add_test(bad_input_test SOURCES bad_input_test.cc LIBS cforb)
foreach(tool cforb_run cforb_eval cforb_synth)
  if(TARGET ${tool})
    add_dependencies(bad_input_test ${tool})
  endif()
endforeach()
cforb_add_test(determinism_test SOURCES determinism_test.cc LIBS cforb)
if(TARGET cforb_run)
  add_dependencies(determinism_test cforb_run)
endif()
# pipeline: cforb_run / cforb_compare end to end on a tiny synthetic sequence, and bad flag values.
cforb_add_test(pipeline_cli_test SOURCES pipeline_cli_test.cc LIBS cforb)
foreach(tool cforb_run cforb_compare cforb_synth cforb_bias)
  if(TARGET ${tool})
    add_dependencies(pipeline_cli_test ${tool})
  endif()
endforeach()
# issue 9's guard: the 1,000-frame hard synthetic street with the official lengths (renders for about a minute).
cforb_add_test(hard_street_guard_test SLOW SOURCES hard_street_guard_test.cc LIBS cforb)
target_compile_definitions(hard_street_guard_test PRIVATE CFORB_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
if(TARGET cforb_run)
  add_dependencies(hard_street_guard_test cforb_run)
endif()
# issue 11: --dataset=euroc / --dataset=folder through cforb_run on a tiny hand-made EuRoC folder.
cforb_add_test(raw_dataset_cli_test SOURCES raw_dataset_cli_test.cc LIBS cforb)
if(TARGET cforb_run)
  add_dependencies(raw_dataset_cli_test cforb_run)
endif()

# issue 14: killed, interrupted and starved runs (SIGKILL/SIGINT/SIGTERM, a full tmpfs, read-only folders) and the
# resumable mode; real frames dropped, a stuck camera and swapped cameras.
cforb_add_test(faults_test SOURCES faults_test.cc LIBS cforb)
if(TARGET cforb_run)
  add_dependencies(faults_test cforb_run)
endif()

# sweep: cforb_sweep's grid expansion, job manifest and pooling (tools/sweep_grid.cc).
cforb_add_test(sweep_grid_test SOURCES sweep_grid_test.cc LIBS cforb_sweep_grid)
# sweep: cforb_sweep's bad flags and a collection over an unfinished job.
cforb_add_test(sweep_cli_test SOURCES sweep_cli_test.cc LIBS cforb)
foreach(tool cforb_sweep cforb_run)
  if(TARGET ${tool})
    add_dependencies(sweep_cli_test ${tool})
  endif()
endforeach()

# --help / --helpshort of every tool: own flags first, grouped, with defaults; logging behind --helpfull.
cforb_add_test(help_test SOURCES help_test.cc LIBS cforb)
foreach(tool cforb_run cforb_compare cforb_bias cforb_eval cforb_synth cforb_sweep cforb_train_freak)
  if(TARGET ${tool})
    add_dependencies(help_test ${tool})
  endif()
endforeach()

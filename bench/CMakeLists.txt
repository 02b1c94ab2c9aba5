# Google Benchmark programs: speed lives here, never in tests.
function(cforb_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cforb benchmark::benchmark)
endfunction()
# Solvers: linked against cforb_solvers only (no OpenCV), with the solver tests' synthetic problems.
add_executable(solvers_bench solvers_bench.cc ${PROJECT_SOURCE_DIR}/tests/solvers/synthetic_stereo.cc)
target_link_libraries(solvers_bench PRIVATE cforb_solvers benchmark::benchmark)
cforb_add_benchmark(frontend_bench frontend_bench.cc)
cforb_add_benchmark(freak_bench freak_bench.cc)
cforb_add_benchmark(synth_bench synth_bench.cc)
cforb_add_benchmark(rectify_bench rectify_bench.cc)
cforb_add_benchmark(cost_curve_bench cost_curve_bench.cc)

# The cluster path (issue 12): cforb_sweep's job list on a throwaway local Slurm cluster and under GNU parallel,
# compared byte for byte with the local run. Needs root and the Debian packages slurm-wlm, munge and parallel
# (scripts/install_deps.sh); fails, never skips, without them. About a minute; every step inside is bounded, so
# a hang fails long before the timeout, with the daemons stopped.
add_test(NAME cluster_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster_sweep_test.sh)
set_tests_properties(cluster_sweep PROPERTIES LABELS cluster TIMEOUT 900
  ENVIRONMENT "CFORB_TOOLS_DIR=${CMAKE_BINARY_DIR}/tools;CFORB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

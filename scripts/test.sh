#!/usr/bin/env bash
# The README's test command (and exactly what .ci/run calls): installs the Debian packages, builds, runs the whole
# suite. Steps, all on by default (STEPS=unit,consumer to pick):
#   unit      build (Release) and run every GoogleTest test and the Python binding tests (ctest -L python) through
#             ctest; fails when the Python module was not built
#   consumer  cmake --install, then configure, build and run examples/consumer against the installed package
#   asan      rebuild with -fsanitize=address,undefined, run the unit tests and one short real-data run
#   fuzz      build the libFuzzer targets with clang and run each for FUZZ_SECONDS (default 30)
# Real-data tests read CFORB_DATA_DIR (default: ../shared/data beside the checkout). They skip when it is absent,
# unless CFORB_REQUIRE_DATA=1 (set by .ci/run), where they fail.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
STEPS=${STEPS:-unit,consumer,asan,fuzz}
JOBS=${JOBS:-2}
if [ -z "${CFORB_DATA_DIR:-}" ] && [ -d "$ROOT/../shared/data/kitti" ]; then
  CFORB_DATA_DIR=$(cd "$ROOT/../shared/data" && pwd)
fi
export CFORB_DATA_DIR=${CFORB_DATA_DIR:-}
if [ "${CFORB_REQUIRE_DATA:-0}" = 1 ] && [ ! -d "$CFORB_DATA_DIR/kitti" ]; then
  echo "error: CFORB_REQUIRE_DATA=1 but the shared data is missing (CFORB_DATA_DIR='$CFORB_DATA_DIR')" >&2
  exit 1
fi
has_step() { [[ ",$STEPS," == *",$1,"* ]]; }
section() { echo; echo "=== $1 ($(date +%T))"; }

bash scripts/install_deps.sh

if has_step unit || has_step consumer; then
  section "build"
  BUILD_DIR=build bash scripts/build.sh
fi

if has_step unit; then
  section "unit tests"
  # The Python tests are one ctest entry; without pybind11 it would silently be missing, so insist on it here.
  # (Captured, not piped into grep -q: under pipefail an early grep exit could fail ctest with SIGPIPE.)
  python_tests=$(ctest --test-dir build -N -L python)
  if [[ "$python_tests" != *python_bindings* ]]; then
    echo "error: the Python module was not built (pybind11-dev / python3-dev missing? see build/configure.log)" >&2
    exit 1
  fi
  ctest --test-dir build -j "$JOBS" --output-on-failure --timeout 300
fi

if has_step consumer; then
  section "installed package consumer"
  rm -rf build/install build/consumer
  cmake --install build --prefix "$ROOT/build/install" >/dev/null
  cmake -S examples/consumer -B build/consumer -G Ninja -DCMAKE_PREFIX_PATH="$ROOT/build/install" >/dev/null
  cmake --build build/consumer -j "$JOBS"
  ./build/consumer/cforb_consumer
  ./build/consumer/cforb_solvers_consumer
  # The installed Python package, imported from the prefix alone (no build tree on the path).
  site_packages=$(find "$ROOT/build/install" -type d -name site-packages -print -quit)
  python_bin=$(grep -m1 '^CFORB_PYTHON_EXECUTABLE:' build/CMakeCache.txt | cut -d= -f2)
  (cd /tmp && PYTHONPATH="$site_packages" "$python_bin" -c \
    'import cforb; print("installed python package:", cforb.__file__, cforb.StereoOdometryOptions().solver)')
fi

if has_step asan; then
  section "sanitizers (address, undefined)"
  # -O1 -g1, not RelWithDebInfo's -O2 -g: the sanitizer build was 12 of CI's 29 minutes, and -O1 (what the ASan
  # docs recommend) with line tables and function names (enough for the sanitizers' stack traces) compiles about
  # twice as fast (disparity_offset.cc: 21 s against 45 s of CPU).
  BUILD_DIR=build-asan bash scripts/build.sh -DCFORB_SANITIZE=ON -DCFORB_BUILD_BENCHMARKS=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # The local-cluster test (label cluster) drives the same tools through Slurm and GNU parallel; the unit step
  # runs it, and under the sanitizers it would only repeat that, several times slower.
  ctest --test-dir build-asan -j "$JOBS" --output-on-failure --timeout 900 -LE "slow|cluster"
  bash scripts/smoke_run.sh build-asan
fi

if has_step fuzz; then
  section "fuzzing"
  bash scripts/fuzz.sh "${FUZZ_SECONDS:-30}"
fi
section "all steps passed: $STEPS"

#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UndefinedBehaviorSanitizer (DMS_SANITIZE=ON) in its
# own build directory and runs the default test suite (ctest -LE heavy) so that any sanitizer
# report (memory error, leak, undefined behaviour) fails the test that triggered it.
# Extra arguments go to ctest (e.g. -R test_parser). Environment:
#   DMS_ASAN_BUILD_DIR  build directory (default build-asan)
#   DMS_JOBS            parallel jobs (default: nproc)
#   DMS_SANITIZE_TESTS  space-separated test executables to build and run instead of the
#                       whole suite (e.g. "test_parser test_ply"); "all" (default) = everything.
#                       .ci/run uses a subset when the full ASan build would not fit CI's time.
#   DMS_SANITIZE_EXCLUDE  ctest -E regex of tests to leave out (built, not run), e.g. a test that
#                       is known to be too slow under the sanitizers; default: none.
#   DMS_TEST_SCALE      passed through; tests that honour it shrink their problem sizes
#                       (default 0.25 here, i.e. quarter-size scenes under the sanitizers)
# Assumes the packages of scripts/install-deps.sh are installed (scripts/test.sh does that).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DMS_ASAN_BUILD_DIR:-build-asan}
jobs=${DMS_JOBS:-$(nproc)}

t0=$(date +%s)
# -O1 -g1 (line tables): sanitizer reports keep file:line stacks, and the build, which is most of
# this step, is about 1.7x faster than at -O2 -g (a CGAL-heavy file: 73 s against 125 s). The
# install consumer test is skipped (it re-installs into a prefix; nothing sanitizer-specific).
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DDMS_SANITIZE=ON \
  -DDMS_BUILD_BENCHMARKS=OFF -DDMS_BUILD_EXAMPLES=OFF ${DMS_CMAKE_ARGS:-} >/dev/null
tests=${DMS_SANITIZE_TESTS:-all}
if [ "$tests" = all ]; then
  cmake --build "$build" -j "$jobs"
  select=()
else
  # shellcheck disable=SC2086
  cmake --build "$build" -j "$jobs" --target $tests
  select=(-R "^($(echo $tests | tr ' ' '|'))\$")
fi
if [ -n "${DMS_SANITIZE_EXCLUDE:-}" ]; then select+=(-E "$DMS_SANITIZE_EXCLUDE"); fi
t1=$(date +%s)

# Any report is fatal: halt_on_error + a non-zero exit code make ctest mark the test failed.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:exitcode=23:detect_leaks=1:\
detect_stack_use_after_return=0:strict_string_checks=1:check_initialization_order=1:\
detect_odr_violation=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="exitcode=23${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=24${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export DMS_TEST_SCALE=${DMS_TEST_SCALE:-0.25}

ctest --test-dir "$build" --output-on-failure -j "$jobs" -LE "heavy|install" "${select[@]}" "$@"
t2=$(date +%s)
echo "test-sanitize.sh: configure+build $((t1 - t0)) s, tests $((t2 - t1)) s"

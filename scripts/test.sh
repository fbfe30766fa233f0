#!/usr/bin/env bash
# README quick start, command 2: install dependencies, build (Release) and run the whole default
# test suite. Extra arguments go to ctest (e.g. -L heavy). Set DMS_BUILD_DIR to choose the build
# directory (default: build).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DMS_BUILD_DIR:-build}
jobs=${DMS_JOBS:-$(nproc)}

t0=$(date +%s)
bash scripts/install-deps.sh
t1=$(date +%s)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release ${DMS_CMAKE_ARGS:-}
cmake --build "$build" -j "$jobs"
t2=$(date +%s)
ctest --test-dir "$build" --output-on-failure -j "$jobs" -LE heavy "$@"
t3=$(date +%s)
echo "test.sh: install $((t1 - t0)) s, configure+build $((t2 - t1)) s, tests $((t3 - t2)) s"

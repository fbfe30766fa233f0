#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for SECONDS (default 60),
# seeded with the project's scenes, PLY files, bad-input cases, the tiny images in fuzz/corpus/
# and every kept crasher in fuzz/regressions/<target>/. Crashers are written to fuzz/artifacts/;
# exit status is non-zero if any target found one.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (targets: scene_parser ply image; default all)
# Environment: DMS_FUZZ_BUILD_DIR (default build-fuzz), DMS_FUZZ_CORPUS (keep the grown corpus
# in this directory instead of a temporary one), DMS_JOBS (build jobs, default nproc),
# DMS_FUZZ_RUNS (if set: a reproducible run of exactly this many inputs per target with a fixed
# seed, instead of SECONDS; CI uses it so that a green run here is a green run there).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scene_parser ply image)
build=${DMS_FUZZ_BUILD_DIR:-build-fuzz}

t0=$(date +%s)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_COMPILER=clang -DDMS_BUILD_FUZZERS=ON -DDMS_SANITIZE=ON -DDMS_BUILD_TESTS=OFF \
  -DDMS_BUILD_APPS=OFF -DDMS_BUILD_BENCHMARKS=OFF -DDMS_BUILD_EXAMPLES=OFF >/dev/null
cmake --build "$build" -j "${DMS_JOBS:-$(nproc)}" --target "${targets[@]/#/fuzz_}"
t1=$(date +%s)
echo "fuzz.sh: build $((t1 - t0)) s"

if [ -n "${DMS_FUZZ_CORPUS:-}" ]; then
  corpus=$DMS_FUZZ_CORPUS
else
  corpus=$(mktemp -d)
  trap 'rm -rf "$corpus"' EXIT
fi
mkdir -p "$corpus/scene_parser" "$corpus/ply" "$corpus/image" "$corpus/logs" fuzz/artifacts
find data tests -name '*.pbrt' -size -64k -exec cp {} "$corpus/scene_parser/" \; 2>/dev/null || true
find data tests \( -name '*.ply' -o -name '*.ply.gz' \) -size -256k -exec cp {} "$corpus/ply/" \; 2>/dev/null || true
for t in scene_parser ply image; do
  for d in fuzz/corpus/$t fuzz/regressions/$t; do
    [ -d "$d" ] && cp "$d"/* "$corpus/$t/" 2>/dev/null || true
  done
done

status=0
for name in "${targets[@]}"; do
  log="$corpus/logs/$name.log"
  what="${seconds}s"; [ -n "${DMS_FUZZ_RUNS:-}" ] && what="$DMS_FUZZ_RUNS inputs (seed 1)"
  echo "fuzz.sh: fuzz_$name for $what ($(ls "$corpus/$name" | wc -l) seed files)"
  rc=0
  if [ -n "${DMS_FUZZ_RUNS:-}" ]; then budget=(-runs="$DMS_FUZZ_RUNS" -seed=1); else budget=(-max_total_time="$seconds"); fi
  # detect_leaks stays on: a leak on an error path is a bug too.
  ASAN_OPTIONS="detect_leaks=1:${ASAN_OPTIONS:-}" \
  "$build/fuzz/fuzz_$name" "${budget[@]}" -max_len=65536 -timeout=10 \
    -rss_limit_mb=2048 -artifact_prefix=fuzz/artifacts/"$name"- -print_final_stats=1 \
    "$corpus/$name" >"$log" 2>&1 </dev/null || rc=$?
  grep -E "^(stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb)|#[0-9]+[[:space:]]+DONE|ERROR|SUMMARY" "$log" || true
  if [ $rc -ne 0 ]; then
    echo "fuzz.sh: fuzz_$name FAILED (exit $rc); crasher in fuzz/artifacts/$name-*"
    tail -40 "$log"; status=1
  fi
done
exit $status

#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for SECONDS (default 60),
# seeded with the project's scenes, PLY files and bad-input cases. Crashers are written to
# fuzz/artifacts/; exit status is non-zero if any target found one.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=${DMS_FUZZ_BUILD_DIR:-build-fuzz}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DDMS_BUILD_FUZZERS=ON -DDMS_SANITIZE=ON -DDMS_BUILD_TESTS=OFF -DDMS_BUILD_APPS=OFF \
  -DDMS_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target fuzz_scene_parser fuzz_ply

corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
mkdir -p "$corpus/scene" "$corpus/ply" fuzz/artifacts
find data tests -name '*.pbrt' -size -64k -exec cp {} "$corpus/scene/" \; 2>/dev/null || true
find data tests -name '*.ply' -size -256k -exec cp {} "$corpus/ply/" \; 2>/dev/null || true
[ -d fuzz/regressions ] && cp fuzz/regressions/* "$corpus/scene/" 2>/dev/null || true

status=0
for t in scene_parser:scene ply:ply; do
  name=${t%%:*}; dir=${t##*:}
  log="$corpus/$name.log"
  echo "fuzz.sh: fuzz_$name for ${seconds}s"
  rc=0
  "$build/fuzz/fuzz_$name" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
    -rss_limit_mb=2048 -artifact_prefix=fuzz/artifacts/"$name"- -print_final_stats=1 \
    "$corpus/$dir" >"$log" 2>&1 || rc=$?
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ +DONE)|ERROR|SUMMARY" "$log" || true
  if [ $rc -ne 0 ]; then
    echo "fuzz.sh: fuzz_$name FAILED (exit $rc); crasher in fuzz/artifacts/"; tail -40 "$log"; status=1
  fi
done
exit $status

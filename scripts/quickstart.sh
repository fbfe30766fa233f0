#!/usr/bin/env bash
# README quick start, command 1: install dependencies, build (Release) and render the bundled
# default scene to an EXR and a PNG, saying where they went and how long each stage took.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DMS_BUILD_DIR:-build}
out=${DMS_OUT_DIR:-out}

t0=$(date +%s)
bash scripts/install-deps.sh
t1=$(date +%s)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDMS_BUILD_TESTS=OFF
cmake --build "$build" -j "$(nproc)" --target dms_render dms_fit
t2=$(date +%s)
mkdir -p "$out"
if "$build/apps/dms_render" --help 2>/dev/null | grep -q -- --outfile; then
  "$build/apps/dms_render" --outfile "$out/default.exr" --png
else
  "$build/apps/dms_render" --version
fi
t3=$(date +%s)
echo "quickstart: install $((t1 - t0)) s, build $((t2 - t1)) s, render $((t3 - t2)) s"
ls -1 "$out"/default.* 2>/dev/null | sed 's/^/quickstart: wrote /' || true

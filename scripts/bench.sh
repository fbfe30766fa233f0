#!/usr/bin/env bash
# Speed against error, one command (issue 14; README "Benchmark", bench/results/README.md):
# every method's time against its error on the six scenes of data/scenes/bench/, against the
# exact reference and against Mitsuba 3's converged volumetric path tracing.
#
# Usage: scripts/bench.sh [--quick | --smoke] [--scene NAME ...] [--parts core,scaling,raycap]
#                         [--out DIR] [--threads N] [--build DIR] [--no-mitsuba] [--shared] [--fresh]
#   (no option)   the full study: writes bench/results/ (about 40 minutes on 2 cores)
#   --quick       64x48 films, 8 runs a scene, Mitsuba at 128 spp (full: 2048): under 10 minutes on 2 cores;
#                 writes .cache/bench/quick/results/
#   --smoke       the harness on one tiny problem, no Mitsuba (the CTest bench_smoke, ~1 minute)
#   --scene NAME  closeup | backlit | difficult | many | occlusion | massive (repeatable)
#   --parts       core (the study), scaling (time vs surface samples and VPLs, 1 and 2 threads),
#                 raycap (Embree's raw shadow-ray rate vs each method's irradiance stage)
#   --shared      the *-shared variants on the public meshes of DMS_SHARED_DATA_DIR
#   --fresh       rerun every method (runs are cached per binary, scene and settings)
# Long runs: use `nice -n 10 scripts/bench.sh`. The exact references and Mitsuba's renders are
# cached (.cache/bench, .cache/mitsuba) keyed by the scene, the settings and the binary.
# Environment: DMS_BENCH_PYTHON (a Python 3 with numpy and matplotlib; default /usr/bin/python3,
# Debian's python3-numpy and python3-matplotlib), DMS_MITSUBA_PYTHON (default the venv of
# scripts/mitsuba-venv.sh, created here when missing), DMS_SHARED_DATA_DIR.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
py=""
for c in ${DMS_BENCH_PYTHON:-} /usr/bin/python3 python3; do
    if "$c" -c "import numpy, matplotlib" 2>/dev/null; then py="$c"; break; fi
done
if [[ -z "$py" ]]; then
    echo "bench.sh: skipped: no Python 3 with numpy and matplotlib (apt-get install python3-matplotlib)" >&2
    exit 77
fi
mpy="${DMS_MITSUBA_PYTHON:-$root/.cache/mitsuba-venv/bin/python}"
need_mitsuba=1
for arg in "$@"; do
    case "$arg" in --smoke|--no-mitsuba|-h|--help) need_mitsuba=0 ;; esac
done
if [[ "$need_mitsuba" == 1 && ! -x "$mpy" && -z "${DMS_MITSUBA_PYTHON:-}" ]]; then
    echo "bench.sh: creating the Mitsuba venv (scripts/mitsuba-venv.sh)"
    "$root/scripts/mitsuba-venv.sh"
fi
exec "$py" -u "$root/scripts/bench.py" --mitsuba-python "$mpy" "$@"

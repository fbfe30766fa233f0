#!/usr/bin/env bash
# Creates the Python virtual environment with Mitsuba 3 (the physical ground truth of the
# validation scenes, see docs/validation.md) under the git-ignored .cache/ of the repository:
#   .cache/mitsuba-venv/bin/python -c "import mitsuba"
# Usage: scripts/mitsuba-venv.sh [--force]      (--force: delete and recreate)
# Environment: DMS_MITSUBA_VENV overrides the location; DMS_MITSUBA_VERSION the version (3.9.1).
# Only the "scalar_rgb" variant is used (the LLVM variants need libLLVM at run time).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="${DMS_MITSUBA_VENV:-$root/.cache/mitsuba-venv}"
version="${DMS_MITSUBA_VERSION:-3.9.1}"
python="${PYTHON:-python3}"

if [[ "${1:-}" == "--force" ]]; then rm -rf "$venv"; fi
if [[ ! -x "$venv/bin/python" ]]; then
    echo "creating $venv"
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "mitsuba==$version" numpy
"$venv/bin/python" - <<'PY'
import mitsuba as mi
mi.set_variant("scalar_rgb")
print("mitsuba", mi.__version__, "variant scalar_rgb: ok")
PY
echo "venv ready: $venv/bin/python"

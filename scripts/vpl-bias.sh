#!/usr/bin/env bash
# Measures the energy that the VPL distance clamp (vplclamp) and the VPL counts remove near
# contacts and corners (docs/validation.md, "VPL bias"): renders the corner scene (and the Skin1
# sphere scene) with dms_render over a grid of vplclamp x indirectvpls and prints per-region
# means against the Mitsuba image (scripts/to_mitsuba.py, cached) and against the same render
# without any clamp and with the most VPLs.
# Usage: scripts/vpl-bias.sh [--mitsuba-spp N (1024)] [--clamps "0.01 0.003 0.001 0"]
#                            [--counts "1024 8192"] [--scenes "corner skin_sphere"] [-- DMS_RENDER_OPTIONS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
py="${DMS_MITSUBA_PYTHON:-$root/.cache/mitsuba-venv/bin/python}"
dms="${DMS_RENDER:-$root/build/apps/dms_render}"
out="$root/.cache/validation/vpl-bias"
spp=1024
clamps="0.01 0.003 0.001 0"
counts="1024 8192"
scenes="corner skin_sphere"
extra=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --mitsuba-spp) spp="$2"; shift 2 ;;
        --clamps) clamps="$2"; shift 2 ;;
        --counts) counts="$2"; shift 2 ;;
        --scenes) scenes="$2"; shift 2 ;;
        --) shift; extra=("$@"); break ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
mkdir -p "$out"
regions() {
    case "$1" in
        corner) echo "--region corner=48,0,64,16 --region wall_floor=0,84,16,92 --region contact=56,90,72,98 --region sphere_low=56,80,72,88" ;;
        skin_sphere) echo "--region sphere_centre=56,46,72,62 --region sphere_low=56,80,72,88 --region floor_front=56,94,72,110" ;;
    esac
}
for s in $scenes; do
    file="$root/data/scenes/validation/$s.pbrt"
    mexr="$out/$s-mitsuba.exr"
    "$py" "$root/scripts/to_mitsuba.py" "$file" --spp "$spp" --cache "$root/.cache/mitsuba" \
        --progressive --out "$mexr" --quiet >/dev/null
    for n in $counts; do
        for c in $clamps; do
            exr="$out/$s-n$n-c$c.exr"
            "$dms" "$file" --outfile "$exr" --quiet --set indirectvpls="$n" --set vplclamp="$c" \
                --stats-json "$out/$s-n$n-c$c.json" "${extra[@]}"
        done
    done
    last_n="${counts##* }"
    ref="$out/$s-n$last_n-c0.exr"
    [[ -f "$ref" ]] || ref=""
    echo "== $s: region means, relative to Mitsuba (and to n=$last_n, clamp 0 when rendered)"
    for n in $counts; do
        for c in $clamps; do
            exr="$out/$s-n$n-c$c.exr"
            # shellcheck disable=SC2046
            "$py" "$root/scripts/compare_images.py" "$exr" "$mexr" $(regions "$s") --json "$exr.m.json" >/dev/null
            if [[ -n "$ref" ]]; then
                # shellcheck disable=SC2046
                "$py" "$root/scripts/compare_images.py" "$exr" "$ref" $(regions "$s") --json "$exr.r.json" >/dev/null
            fi
            "$py" - "$exr.m.json" "$exr.r.json" "$n" "$c" "$out/$s-n$n-c$c.json" <<'PY'
import json, os, sys
m = json.load(open(sys.argv[1]))
r = json.load(open(sys.argv[2])) if os.path.exists(sys.argv[2]) else None
st = json.load(open(sys.argv[5]))
lum = lambda v: (v[0] + v[1] + v[2]) / 3
cells = []
for k, reg in m["regions"].items():
    t, ref = lum(reg["test"]), lum(reg["ref"])
    cell = f"{k} {t:.4f} ({100 * (t / ref - 1):+.1f}% mi"
    if r:
        rr = lum(r["regions"][k]["ref"])
        cell += f", {100 * (t / rr - 1):+.1f}% vpl-limit"
    cells.append(cell + ")")
print(f"indirectvpls {sys.argv[3]:>6} vplclamp {sys.argv[4]:<6} blk16 {100 * m['block_rmse_over_mean']:5.1f}%  "
      + "  ".join(cells) + f"  [{st['seconds']['total']:.0f} s, clamp {st.get('vpl_clamp_distance', 0):.4f}]")
PY
        done
    done
done

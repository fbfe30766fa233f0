#!/usr/bin/env bash
# Renders the validation scenes with dms_render and with Mitsuba 3 (the physical ground truth)
# and prints the comparison table of docs/validation.md.
#
# Usage: scripts/validate.sh [options] [SCENE ...] [-- DMS_RENDER_OPTIONS ...]
#   SCENE             slab | skin_sphere | sky_sphere | bunny | corner, or a path to a .pbrt file (regions are chosen
#                     by the file name's prefix before the first "-" or "."); default: slab sky_sphere skin_sphere bunny
#   --mitsuba-spp N   Mitsuba samples per pixel (default 1024); converged images are cached in
#                     .cache/mitsuba keyed by scene content, spp and seed
#   --build DIR       build directory with apps/dms_render (default: build)
#   --out DIR         where images and JSON go (default: .cache/validation)
#   --threads N       threads for both renderers (default: all cores)
#   --check           check issue 13's targets (slab centre within 3% of Mitsuba in every
#                     channel; skin_sphere and bunny within 8% RMSE/mean in 16x16 block means)
#                     and the curved-body check (sky_sphere centre within 6%); exit 1
#                     if one is not met
#   everything after "--" goes to dms_render, e.g.  -- --set singlescattering=false --spp 16
# Environment: DMS_SHARED_DATA_DIR (else read from the build's CMake cache) for the bunny scene,
# which is skipped when the data is absent. Needs the venv of scripts/mitsuba-venv.sh.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
py="${DMS_MITSUBA_PYTHON:-$root/.cache/mitsuba-venv/bin/python}"
build="$root/build"
out="$root/.cache/validation"
spp=1024
threads=0
check=0
scenes=()
dmsargs=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --mitsuba-spp) spp="$2"; shift 2 ;;
        --build) build="$2"; shift 2 ;;
        --out) out="$2"; shift 2 ;;
        --threads) threads="$2"; shift 2 ;;
        --check) check=1; shift ;;
        --) shift; dmsargs=("$@"); break ;;
        -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
        *) scenes+=("$1"); shift ;;
    esac
done
[[ ${#scenes[@]} -gt 0 ]] || scenes=(slab sky_sphere skin_sphere bunny)
if [[ ! -x "$py" ]] || ! "$py" -c "import mitsuba" 2>/dev/null; then
    echo "validate.sh: skipped: no Mitsuba venv at $py; create it with scripts/mitsuba-venv.sh" >&2
    exit 77
fi
dms="$build/apps/dms_render"
[[ -x "$dms" ]] || { echo "validate.sh: $dms not built" >&2; exit 2; }
shared="${DMS_SHARED_DATA_DIR:-}"
if [[ -z "$shared" && -f "$build/CMakeCache.txt" ]]; then
    shared="$(sed -n 's/^DMS_SHARED_DATA_DIR:[A-Z]*=//p' "$build/CMakeCache.txt")"
fi
mkdir -p "$out"
rm -f "$out/failed"
targ=()
[[ "$threads" -gt 0 ]] && targ=(--nthreads "$threads")

# Regions (x0,y0,x1,y1 in pixels, y down) of each scene family.
regions() {
    case "$1" in
        slab) echo "--region centre=24,24,40,40" ;;
        sky_sphere) echo "--region centre=12,12,20,20" ;;
        skin_sphere) echo "--region sphere_centre=56,46,72,62 --region floor_front=56,94,72,110" ;;
        bunny) echo "--region bunny_body=56,72,72,88 --region floor_front=56,112,72,128" ;;
        corner) echo "--region corner=48,0,64,16 --region wall_floor=0,84,16,92 --region contact=56,90,72,98 --region sphere_low=56,80,72,88" ;;
        *) echo "" ;;
    esac
}

printf '%-28s %-26s %-26s %-9s %s\n' scene "dms mean (rgb)" "mitsuba mean (rgb)" "blk16" "regions (dms/mitsuba - 1)"
for s in "${scenes[@]}"; do
    case "$s" in
        slab|skin_sphere|sky_sphere|corner) file="$root/data/scenes/validation/$s.pbrt" ;;
        bunny)
            if [[ -z "$shared" || ! -f "$shared/meshes/stanford_bunny.ply" ]]; then
                echo "bunny: skipped (DMS_SHARED_DATA_DIR with meshes/stanford_bunny.ply not found)"
                continue
            fi
            file="$out/bunny.pbrt"
            sed "s#@DMS_SHARED_DATA_DIR@#$shared#g" "$root/data/scenes/validation/bunny.pbrt.in" > "$file" ;;
        *) file="$s" ;;
    esac
    name="$(basename "$file" .pbrt)"
    family="${name%%-*}"
    mexr="$out/$name-mitsuba.exr"
    cexr="$("$py" "$root/scripts/to_mitsuba.py" "$file" --spp "$spp" --cache "$root/.cache/mitsuba" \
        --progressive --out "$mexr" --threads "$threads" --quiet)"
    dexr="$out/$name-dms.exr"
    "$dms" "$file" --outfile "$dexr" --quiet --stats-json "$out/$name-dms.json" \
        "${targ[@]}" "${dmsargs[@]}"
    # shellcheck disable=SC2046
    "$py" "$root/scripts/compare_images.py" "$dexr" "$mexr" $(regions "$family") \
        --json "$out/$name-compare.json" > "$out/$name-compare.txt"
    "$py" - "$out/$name-compare.json" "$out/$name-dms.json" "$name" "${cexr%.exr}.json" \
        "$family" "$check" "$out/failed" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); st = json.load(open(sys.argv[2])); mt = json.load(open(sys.argv[4]))
f3 = lambda v: " ".join(f"{x:.4f}" for x in v)
reg = "  ".join(f"{k} " + "/".join(f"{100 * x:+.1f}%" for x in r["rel"]) for k, r in c["regions"].items())
print(f"{sys.argv[3]:<28} {f3(c['mean_test']):<26} {f3(c['mean_ref']):<26} "
      f"{100 * c['block_rmse_over_mean']:5.1f}%    {reg}   [dms {st['seconds']['total']:.1f} s, "
      f"mitsuba {mt['spp']} spp {mt['seconds']:.0f} s]")
if sys.argv[6] == "1":
    if sys.argv[5] == "slab":
        rel = c["regions"]["centre"]["rel"]
        ok, what = max(abs(x) for x in rel) <= 0.03, "slab centre within 3% of Mitsuba per channel"
    elif sys.argv[5] == "sky_sphere":
        rel = c["regions"]["centre"]["rel"]
        ok, what = max(abs(x) for x in rel) <= 0.06, "sky_sphere centre within 6% of Mitsuba per channel"
    elif sys.argv[5] in ("skin_sphere", "bunny"):
        ok, what = c["block_rmse_over_mean"] <= 0.08, "16x16 block RMSE/mean <= 8%"
    else:
        sys.exit(0)
    print(f"  {'target met' if ok else 'TARGET NOT MET'}: {sys.argv[3]}: {what}")
    if not ok:
        open(sys.argv[7], "a").write(sys.argv[3] + "\n")
PY
done
if [[ "$check" == 1 && -s "$out/failed" ]]; then
    echo "validate.sh: targets not met: $(tr '\n' ' ' < "$out/failed")"
    rm -f "$out/failed"
    exit 1
fi
rm -f "$out/failed"

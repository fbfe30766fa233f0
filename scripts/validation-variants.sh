#!/usr/bin/env bash
# Writes the attribution variants of the validation scenes (docs/validation.md, "Where the
# energy goes") to .cache/validation/variants/ and runs scripts/validate.sh on them.
# Usage: scripts/validation-variants.sh [--mitsuba-spp N (default 256)] [--only GLOB] [-- DMS_RENDER_OPTIONS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="$root/.cache/validation/variants"
mkdir -p "$dir"
spp=256
only="*"
pass=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --mitsuba-spp) spp="$2"; shift 2 ;;
        --only) only="$2"; shift 2 ;;
        --) shift; pass=(-- "$@"); break ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
sphere="$root/data/scenes/validation/skin_sphere.pbrt"
slab="$root/data/scenes/validation/slab.pbrt"
sky='LightSource "infinite" "rgb L" \[ 0.1 0.1 0.1 \]'
area='AreaLightSource "diffuse" "rgb L" \[ 8 8 8 \]'
mat='"float scale" \[ 10 \] "float eta" \[ 1.33 \]'

# Skin1 sphere: which light, from where, at which scale, with or without a refractive boundary.
sed "s/$sky/LightSource \"infinite\" \"rgb L\" [ 0 0 0 ]/" "$sphere" > "$dir/skin_sphere-arealight.pbrt"
sed "s/$area/AreaLightSource \"diffuse\" \"rgb L\" [ 0 0 0 ]/" "$sphere" > "$dir/skin_sphere-sky.pbrt"
# the light moved to the front (z in [1, 3], still above), sky off
sed -e "s/$sky/LightSource \"infinite\" \"rgb L\" [ 0 0 0 ]/" \
    -e 's/-1 3 -3   1 3 -3   1 3 -1   -1 3 -1/-1 3 1   1 3 1   1 3 3   -1 3 3/' \
    "$sphere" > "$dir/skin_sphere-frontlit.pbrt"
sed "s/$mat/\"float scale\" [ 5 ] \"float eta\" [ 1.33 ]/" "$sphere" > "$dir/skin_sphere-scale5.pbrt"
sed "s/$mat/\"float scale\" [ 20 ] \"float eta\" [ 1.33 ]/" "$sphere" > "$dir/skin_sphere-scale20.pbrt"
sed "s/$mat/\"float scale\" [ 10 ] \"float eta\" [ 1.0001 ]/" "$sphere" > "$dir/skin_sphere-eta1.pbrt"
# black floor: Mitsuba's --max-depth 4 image (single scattering) then holds every single-
# scattering path of the sphere (with the grey floor, light bounced off the floor and scattered
# once needs depth 5, while dms's single scattering sees the floor's VPLs)
sed 's/Material "diffuse" "rgb reflectance" \[ 0.5 0.5 0.5 \]/Material "diffuse" "rgb reflectance" [ 0 0 0 ]/' \
    "$sphere" > "$dir/skin_sphere-blackfloor.pbrt"

# Sphere of the slab's medium under a uniform sky: the size sweep (radius 2 ... 60 diffusion
# lengths at scale 5 ... 150), and the same sphere in Skin1.
skysphere="$root/data/scenes/validation/sky_sphere.pbrt"
for s in 5 20 40 150; do
    sed 's/"float scale" \[ 10 \]/"float scale" [ '"$s"' ]/' "$skysphere" > "$dir/sky_sphere-scale$s.pbrt"
done
sed -e 's/"rgb sigma_a" \[ 0.05 0.05 0.05 \] "rgb sigma_s" \[ 1 1 1 \]/"string name" [ "Skin1" ]/' \
    -e 's/"float g" \[ 0 \] "float eta" \[ 1.3 \]/"float eta" [ 1.33 ]/' "$skysphere" > "$dir/sky_sphere-skin1.pbrt"

# Slab: index-matched boundary, and the albedos of Skin1's channels.
sed 's/"float eta" \[ 1.3 \]/"float eta" [ 1.0001 ]/' "$slab" > "$dir/slab-eta1.pbrt"
sed 's/"rgb sigma_a" \[ 0.05 0.05 0.05 \] "rgb sigma_s" \[ 1 1 1 \]/"rgb sigma_a" [ 0.032 0.17 0.48 ] "rgb sigma_s" [ 0.74 0.88 1.01 ]/' \
    "$slab" > "$dir/slab-skin1.pbrt"

scenes=()
for f in "$dir"/$only.pbrt; do scenes+=("$f"); done
exec "$root/scripts/validate.sh" --mitsuba-spp "$spp" "${scenes[@]}" "${pass[@]}"

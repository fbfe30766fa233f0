#!/usr/bin/env bash
# Regenerates data/profiles/: one fitted profile per measured medium (dms::MeasuredMedia(), the
# Jensen 2001 and Narasimhan 2006 tables, mm^-1, scale 1), fitted with `dms_fit fit` to the better
# dipole with exact Fresnel moments:
#   data/profiles/<slug>.json   gauss-sum, 8 terms (the accurate compact form; default tolerance)
#   data/profiles/summary.tsv   worst max relative error / energy error over the channels for
#                               gauss-sum (8), exp-sum (6) and burley, per medium
# Spectralon (sigma_a = 0: an r^-3 tail that holds its last 0.1% of energy beyond ~2500 mfp) is
# fitted over the radii enclosing 0.1% .. 99% of its energy instead of 99.9%.
# usage: scripts/make-profiles.sh [path/to/dms_fit]   (default: build/apps/dms_fit)
set -euo pipefail
cd "$(dirname "$0")/.."
fit=${1:-build/apps/dms_fit}
out=data/profiles
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
py=/usr/bin/python3
[ -x "$py" ] || py=python3

slug() { echo "$1" | tr '[:upper:]' '[:lower:]' | sed -e 's/[^a-z0-9]\+/-/g' -e 's/^-//' -e 's/-$//'; }
worst() {  # worst |max rel error| and |energy error| over the channels of a profile file
    "$py" -c 'import json,sys; f=json.load(open(sys.argv[1])); c=f["channels"]
print("%.4g\t%.3g\t%d" % (max(x["fit"]["max_rel_error"] for x in c),
      max(abs(x["fit"]["energy_rel_error"]) for x in c), max(x["fit"]["iterations"] for x in c)))' "$1"
}

printf 'medium\tfile\tgauss-sum8_max_rel\tgauss-sum8_energy\tgauss-sum8_iters\texp-sum6_max_rel\texp-sum6_energy\texp-sum6_iters\tburley_max_rel\tburley_energy\tburley_iters\n' > "$tmp/summary.tsv"
"$fit" fit --list-media | while IFS= read -r name; do
    s=$(slug "$name")
    extra=()
    [ "$name" = "Spectralon" ] && extra=(--energy-range 0.001,0.99)
    row="$name	$s.json"
    for model in gauss-sum exp-sum burley; do
        "$fit" fit --medium "$name" --model "$model" "${extra[@]}" --out "$tmp/$s.$model.json" \
            > "$tmp/$s.$model.log" || { cat "$tmp/$s.$model.log" >&2; exit 1; }
        row="$row	$(worst "$tmp/$s.$model.json")"
    done
    cp "$tmp/$s.gauss-sum.json" "$out/$s.json"
    echo "$row" >> "$tmp/summary.tsv"
    echo "$name -> $out/$s.json"
done
cp "$tmp/summary.tsv" "$out/summary.tsv"
"$py" - "$out/summary.tsv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
for m in ("gauss-sum8", "exp-sum6", "burley"):
    worst = max(rows, key=lambda r: float(r[m + "_max_rel"]))
    e = max(float(r[m + "_energy"]) for r in rows)
    it = max(int(r[m + "_iters"]) for r in rows)
    print(f"{m}: worst max rel. error {float(worst[m + '_max_rel']):.4g} ({worst['medium']}), "
          f"worst |energy error| {e:.3g}, max iterations {it}, {len(rows)} media")
PY

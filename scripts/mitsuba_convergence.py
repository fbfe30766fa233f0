#!/usr/bin/env python3
"""Mitsuba's own error against time, for equal-time comparisons (docs/validation.md).

Usage (with the interpreter of scripts/mitsuba-venv.sh):
    .cache/mitsuba-venv/bin/python scripts/mitsuba_convergence.py CACHE.json [--dms-seconds S]

CACHE.json is the metadata to_mitsuba.py --cache --progressive writes beside a converged image;
its snapshots are the cumulative images after each pass (N = 16, 32, ... spp). The error of the
N-spp image is measured against the REST of the samples, (S N_total - N img_N) / (N_total - N),
which is independent of it, as 16x16-block RMSE/mean (compare_images.py), then corrected for the
rest's own noise: e_N = e_rest sqrt((1/N) / (1/N + 1/(N_total - N))). The converged image's
noise is half the block RMSE/mean between its two halves. With --dms-seconds, the spp whose
cumulative time is closest to it (the equal-time point) is marked.
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_images import BlockMeans, ReadImage  # noqa: E402


def BlockError(a, b):
    ba, bb = BlockMeans(a, 16), BlockMeans(b, 16)
    return float(np.sqrt(((ba - bb) ** 2).mean()) / bb.mean())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("meta")
    ap.add_argument("--dms-seconds", type=float)
    ap.add_argument("--json")
    a = ap.parse_args()
    meta = json.load(open(a.meta))
    d = os.path.dirname(os.path.abspath(a.meta))
    full = ReadImage(os.path.join(d, os.path.basename(a.meta)[:-5] + ".exr"))
    total = meta["spp"]
    times = {int(n): t for n, t in meta["time_vs_spp"]}
    rows = []
    for n in sorted(int(k) for k in meta.get("snapshots", {})):
        img = ReadImage(os.path.join(d, meta["snapshots"][str(n)]))
        rest = (total * full - n * img) / (total - n)
        e = BlockError(img, rest) * np.sqrt((1 / n) / (1 / n + 1 / (total - n)))
        rows.append((n, times[n], e))
    if str(total // 2) in meta.get("snapshots", {}):
        half = ReadImage(os.path.join(d, meta["snapshots"][str(total // 2)]))
        rows.append((total, times[total], BlockError(half, 2 * full - half) / 2))
    eq = min(rows, key=lambda r: abs(np.log(r[1] / a.dms_seconds))) if a.dms_seconds else None
    print(f"{os.path.basename(meta['scene'])}: Mitsuba {meta['mitsuba']} {meta['integrator']}, "
          f"{meta['threads']} threads, load {meta['load'][0]:.1f}")
    for n, t, e in rows:
        mark = "  <- equal time" if eq is not None and n == eq[0] else ""
        print(f"  {n:6d} spp  {t:7.1f} s  block RMSE/mean vs converged {100 * e:6.2f}%{mark}")
    if a.json:
        json.dump({"rows": rows, "equal_time_spp": eq[0] if eq else None}, open(a.json, "w"))
    return 0


if __name__ == "__main__":
    sys.exit(main())

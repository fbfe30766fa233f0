#!/usr/bin/env python3
"""Compares a rendered image against a reference (docs/validation.md, "Yardsticks").

Usage (with the interpreter of scripts/mitsuba-venv.sh, which has numpy and reads EXR):
    .cache/mitsuba-venv/bin/python scripts/compare_images.py TEST.exr REF.exr
        [--block 16] [--region NAME=x0,y0,x1,y1 ...] [--json OUT.json] [--label TEXT]

Figures (all on linear RGB; the two images must have the same size):
- mean: per-channel mean over the whole image, and their ratio test/ref.
- block RMSE/mean: both images are reduced to the means of BxB-pixel blocks (B = --block; the
  partial blocks at the right/bottom edges are dropped), then
      sqrt( mean over blocks and channels of (test_b - ref_b)^2 ) / mean over blocks and channels of ref_b.
  Block means keep a path tracer's fireflies from dominating the figure. Also per channel.
- regions: per-channel means over pixel rectangles [x0, x1) x [y0, y1) (x right, y down, as
  the image is stored), with test/ref - 1 per channel.
"""
import argparse
import json
import sys

import numpy as np


def ReadImage(path):
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    bmp = mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False)
    return np.array(bmp, dtype=np.float64)


def BlockMeans(img, b):
    H, W = img.shape[0] // b * b, img.shape[1] // b * b
    if H == 0 or W == 0:
        raise ValueError(f"image {img.shape[1]}x{img.shape[0]} is smaller than one {b}x{b} block")
    return img[:H, :W].reshape(H // b, b, W // b, b, 3).mean(axis=(1, 3))


def Compare(test, ref, block=16, regions=()):
    if test.shape != ref.shape:
        raise ValueError(f"sizes differ: {test.shape[1]}x{test.shape[0]} vs {ref.shape[1]}x{ref.shape[0]}")
    bt, br = BlockMeans(test, block), BlockMeans(ref, block)
    d2 = (bt - br) ** 2
    out = {
        "size": [test.shape[1], test.shape[0]],
        "block": block,
        "mean_test": test.mean(axis=(0, 1)).tolist(),
        "mean_ref": ref.mean(axis=(0, 1)).tolist(),
        "block_rmse_over_mean": float(np.sqrt(d2.mean()) / br.mean()),
        "block_rmse_over_mean_rgb": (np.sqrt(d2.mean(axis=(0, 1))) / br.mean(axis=(0, 1))).tolist(),
        "regions": {},
    }
    for name, (x0, y0, x1, y1) in regions:
        t = test[y0:y1, x0:x1].mean(axis=(0, 1))
        r = ref[y0:y1, x0:x1].mean(axis=(0, 1))
        out["regions"][name] = {"rect": [x0, y0, x1, y1], "test": t.tolist(), "ref": r.tolist(),
                                "rel": (t / r - 1).tolist()}
    return out


def ParseRegion(s):
    name, rect = s.split("=", 1)
    v = [int(x) for x in rect.split(",")]
    if len(v) != 4 or v[0] >= v[2] or v[1] >= v[3]:
        raise argparse.ArgumentTypeError(f"bad region {s!r} (NAME=x0,y0,x1,y1 with x0<x1, y0<y1)")
    return name, tuple(v)


def Format(c, label=""):
    f3 = lambda v: " ".join(f"{x:.4f}" for x in v)
    pc = lambda v: " ".join(f"{100 * x:+.1f}%" for x in v)
    lines = [f"{label}mean test [{f3(c['mean_test'])}] ref [{f3(c['mean_ref'])}] "
             f"rel [{pc(np.array(c['mean_test']) / np.array(c['mean_ref']) - 1)}]",
             f"{label}block{c['block']} RMSE/mean {100 * c['block_rmse_over_mean']:.1f}% "
             f"(rgb {' '.join(f'{100 * x:.1f}%' for x in c['block_rmse_over_mean_rgb'])})"]
    for name, r in c["regions"].items():
        lines.append(f"{label}{name}: test [{f3(r['test'])}] ref [{f3(r['ref'])}] rel [{pc(r['rel'])}]")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("test")
    ap.add_argument("ref")
    ap.add_argument("--block", type=int, default=16)
    ap.add_argument("--region", type=ParseRegion, action="append", default=[])
    ap.add_argument("--json")
    ap.add_argument("--label", default="")
    a = ap.parse_args()
    try:
        c = Compare(ReadImage(a.test), ReadImage(a.ref), a.block, a.region)
    except (ValueError, RuntimeError) as e:
        print(f"compare_images: error: {e}", file=sys.stderr)
        return 1
    print(Format(c, a.label + ": " if a.label else ""))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(c, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())

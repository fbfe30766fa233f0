#!/usr/bin/env python3
"""Integrator "dms" inside pbrt-v4 (issue 17): builds pbrt-v4 with libdms's integrator
(scripts/build-pbrt-v4.sh), then

1. renders the Skin1 sphere validation scene (data/scenes/validation/skin_sphere.pbrt) with
   pbrt-v4 + dms and with dms_render and compares their 16x16-pixel block means
   (block RMSE/mean and the image mean, both within --tolerance, default 5%); the wall times of
   both renderers are printed, not asserted (speed lives in benchmarks);
2. renders pbrt-v4-scenes' sssdragon (the stand-in assets under DMS_SHARED_DATA_DIR, with
   `Integrator "dms"` added, at a reduced resolution and sample count) and checks that its
   checkerboard floor, a texture dms_render's scene subset renders only approximately, shows:
   the floor region's pixels split into two populations whose ratio is the checkerboard's
   (0.4 / 0.2 = 2) within 30%.

Skipped (return code 77, with a message) unless PBRT_V4_SRC names a pbrt-v4 source tree.
PBRT_V4_BUILD (default WORK/pbrt-v4-build) is the build directory; a build that is up to date
costs a few seconds. Images are PFM (read here without numpy)."""
import argparse
import os
import struct
import subprocess
import sys
import time


def ReadPfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        if kind not in (b"PF", b"Pf"):
            raise ValueError(f"{path}: not a PFM file")
        channels = 3 if kind == b"PF" else 1
        w, h = (int(v) for v in f.readline().split())
        scale = float(f.readline())
        endian = "<" if scale < 0 else ">"
        data = f.read()
    n = w * h * channels
    vals = struct.unpack(f"{endian}{n}f", data[: 4 * n])
    img = []  # rows top to bottom, each a list of (r, g, b)
    for y in range(h):
        row = []
        src = (h - 1 - y) * w * channels  # PFM stores the bottom row first
        for x in range(w):
            v = vals[src + x * channels: src + (x + 1) * channels]
            row.append(tuple(v) if channels == 3 else (v[0], v[0], v[0]))
        img.append(row)
    return img


def BlockMeans(img, b):
    h, w = len(img) // b, len(img[0]) // b
    out = []
    for by in range(h):
        row = []
        for bx in range(w):
            s = [0.0, 0.0, 0.0]
            for y in range(by * b, by * b + b):
                for x in range(bx * b, bx * b + b):
                    for c in range(3):
                        s[c] += img[y][x][c]
            row.append([v / (b * b) for v in s])
        out.append(row)
    return out


def Compare(test, ref, b=16):
    tb, rb = BlockMeans(test, b), BlockMeans(ref, b)
    se, sref, st, n = 0.0, 0.0, 0.0, 0
    worst = (0.0, None)
    for y in range(len(rb)):
        for x in range(len(rb[0])):
            for c in range(3):
                d = tb[y][x][c] - rb[y][x][c]
                se += d * d
                sref += rb[y][x][c]
                st += tb[y][x][c]
                n += 1
            lt, lr = sum(tb[y][x]) / 3, sum(rb[y][x]) / 3
            if lr > 0:
                rel = lt / lr - 1
                if abs(rel) > abs(worst[0]):
                    worst = (rel, (x, y))
    rmse = (se / n) ** 0.5
    return {"block_rmse_over_mean": rmse / (sref / n), "mean_ratio": st / sref,
            "worst_block_rel": worst[0], "worst_block": worst[1],
            "blocks": len(rb) * len(rb[0])}


def Run(cmd, log):
    t0 = time.monotonic()
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    dt = time.monotonic() - t0
    if r.returncode != 0:
        sys.stdout.write(open(log).read()[-4000:])
        raise SystemExit(f"FAILED ({r.returncode}): {' '.join(cmd)}")
    return dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dms-render", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--work-dir", required=True)
    ap.add_argument("--shared-data", default="")
    ap.add_argument("--tolerance", type=float, default=0.05)
    ap.add_argument("--nthreads", type=int, default=2)
    ap.add_argument("--spp", type=int, default=0, help="override the Skin1 scene's spp (both)")
    args = ap.parse_args()

    src = os.environ.get("PBRT_V4_SRC", "")
    if not src:
        print("SKIPPED: set PBRT_V4_SRC to a pbrt-v4 source tree (a recursive clone of "
              "https://github.com/mmp/pbrt-v4, tested at 5f7a606) to build pbrt-v4 with "
              "Integrator \"dms\" and run this test")
        return 77
    os.makedirs(args.work_dir, exist_ok=True)
    build = os.environ.get("PBRT_V4_BUILD", os.path.join(args.work_dir, "pbrt-v4-build"))
    script = os.path.join(args.source_dir, "scripts", "build-pbrt-v4.sh")
    print(f"building pbrt-v4 + dms: {script} {src} {build}", flush=True)
    r = subprocess.run([script, src, build])
    if r.returncode != 0:
        raise SystemExit("FAILED: scripts/build-pbrt-v4.sh")
    pbrt = os.path.join(build, "pbrt")
    failures = []

    # 1. The Skin1 sphere: pbrt-v4 + dms against dms_render.
    scene = os.path.join(args.source_dir, "data", "scenes", "validation", "skin_sphere.pbrt")
    out_pbrt = os.path.join(args.work_dir, "skin_sphere_pbrt.pfm")
    out_dms = os.path.join(args.work_dir, "skin_sphere_dms_render.pfm")
    spp = ["--spp", str(args.spp)] if args.spp else []
    t_pbrt = Run([pbrt, "--seed", "0", "--nthreads", str(args.nthreads), *spp,
                  "--outfile", out_pbrt, scene], os.path.join(args.work_dir, "skin_sphere_pbrt.log"))
    t_dms = Run([args.dms_render, scene, "--seed", "0", "--nthreads", str(args.nthreads), *spp,
                 "--outfile", out_dms, "--quiet"],
                os.path.join(args.work_dir, "skin_sphere_dms_render.log"))
    c = Compare(ReadPfm(out_pbrt), ReadPfm(out_dms))
    print(f"Skin1 sphere, pbrt-v4 + dms vs dms_render, {c['blocks']} 16x16 blocks: "
          f"block RMSE/mean {100 * c['block_rmse_over_mean']:.2f}%, image mean ratio "
          f"{c['mean_ratio']:.4f}, worst block {100 * c['worst_block_rel']:+.1f}% at "
          f"{c['worst_block']}")
    print(f"wall time: pbrt-v4 + dms {t_pbrt:.2f} s, dms_render {t_dms:.2f} s "
          f"(ratio {t_pbrt / t_dms:.2f}); logs in {args.work_dir}")
    if c["block_rmse_over_mean"] > args.tolerance:
        failures.append(f"block RMSE/mean {c['block_rmse_over_mean']:.4f} > {args.tolerance}")
    if abs(c["mean_ratio"] - 1) > args.tolerance:
        failures.append(f"image mean ratio {c['mean_ratio']:.4f} off by more than {args.tolerance}")

    # 2. sssdragon with its checkerboard floor.
    dragon_dir = os.path.join(args.shared_data, "scenes", "pbrt-v4-scenes", "sssdragon")
    if not args.shared_data or not os.path.isdir(dragon_dir):
        print(f"sssdragon: SKIPPED (no {dragon_dir}; configure with DMS_SHARED_DATA_DIR)")
    else:
        text = open(os.path.join(dragon_dir, "dragon_10.pbrt")).read()
        text = text.replace('"integer yresolution" [ 1024 ]', '"integer yresolution" [ 192 ]')
        text = text.replace('"integer xresolution" [ 1366 ]', '"integer xresolution" [ 256 ]')
        text = text.replace('"integer pixelsamples" [ 1024 ]', '"integer pixelsamples" [ 4 ]')
        text = text.replace("WorldBegin", 'Integrator "dms"\n\nWorldBegin', 1)
        if text.count('Integrator "dms"') != 1 or "[ 192 ]" not in text:
            raise SystemExit("FAILED: dragon_10.pbrt is not the expected file")
        # Relative asset paths resolve against the scene file's directory: write it there
        # only if writable, else next to a symlinked copy of the assets.
        scene_dir = os.path.join(args.work_dir, "sssdragon")
        os.makedirs(scene_dir, exist_ok=True)
        for sub in ("geometry", "textures"):
            link = os.path.join(scene_dir, sub)
            if not os.path.exists(link):
                os.symlink(os.path.join(dragon_dir, sub), link)
        dscene = os.path.join(scene_dir, "dragon_10_dms.pbrt")
        open(dscene, "w").write(text)
        out = os.path.join(args.work_dir, "sssdragon_pbrt.pfm")
        t = Run([pbrt, "--seed", "0", "--nthreads", str(args.nthreads), "--outfile", out, dscene],
                os.path.join(args.work_dir, "sssdragon_pbrt.log"))
        img = ReadPfm(out)
        ok, msg = CheckerFloor(img)
        print(f"sssdragon 256x192, 4 spp, pbrt-v4 + dms: {t:.2f} s; {msg}")
        if not ok:
            failures.append("sssdragon: " + msg)

    if failures:
        print("FAILED: " + "; ".join(failures))
        return 1
    print("PASSED")
    return 0


def CheckerFloor(img):
    """The floor fills the image's bottom rows: along each of them the luminance must alternate
    between two levels whose ratio is the checkerboard's, 2 (tex1 0.4, tex2 0.2)."""
    h, w = len(img), len(img[0])
    lum = [[0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2] for p in row] for row in img]
    if any(v != v or v < 0 for row in lum for v in row):
        return False, "non-finite or negative pixels"
    rows = lum[int(0.85 * h):]
    ratios = []
    for row in rows:
        vals = sorted(row)
        lo = vals[len(vals) // 10: len(vals) * 4 // 10]
        hi = vals[len(vals) * 6 // 10: len(vals) * 9 // 10]
        if not lo or sum(lo) <= 0:
            continue
        ratios.append((sum(hi) / len(hi)) / (sum(lo) / len(lo)))
    if not ratios:
        return False, "the floor rows are black"
    ratios.sort()
    med = ratios[len(ratios) // 2]
    ok = 1.4 <= med <= 2.6
    return ok, (f"floor rows' bright/dark ratio (checkerboard 2) {med:.2f} "
                f"(rows {len(ratios)})" + ("" if ok else ": no checkerboard"))


if __name__ == "__main__":
    sys.exit(main())

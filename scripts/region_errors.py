#!/usr/bin/env python3
"""Where an image differs from Mitsuba's: the signed error by region of the scene (docs/validation.md,
"Benchmark scenes against Mitsuba").

Usage (with the interpreter of scripts/mitsuba-venv.sh):
    .cache/mitsuba-venv/bin/python scripts/region_errors.py SCENE.pbrt TEST.exr [TEST2.exr ...]
        --ref MITSUBA.exr [--block 8] [--thin 1.0]

Each pixel centre's eye ray is traced in the converted scene (scripts/to_mitsuba.py) and labelled:
translucent thin (thickness along -n below THIN mean free paths of the least extinct channel),
translucent lit / unlit (sees the brightest area light: over 10% of 64 points on it unoccluded
and in front), diffuse direct / shadow (the same test), background, emitter. Printed per TEST:
the image-mean ratio per channel, the block RMSE/mean, per region the pixel share, REF's mean,
TEST/REF - 1, the region's share of the image-mean difference and of the summed squared block
errors (a block's error shared by its pixels' regions), the translucent pixels by thickness and
per translucent shape. Labels go to REF-labels.npy beside REF.
"""
import argparse, os, sys
import numpy as np
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import to_mitsuba as tm
import hashlib
import mitsuba as mi
mi.set_variant("scalar_rgb")

ap = argparse.ArgumentParser()
ap.add_argument("scene"); ap.add_argument("test", nargs="+")
ap.add_argument("--ref", required=True)
ap.add_argument("--block", type=int, default=8)
ap.add_argument("--thin", type=float, default=1.0, help="thin: thickness along -n < THIN mean free paths (largest mfp channel)")
a = ap.parse_args()

sc = tm.ParseScene(a.scene)
d = tm.ToMitsuba(mi, sc, os.path.join(ROOT, ".cache", "mitsuba"), hashlib.sha256())
scene = mi.load_dict(d, optimize=False)  # no merging: every shape keeps its id (per-shape rows below)
shapes = scene.shapes()
# map shape ptr -> info
info = {}
def Key(s):  # Mitsuba merges meshes with the same BSDF and media into one shape without an id
    return s.id() if s.id() in d else ("merged", s.is_emitter(), s.interior_medium() is not None)
for s in shapes:
    k = s.id()
    if k not in d:  # a shape Mitsuba renamed: its kind from the shape itself
        med = s.interior_medium()
        info[Key(s)] = ("emitter" if s.is_emitter() else "translucent" if med is not None else "diffuse", None)
        continue
    sd = d[k]
    kind = "emitter" if "emitter" in sd else ("translucent" if "interior" in sd else "diffuse")
    mfp = None
    if kind == "translucent":
        st = np.array(sd["interior"]["sigma_t"]["value"]) * sd["interior"]["scale"]
        mfp = 1.0 / st.min()
    info[k] = (kind, mfp)
# main area light: the brightest (radiance * area) emitter mesh
lights = []
for k, sd in d.items():
    if isinstance(sd, dict) and "emitter" in sd:
        pass
for sh in shapes:
    if sh.is_emitter():
        lights.append(sh)
def LightPower(sh):
    k = sh.id()
    if k not in d: return 0.0
    L = np.array(d[k]["emitter"]["radiance"]["value"]).mean()
    return L * sh.surface_area()
lights.sort(key=LightPower, reverse=True)
main = lights[0] if lights else None
sampler = mi.load_dict({"type": "independent"}); sampler.seed(1)
lightpts = []
if main is not None:
    for i in range(64):
        ps = main.sample_position(0.0, mi.Point2f(sampler.next_2d()))
        lightpts.append((np.array(ps.p), np.array(ps.n)))

sensor = scene.sensors()[0]
W, H = sc.film
labels = np.full((H, W), "", dtype=object)
thick = np.full((H, W), np.nan)
vis = np.zeros((H, W))
names = {}
shapeOf = np.full((H, W), None, dtype=object)
for y in range(H):
    for x in range(W):
        ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f((x + 0.5) / W, (y + 0.5) / H), mi.Point2f(0.5, 0.5))
        si = scene.ray_intersect(ray)
        if not si.is_valid():
            labels[y, x] = "background"; continue
        k = Key(si.shape)
        kind, mfp = info[k]
        if kind == "emitter":
            labels[y, x] = "emitter"; continue
        p = np.array(si.p); n = np.array(si.n)
        wo = -np.array(ray.d)
        if np.dot(n, wo) < 0: n = -n
        # visibility of the main light
        v = 0
        for lp, ln in lightpts:
            dv = lp - p; dist = np.linalg.norm(dv); dv /= dist
            if np.dot(dv, n) <= 0 or np.dot(-dv, ln) <= 0: continue
            r = mi.Ray3f(mi.Point3f(p + n * 1e-4), mi.Vector3f(dv))
            r.maxt = dist * (1 - 1e-4)
            if not scene.ray_test(r): v += 1
        vis[y, x] = v / max(1, len(lightpts))
        if kind == "translucent":
            shapeOf[y, x] = k
            r = mi.Ray3f(mi.Point3f(p - n * 1e-4), mi.Vector3f(-n))
            s2 = scene.ray_intersect(r)
            t = s2.t if s2.is_valid() else np.inf
            thick[y, x] = t / mfp if mfp else np.nan
            if mfp and t / mfp < a.thin: labels[y, x] = "transl_thin"
            elif vis[y, x] > 0.1: labels[y, x] = "transl_lit"
            else: labels[y, x] = "transl_unlit"
        else:
            labels[y, x] = "diffuse_direct" if vis[y, x] > 0.1 else "diffuse_shadow"

def MediumName(mat):
    """The measured medium whose coefficients (times some scale) the material has, or ""."""
    for nm, (sa, ss, _) in tm.MeasuredMedia().items():
        k = mat["sigma_s"][0] / ss[0] if ss[0] > 0 else 0
        if k > 0 and np.allclose(mat["sigma_a"], sa * k) and np.allclose(mat["sigma_s"], ss * k):
            return f"{nm} x{k:g}"
    return ""

def Read(p):
    b = mi.Bitmap(p).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False)
    return np.array(b, dtype=np.float64)
ref = Read(a.ref)
B = a.block
Hb, Wb = H // B * B, W // B * B
regs = ["transl_lit", "transl_unlit", "transl_thin", "diffuse_direct", "diffuse_shadow", "background", "emitter"]
for tp in a.test:
    img = Read(tp)
    print(f"== {os.path.basename(tp)} vs {os.path.basename(a.ref)}")
    mt, mr = img.mean(axis=(0, 1)), ref.mean(axis=(0, 1))
    print("  image mean ratio rgb: " + " ".join(f"{x:.3f}" for x in mt / mr))
    bt = img[:Hb, :Wb].reshape(Hb // B, B, Wb // B, B, 3).mean(axis=(1, 3))
    br = ref[:Hb, :Wb].reshape(Hb // B, B, Wb // B, B, 3).mean(axis=(1, 3))
    e2 = ((bt - br) ** 2).sum(axis=2)  # per block
    print(f"  block{B} RMSE/mean {100*np.sqrt(((bt-br)**2).mean())/br.mean():.1f}%")
    lab = labels[:Hb, :Wb]
    tot = e2.sum()
    print(f"  {'region':15s} {'px%':>5s} {'ref mean':>22s} {'test/ref-1 (rgb)':>24s} {'contrib to mean diff':>22s} {'blockSE%':>8s}")
    for rg in regs:
        m = labels == rg
        if m.sum() == 0: continue
        st = img[m].sum(axis=0); sr = ref[m].sum(axis=0)
        rel = st / sr - 1
        contrib = (st - sr) / ref.sum(axis=(0, 1))
        # fraction of block SE: each block's SE shared by its pixel fractions
        frac = (lab == rg).reshape(Hb // B, B, Wb // B, B).mean(axis=(1, 3))
        bse = (e2 * frac).sum() / tot
        print(f"  {rg:15s} {100*m.mean():5.1f} [{' '.join(f'{v:.4f}' for v in sr/m.sum())}] "
              f"[{' '.join(f'{100*v:+6.1f}%' for v in rel)}] [{' '.join(f'{100*v:+5.1f}%' for v in contrib)}] {100*bse:7.1f}%")
    # thickness bins of translucent
    tb = [0, 1, 2, 4, 8, 16, 1e9]
    tr = ~np.isnan(thick)
    line = []
    for lo, hi in zip(tb[:-1], tb[1:]):
        m = tr & (thick >= lo) & (thick < hi)
        if m.sum() < 5: continue
        line.append(f"[{lo},{hi}) mfp n={m.sum()}: {100*(img[m].sum()/ref[m].sum()-1):+.1f}%")
    print("  translucent by thickness/mfp: " + "; ".join(line))
    for k in sorted(set(str(v) for v in shapeOf.ravel() if v is not None)):
        m = np.vectorize(lambda v: v is not None and str(v) == k)(shapeOf)
        st = img[m].sum(axis=0); sr = ref[m].sum(axis=0)
        mfp = next(v[1] for kk, v in info.items() if str(kk) == k)
        desc = ""
        if k.startswith("shape") and k[5:].isdigit():
            s0 = sc.shapes[int(k[5:])]; mat = s0["material"]
            desc = f" ({s0['where'].split('/')[-1]} {MediumName(mat)})"
        print(f"  {k:8s}{desc} n={m.sum():5d} mfp={mfp or float('nan'):.3f} median thick={np.nanmedian(thick[m]):.2f} mfp lit={100*(vis[m]>0.1).mean():.0f}% ref [{' '.join(f'{v:.4f}' for v in sr/m.sum())}] rel [{' '.join(f'{100*v:+6.1f}%' for v in st/sr-1)}]")
np.save(os.path.splitext(a.ref)[0] + "-labels.npy", labels.astype(str))

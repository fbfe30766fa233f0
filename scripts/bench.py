#!/usr/bin/env python3
"""Speed against error: the study of scripts/bench.sh (run that; it picks the interpreters).

For every scene of data/scenes/bench/ (scripts/bench_scenes.py writes them):
  1. the exact reference of the discretised problem (dms_render --method reference), cached;
  2. sweeps of each method's quality knobs (dms: epsilon, delta, lightclusters; dms with
     selective false; jb: maxerror; arbree: relerror), each run recording wall and CPU time,
     the per-stage seconds and counts of --stats-json, the peak resident set, and its error
     against the reference (RMSE/mean over pixels and channels);
  3. Mitsuba 3 (volpath, scalar_rgb) as physical ground truth and as the path-tracing
     competitor: one progressive render (doubling passes, cached by scripts/to_mitsuba.py)
     gives the converged image and Mitsuba's own error against time; every method's image is
     compared with it too (RMSE/mean of 8x8-pixel block means, which keeps the path tracer's
     fireflies from dominating);
  4. optionally scaling (time against surface samples and VPLs, 1 and 2 threads) and the ray
     ceiling (bench_embree's raw shadow-ray rate against each method's irradiance stage).
Outputs (OUT, default bench/results/): <scene>.csv, <scene>-time-error.png, <scene>-strip.png,
breakdown.md, summary.md, summary.csv, machine.md, scaling.csv/.png, raycap.csv.

Usage: python3 scripts/bench.py [--quick | --smoke] [--scene NAME ...] [--out DIR]
           [--threads N] [--build DIR] [--mitsuba-python PY] [--no-mitsuba] [--shared]
           [--parts core,scaling,raycap] [--fresh]
"""
import argparse
import csv
import hashlib
import json
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ["closeup", "backlit", "difficult", "many", "occlusion", "massive"]
BLOCK = 8  # block size of the error against Mitsuba


def Log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


# ---------------------------------------------------------------------------------------------
# Study plan
# ---------------------------------------------------------------------------------------------
def Plan(mode):
    """(method, label, {param: value}) of every run; the first run of a method is its default."""
    if mode == "smoke":
        return [("dms", "dms", {}), ("dms", "dms eps=delta=0.02", {"epsilon": 0.02, "delta": 0.02}),
                ("dms", "dms w/o selective", {"selective": "false"}), ("jb", "jb", {}),
                ("arbree", "arbree relerror=0.5", {"relerror": 0.5})]
    if mode == "quick":
        return [("dms", "dms", {}),
                ("dms", "dms eps=delta=0.02", {"epsilon": 0.02, "delta": 0.02}),
                ("dms", "dms eps=delta=0.0025", {"epsilon": 0.0025, "delta": 0.0025}),
                ("dms", "dms w/o selective", {"selective": "false"}),
                ("jb", "jb", {}), ("jb", "jb maxerror=0.2", {"maxerror": 0.2}),
                ("jb", "jb maxerror=0.0125", {"maxerror": 0.0125}),
                ("arbree", "arbree relerror=0.5", {"relerror": 0.5})]
    runs = [("dms", "dms", {})]
    for e in (0.04, 0.0025):
        runs.append(("dms", f"dms epsilon={e:g}", {"epsilon": e}))
    for d in (0.04, 0.0025):
        runs.append(("dms", f"dms delta={d:g}", {"delta": d}))
    runs.append(("dms", "dms eps=delta=0.001", {"epsilon": 0.001, "delta": 0.001}))
    for lc in (100, 1000):
        runs.append(("dms", f"dms lightclusters={lc}", {"lightclusters": lc}))
    runs.append(("dms", "dms w/o selective", {"selective": "false"}))
    runs.append(("dms", "dms w/o selective lightclusters=100", {"selective": "false", "lightclusters": 100}))
    runs.append(("jb", "jb", {}))
    for m in (0.4, 0.2, 0.1, 0.025):
        runs.append(("jb", f"jb maxerror={m:g}", {"maxerror": m}))
    runs.append(("arbree", "arbree relerror=0.5", {"relerror": 0.5}))
    return runs


def Family(label):
    """Curve a run belongs to on the plots: dms, dms w/o selective, jb, arbree."""
    if label.startswith("dms w/o selective"):
        return "dms w/o selective"
    return label.split()[0]


# ---------------------------------------------------------------------------------------------
# Images
# ---------------------------------------------------------------------------------------------
def ReadPfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.fromfile(f, dtype="<f4" if scale < 0 else ">f4")
    ch = 3 if kind == b"PF" else 1
    img = data.reshape(h, w, ch)[::-1].astype(np.float64)
    return np.repeat(img, 3, axis=2) if ch == 1 else img


def RmseOverMean(img, ref):
    return float(np.sqrt(((img - ref) ** 2).mean()) / ref.mean())


def BlockMeans(img, b=BLOCK):
    H, W = img.shape[0] // b * b, img.shape[1] // b * b
    return img[:H, :W].reshape(H // b, b, W // b, b, 3).mean(axis=(1, 3))


def BlockError(img, ref, b=BLOCK):
    bi, br = BlockMeans(img, b), BlockMeans(ref, b)
    return float(np.sqrt(((bi - br) ** 2).mean()) / br.mean())


def Tonemap(img, exposure):
    x = np.clip(img * exposure, 0, None)
    x = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.clip(x, 0, 1)


# ---------------------------------------------------------------------------------------------
# Running
# ---------------------------------------------------------------------------------------------
def Sha(*parts):
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else str(p).encode())
    return h.hexdigest()[:20]


def FileSha(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def RunTimed(cmd, log=None):
    """Runs cmd; returns (returncode, wall s, CPU s (user+sys of the child), peak RSS MB)."""
    t0 = time.time()
    out = open(log, "w") if log else subprocess.DEVNULL
    p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.time() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    if log:
        out.close()
    return p.returncode, wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024.0


class Study:
    def __init__(self, a):
        self.a = a
        self.dms = os.path.join(a.build, "apps", "dms_render")
        if not os.path.exists(self.dms):
            sys.exit(f"bench: {self.dms} not built (cmake --build {a.build} --target dms_render)")
        self.binsha = FileSha(self.dms)
        self.work = a.work or os.path.join(ROOT, ".cache", "bench", a.mode)
        os.makedirs(self.work, exist_ok=True)
        os.makedirs(a.out, exist_ok=True)
        self.threads = a.threads
        self.whens = []

    # scene files -------------------------------------------------------------------------
    def PrepareScene(self, name):
        """A copy of the scene for this mode (film size), with absolute mesh paths; returns
        (path, key of its content and meshes)."""
        src_dir = os.path.join(ROOT, "data", "scenes", "bench")
        if self.a.shared:
            text = open(os.path.join(src_dir, f"{name}-shared.pbrt.in")).read()
            text = text.replace("@DMS_SHARED_DATA_DIR@", self.a.shared_dir)
        else:
            text = open(os.path.join(src_dir, f"{name}.pbrt")).read()
        text = text.replace('"meshes/', '"' + os.path.join(src_dir, "meshes") + "/")
        if self.a.mode in ("quick", "smoke"):
            w, h = (64, 48) if self.a.mode == "quick" else (32, 24)
            text = re.sub(r'"integer xresolution" \[ \d+ \]', f'"integer xresolution" [ {w} ]', text)
            text = re.sub(r'"integer yresolution" \[ \d+ \]', f'"integer yresolution" [ {h} ]', text)
            if self.a.mode == "smoke":  # a tiny problem: few samples and VPLs
                text = text.replace("WorldBegin", "WorldBegin", 1)
                text = re.sub(r'Integrator "dms"(\n    "[^\n]*)*',
                              'Integrator "dms" "integer surfacesamples" [ 1500 ] "integer envvpls" [ 64 ]'
                              ' "integer areavpls" [ 64 ] "integer indirectvpls" [ 64 ]'
                              ' "integer translucenthits" [ 16 ]', text)
        tag = name + ("-shared" if self.a.shared else "")
        path = os.path.join(self.work, f"{tag}.pbrt")
        with open(path, "w") as f:
            f.write(text)
        meshes = sorted(set(re.findall(r'"string filename" \[ "([^"]+\.ply)" \]', text)))
        key = Sha(text, *[FileSha(m) for m in meshes])
        return path, key, tag

    # dms_render runs ---------------------------------------------------------------------
    def Render(self, scene, skey, tag, method, label, params, threads=None, extra=()):
        threads = threads or self.threads
        sets = [f"{k}={v}" for k, v in params.items()]
        key = Sha(self.binsha, skey, method, sorted(sets), threads, list(extra))
        base = os.path.join(self.work, "runs", f"{tag}-{method}-{key}")
        os.makedirs(os.path.dirname(base), exist_ok=True)
        meta = base + ".json"
        cacheable = method == "reference" or not self.a.fresh
        if cacheable and os.path.exists(meta):
            r = json.load(open(meta))
            r["cached"] = True
            r["t"] = r["cpu"]
            self.whens.append(r["when"])
            return r
        cmd = [self.dms, scene, "--method", method, "--outfile", base + ".pfm", "--quiet",
               "--nthreads", str(threads), "--stats-json", base + "-stats.json"] + list(extra)
        for s in sets:
            cmd += ["--set", s]
        rc, wall, cpu, rss = RunTimed(cmd, base + ".log")
        if rc != 0:
            raise RuntimeError(f"dms_render failed ({rc}): {' '.join(cmd)}\n" + open(base + ".log").read()[-2000:])
        st = json.load(open(base + "-stats.json"))
        r = {"method": method, "label": label, "params": params, "threads": threads,
             "wall": wall, "cpu": cpu, "rss_mb": rss, "stats": st, "image": base + ".pfm",
             "load": os.getloadavg()[0], "when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        json.dump(r, open(meta, "w"), indent=1)
        self.whens.append(r["when"])
        r["cached"] = False
        r["t"] = r["cpu"]
        return r

    # Mitsuba -----------------------------------------------------------------------------
    def Mitsuba(self, scene, tag):
        """Progressive volpath render (cached by to_mitsuba.py); returns the converged image,
        [(spp, seconds, error)] of its passes, its own noise and the snapshot images."""
        py = self.a.mitsuba_python
        cache = os.path.join(ROOT, ".cache", "mitsuba")
        cmd = [py, os.path.join(ROOT, "scripts", "to_mitsuba.py"), scene, "--spp", str(self.a.mitsuba_spp),
               "--cache", cache, "--progressive", "--threads", str(max(2, self.threads)), "--quiet"]
        t0 = time.time()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1]
        took = time.time() - t0
        meta = json.load(open(out[:-4] + ".json"))
        exrs = [out] + [os.path.join(cache, f) for f in meta["snapshots"].values()]
        npys = self.ExrToNpy(exrs)
        full = np.load(npys[0])
        total = meta["spp"]
        # CPU seconds of the render passes (to_mitsuba.py records them; wall if an older cache)
        times = {int(n): t for n, t in meta.get("cpu_vs_spp", meta["time_vs_spp"])}
        snaps = {}
        rows = []
        for n_str, npy in zip(meta["snapshots"].keys(), npys[1:]):
            n = int(n_str)
            img = np.load(npy)
            snaps[n] = img
            rest = (total * full - n * img) / (total - n)
            # the rest's own noise inflates the measured error: remove its share (independent passes)
            e = BlockError(img, rest) * math.sqrt((1 / n) / (1 / n + 1 / (total - n)))
            rows.append((n, times[n], e))
        rows.sort()
        noise = None
        if total // 2 in snaps:
            half = snaps[total // 2]
            noise = BlockError(half, 2 * full - half) / 2
            rows.append((total, times[total], noise))
        return {"image": full, "curve": rows, "noise": noise, "snapshots": snaps, "meta": meta,
                "seconds": meta["seconds"], "seconds_t": times[total], "spp": total,
                "time_kind": "cpu" if "cpu_vs_spp" in meta else "wall", "cached_run": took < 0.5 * meta["seconds"]}

    def ExrToNpy(self, exrs):
        outs = [os.path.join(self.work, "npy", os.path.basename(e)[:-4] + ".npy") for e in exrs]
        os.makedirs(os.path.join(self.work, "npy"), exist_ok=True)
        todo = [(e, o) for e, o in zip(exrs, outs) if not os.path.exists(o)]
        if todo:
            code = ("import sys, numpy as np, mitsuba as mi\nmi.set_variant('scalar_rgb')\n"
                    "a = sys.argv[1:]\nfor e, o in zip(a[0::2], a[1::2]):\n"
                    "    b = mi.Bitmap(e).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False)\n"
                    "    np.save(o, np.array(b, dtype=np.float64))\n")
            subprocess.run([self.a.mitsuba_python, "-c", code] + [x for p in todo for x in p], check=True)
        return outs


# ---------------------------------------------------------------------------------------------
# Analysis
# ---------------------------------------------------------------------------------------------
def MsSeconds(st):
    """Wall seconds of the multiple-scattering stages (surface samples to pass 2)."""
    s = st["seconds"]
    return s["image_multiple_scattering"] - s["single_scattering"]


def MsCpu(r):
    """CPU seconds of the multiple-scattering stages, estimated: the run's CPU seconds times
    their share of its wall time."""
    return r["cpu"] * MsSeconds(r["stats"]) / max(r["stats"]["seconds"]["total"], 1e-9)


def Pareto(points):
    """Points (t, e) not beaten by a faster one, sorted by time."""
    out = []
    for t, e in sorted(points):
        if not out or e < out[-1][1]:
            out.append((t, e))
    return out


def TimeToError(points, target):
    """Time a method needs to reach error `target` on its Pareto front (log-log interpolation).
    Returns (time, how): how is "interp", "faster" (even its fastest run is better: an upper
    bound) or None (never reached in the sweep)."""
    f = Pareto(points)
    if not f:
        return None, None
    if f[0][1] <= target:
        return f[0][0], "faster"
    for (t0, e0), (t1, e1) in zip(f, f[1:]):
        if e1 <= target <= e0:
            if e0 == e1:
                return t1, "interp"
            w = (math.log(e0) - math.log(target)) / (math.log(e0) - math.log(e1))
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0))), "interp"
    return None, None


def MitsubaFit(curve):
    """c of the Monte Carlo law e = c t^-1/2 fitted (in log space) to Mitsuba's passes: the
    measured curve is noisy (a rare bright path lands in one pass), the fit is monotone."""
    pts = [(t, e) for _, t, e in curve[:-1] if t > 0 and e > 0] or [(t, e) for _, t, e in curve if t > 0 and e > 0]
    return math.exp(sum(math.log(e) + 0.5 * math.log(t) for t, e in pts) / len(pts))


def MitsubaTimeToError(curve, target):
    """Mitsuba's time to reach `target` on the fitted e = c t^-1/2."""
    return (MitsubaFit(curve) / target) ** 2, "fit"


def MitsubaErrorAt(curve, t):
    return MitsubaFit(curve) / math.sqrt(t), "fit"


def Fmt(x, f="{:.3g}"):
    return "-" if x is None else f.format(x)


# ---------------------------------------------------------------------------------------------
# One scene
# ---------------------------------------------------------------------------------------------
def RunScene(S, name):
    """Phase 1: the reference and every run of the plan (dms_render only)."""
    scene, skey, tag = S.PrepareScene(name)
    Log(f"{tag}: reference (cached after the first run)")
    ref = S.Render(scene, skey, tag, "reference", "reference", {})
    Log(f"{tag}: reference {'cached' if ref['cached'] else 'rendered'}: {ref['cpu']:.1f} CPU s, {ref['wall']:.1f} s wall")
    refimg = ReadPfm(ref["image"])
    rows = []
    plan = Plan(S.a.mode)
    for k, (method, label, params) in enumerate(plan):
        r = S.Render(scene, skey, tag, method, label, params)
        r["err_ref"] = RmseOverMean(ReadPfm(r["image"]), refimg)
        rows.append(r)
        Log(f"{tag}: [{k + 1}/{len(plan)}] {label:38s} {r['cpu']:7.2f} CPU s ({r['wall']:6.1f} s wall)  "
            f"RMSE/mean {100 * r['err_ref']:6.3f}%" + ("  (cached)" if r["cached"] else ""))
    ref["err_ref"] = 0.0
    return scene, tag, ref, refimg, rows


def StudyScene(S, name, run, summary, breakdown):
    """Phase 2: Mitsuba (ground truth and its curve), the errors against it, tables and figures."""
    a = S.a
    scene, tag, ref, refimg, rows = run
    mit = None
    if a.mitsuba:
        Log(f"{tag}: Mitsuba 3 volpath {a.mitsuba_spp} spp (cached after the first run)")
        mit = S.Mitsuba(scene, tag)
        Log(f"{tag}: Mitsuba {mit['seconds_t']:.1f} CPU s for {mit['spp']} spp; noise of the converged "
            f"image {Fmt(mit['noise'] and 100 * mit['noise'], '{:.2f}')}% (block{BLOCK} RMSE/mean)")
    for r in rows:
        r["err_gt"] = BlockError(ReadPfm(r["image"]), mit["image"]) if mit else None
    ref["err_gt"] = BlockError(refimg, mit["image"]) if mit else None
    if mit:
        Log(f"{tag}: reference vs Mitsuba {100 * ref['err_gt']:.2f}% (the diffusion model's error on this scene); "
            + ", ".join(f"{r['label']} {100 * r['err_gt']:.2f}%" for r in rows if r["label"] in ("dms", "jb")))

    # CSV -----------------------------------------------------------------------------------
    fields = ["scene", "method", "label", "params", "threads", "wall_s", "cpu_s", "ms_s", "peak_rss_mb",
              "rmse_over_mean_vs_reference", f"block{BLOCK}_rmse_over_mean_vs_mitsuba", "surface_samples",
              "accurate_samples", "camera_samples", "vpls", "shadow_rays", "rays_ls_setup", "rays_ls_sampling",
              "rays_irradiance", "gather_nodes", "cut_size_mean", "s_parse", "s_bvh", "s_vpl", "s_surface_samples",
              "s_ls_setup", "s_ls_sampling", "s_sc_sampling", "s_irradiance", "s_pass2", "s_single_scattering",
              "s_image_diffuse", "s_total", "load_1min", "mitsuba_spp"]
    out_rows = []
    for r in [ref] + rows:
        st, sec, c = r["stats"], r["stats"]["seconds"], r["stats"]["counts"]
        out_rows.append([name, r["method"], r["label"], json.dumps(r["params"], sort_keys=True), r["threads"],
                         f"{r['wall']:.3f}", f"{r['cpu']:.3f}", f"{MsSeconds(st):.3f}", f"{r['rss_mb']:.1f}",
                         f"{r['err_ref']:.6g}", "" if r["err_gt"] is None else f"{r['err_gt']:.6g}",
                         c["surface_samples"], c["irradiance_full"], c["camera_samples"], c["vpls"], c["shadow_rays"],
                         c["shadow_rays_per_stage"]["ls_setup"], c["shadow_rays_per_stage"]["ls_sampling"],
                         c["shadow_rays_per_stage"]["irradiance"], c["gather_nodes"], f"{c['cut_size_mean']:.1f}",
                         *[f"{sec[k]:.4f}" for k in ("parse", "bvh", "vpl", "surface_samples", "ls_setup", "ls_sampling",
                                                      "sc_sampling", "irradiance", "rendering", "single_scattering",
                                                      "image_diffuse", "total")],
                         f"{r['load']:.1f}", ""])
    if mit:
        walls = {int(n): t for n, t in mit["meta"]["time_vs_spp"]}
        for n, t, e in mit["curve"]:
            out_rows.append([name, "mitsuba", f"mitsuba {n} spp", "{}", max(2, S.threads), f"{walls.get(n, 0):.3f}",
                             f"{t:.3f}", "", "", "", f"{e:.6g}"] + [""] * (len(fields) - 12) + [n])
    with open(os.path.join(a.out, f"{tag}.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        w.writerows(out_rows)

    # summary figures -----------------------------------------------------------------------
    fam = {}
    for r in rows:
        fam.setdefault(Family(r["label"]), []).append(r)
    dflt = {m: next(r for r in rows if r["label"] == m) for m in ("dms", "jb")}
    dflt["arbree"] = next((r for r in rows if r["method"] == "arbree"), None)
    dflt["dms w/o selective"] = next((r for r in rows if r["label"] == "dms w/o selective"), None)
    d, j = dflt["dms"], dflt["jb"]
    pts = {k: [(r["t"], r["err_ref"]) for r in v] for k, v in fam.items()}
    pts_ms = {k: [(MsCpu(r), r["err_ref"]) for r in v] for k, v in fam.items()}
    t_dms_at_jb, how1 = TimeToError(pts["dms"], j["err_ref"])
    t_dms_at_jb_ms, how1m = TimeToError(pts_ms["dms"], j["err_ref"])
    t_jb_at_dms, how2 = TimeToError(pts["jb"], d["err_ref"])
    s = {"scene": tag, "samples": d["stats"]["counts"]["surface_samples"], "vpls": d["stats"]["counts"]["vpls"],
         "camera_samples": d["stats"]["counts"]["camera_samples"],
         "dms_t": d["t"], "dms_err": d["err_ref"], "jb_t": j["t"], "jb_err": j["err_ref"],
         "ref_t": ref["t"],
         "dms_time_at_jb_error_over_jb": None if t_dms_at_jb is None else t_dms_at_jb / j["t"],
         "dms_time_at_jb_error_how": how1,
         "dms_ms_time_at_jb_error_over_jb_ms": None if t_dms_at_jb_ms is None else t_dms_at_jb_ms / MsCpu(j),
         "dms_over_jb_time_at_dms_error": None if t_jb_at_dms is None else d["t"] / t_jb_at_dms,
         "dms_over_jb_time_at_dms_error_how": how2}
    if dflt["arbree"]:
        ar = dflt["arbree"]
        t_dms_at_ar, how = TimeToError(pts["dms"], ar["err_ref"])
        s["arbree_t"], s["arbree_err"] = ar["t"], ar["err_ref"]
        s["dms_time_at_arbree_error_over_arbree"] = None if t_dms_at_ar is None else t_dms_at_ar / ar["t"]
    if mit:
        e_d = d["err_gt"]
        tm, howm = MitsubaTimeToError(mit["curve"], e_d)
        em, howe = MitsubaErrorAt(mit["curve"], d["t"])
        gt_pts = [(r["t"], r["err_gt"]) for r in fam["dms"]]
        td, howd = TimeToError(gt_pts, em)
        tjm, _ = MitsubaTimeToError(mit["curve"], j["err_gt"])
        s.update({"dms_err_gt": e_d, "jb_err_gt": j["err_gt"], "ref_err_gt": ref["err_gt"],
                  "mitsuba_time_at_dms_error": tm, "mitsuba_time_at_dms_error_how": howm,
                  "dms_over_mitsuba_time_at_dms_error": None if tm is None else d["t"] / tm,
                  "jb_over_mitsuba_time_at_jb_error": None if tjm is None else j["t"] / tjm,
                  "mitsuba_err_at_dms_time": em, "mitsuba_err_at_dms_time_how": howe,
                  "dms_time_to_mitsuba_equal_time_error": td, "dms_time_to_mitsuba_equal_time_error_how": howd,
                  "dms_best_err_gt": min(e for _, e in gt_pts), "mitsuba_noise": mit["noise"],
                  "mitsuba_seconds": mit["seconds_t"], "mitsuba_spp": mit["spp"]})
    summary.append(s)

    # Table-2-like rows ------------------------------------------------------------------------
    for label in ("dms", "dms w/o selective", "jb", "arbree"):
        r = dflt.get(label)
        if r is None:
            continue
        breakdown.append((tag, r))
    breakdown.append((tag, ref))

    Plot(S, tag, name, rows, ref, mit, fam)
    Strip(S, tag, rows, ref, refimg, mit, d)


# ---------------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------------
STYLE = {"dms": ("C0", "o"), "dms w/o selective": ("C9", "s"), "jb": ("C1", "^"), "arbree": ("C2", "D"),
         "reference": ("k", "*"), "mitsuba": ("C3", "v")}


def Plot(S, tag, name, rows, ref, mit, fam):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ncols = 2 if mit else 1
    fig, axes = plt.subplots(1, ncols, figsize=(6.2 * ncols, 4.6), squeeze=False)
    ax = axes[0][0]
    for k, v in fam.items():
        c, m = STYLE[k]
        p = Pareto([(r["t"], r["err_ref"]) for r in v])
        ax.plot([r["t"] for r in v], [max(r["err_ref"], 1e-6) for r in v], m, color=c, alpha=0.45, ms=5)
        ax.plot([t for t, _ in p], [e for _, e in p], "-" + m, color=c, label=k, ms=6)
    ax.axvline(ref["t"], color="k", ls=":", lw=1, label=f"reference ({ref['t']:.0f} CPU s)")
    ax.set_xscale("log"); ax.set_yscale("log")
    ax.set_xlabel(f"CPU seconds ({S.threads} threads)"); ax.set_ylabel("RMSE / mean against the exact reference")
    ax.set_title(f"{tag}: error of the discretised problem"); ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if mit:
        ax = axes[0][1]
        for k, v in fam.items():
            c, m = STYLE[k]
            ax.plot([r["t"] for r in v], [r["err_gt"] for r in v], m, color=c, label=k, ms=5)
        ax.plot([ref["t"]], [ref["err_gt"]], "*", color="k", ms=10, label="reference (diffusion, exact)")
        c, m = STYLE["mitsuba"]
        ax.plot([t for _, t, _ in mit["curve"]], [e for _, _, e in mit["curve"]], "-" + m, color=c,
                label=f"Mitsuba 3 volpath 16..{mit['spp']} spp")
        cf = MitsubaFit(mit["curve"])
        ts = np.geomspace(min(t for _, t, _ in mit["curve"]) / 4, max(t for _, t, _ in mit["curve"]), 20)
        ax.plot(ts, cf / np.sqrt(ts), "--", color=c, lw=1, label="Mitsuba fit: error ∝ time^-1/2")
        ax.set_xscale("log"); ax.set_yscale("log")
        ax.set_xlabel(f"CPU seconds ({S.threads} threads)")
        ax.set_ylabel(f"block{BLOCK} RMSE / mean against Mitsuba converged")
        ax.set_title(f"{tag}: error against the physics"); ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(S.a.out, f"{tag}-time-error.png"), dpi=90)
    plt.close(fig)


def Strip(S, tag, rows, ref, refimg, mit, d):
    """Reference, Mitsuba at DMS's time, and each method's run closest to DMS's time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = d["t"]
    panels = [(refimg, f"reference (exact)\n{ref['t']:.1f} CPU s" +
               (f", {100 * ref['err_gt']:.1f}% vs GT" if mit else ""))]
    if mit:
        n, tt, e = min(mit["curve"][:-1] or mit["curve"], key=lambda r: abs(math.log(r[1] / t)))
        img = mit["snapshots"].get(n, mit["image"])
        panels.append((img, f"Mitsuba {n} spp\n{tt:.1f} CPU s, {100 * e:.1f}% vs GT"))
    for fam in ("dms", "dms w/o selective", "jb", "arbree"):
        cand = [r for r in rows if Family(r["label"]) == fam]
        if not cand:
            continue
        r = d if fam == "dms" else min(cand, key=lambda r: abs(math.log(r["t"] / t)))
        cap = f"{r['label']}\n{r['t']:.1f} CPU s, {100 * r['err_ref']:.2f}% vs ref"
        if mit:
            cap += f", {100 * r['err_gt']:.1f}% vs GT"
        panels.append((ReadPfm(r["image"]), cap))
    if mit:
        panels.append((mit["image"], f"Mitsuba converged (GT)\n{mit['spp']} spp, {mit['seconds_t']:.0f} CPU s"))
    exposure = 0.5 / max(np.median(refimg), 1e-6)
    h, w = refimg.shape[:2]
    fig, axes = plt.subplots(1, len(panels), figsize=(2.3 * len(panels), 2.3 * h / w + 0.7))
    for ax, (img, cap) in zip(axes, panels):
        ax.imshow(Tonemap(img, exposure), interpolation="nearest")
        ax.set_title(cap, fontsize=7)
        ax.axis("off")
    fig.suptitle(f"{tag}: equal time (runs closest to dms's {t:.1f} CPU s); RMSE/mean vs the exact reference, "
                 f"block{BLOCK} vs Mitsuba (GT)", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(S.a.out, f"{tag}-strip.png"), dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------------
def WriteBreakdown(S, breakdown):
    lines = ["# Per-stage breakdown (shaped like the paper's Table 2)", "",
             f"Mode `{S.a.mode}`, {S.threads} threads. Stage columns: wall seconds of each stage from `dms_render "
             "--stats-json`; CPU s and wall s: the whole process (the machine is shared with other jobs, "
             "so wall times are inflated by an amount that varies from run to run: compare CPU seconds, "
             "within a scene). N: surface samples, "
             "L: VPLs, C: translucent camera samples, acc.: samples with accurate irradiance "
             "(all for jb/arbree/reference). setup: LightSlice's reduced matrix; sparse: pass-1 "
             "sparse samples and cluster sampling; irr.: accurate irradiance; pass 2: the gather "
             "(Eq. 4; jb's hierarchy walk, arbree's cuts, the reference's full sum); MS: the "
             "multiple-scattering stages (samples to pass 2, wall); SS: single scattering (the same work "
             "for every method). Errors: RMSE/mean against the exact "
             f"reference, block{BLOCK} RMSE/mean against Mitsuba's converged image.", "",
             "| scene | run | N | L | C | acc. | samples s | setup s | sparse s | irr. s | pass 2 s | MS s | "
             "SS s | CPU s | wall s | peak MB | Mrays (setup/sparse/irr.) | err vs ref | err vs Mitsuba |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for tag, r in breakdown:
        st, s, c = r["stats"], r["stats"]["seconds"], r["stats"]["counts"]
        rays = c["shadow_rays_per_stage"]
        lines.append(
            f"| {tag} | {r['label']} | {c['surface_samples']:,} | {c['vpls']:,} | {c['camera_samples']:,} | "
            f"{c['irradiance_full']:,} | {s['surface_samples']:.2f} | {s['ls_setup']:.2f} | "
            f"{s['ls_sampling'] + s['sc_sampling']:.2f} | {s['irradiance']:.2f} | {s['rendering']:.2f} | "
            f"{MsSeconds(st):.2f} | {s['single_scattering']:.2f} | {r['cpu']:.2f} | {r['wall']:.2f} | {r['rss_mb']:.0f} | "
            f"{rays['ls_setup'] / 1e6:.2f}/{rays['ls_sampling'] / 1e6:.2f}/{rays['irradiance'] / 1e6:.2f} | "
            f"{100 * r['err_ref']:.3f}% | {Fmt(r['err_gt'] and 100 * r['err_gt'], '{:.2f}%')} |")
    open(os.path.join(S.a.out, "breakdown.md"), "w").write("\n".join(lines) + "\n")


def WriteSummary(S, summary):
    lines = ["# Summary: speed against error", "",
             f"Mode `{S.a.mode}`, {S.threads} threads (machine: machine.md). Times are CPU seconds (user + "
             "system, all threads) of the whole `dms_render` process, and of Mitsuba's render passes (scene "
             "loading excluded): the 2 cores were shared with other jobs, which inflates wall times by a "
             "varying amount but leaves CPU seconds nearly unchanged. Wall times are in the CSVs.", "",
             "**Against the exact reference** (the discretised problem every method approximates):", "",
             "| scene | N | L | dms CPU s | dms err | jb CPU s | jb err | dms time at jb's error / jb time "
             "| same, multiple-scattering stages only | dms time / jb time at dms's error | arbree CPU s | arbree err | "
             "dms time at arbree's error / arbree time |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def ratio(v, how):
        if v is None:
            return "not reached"
        return (f"≤ {v:.2f}" if how == "faster" else f"{v:.2f}")
    for s in summary:
        lines.append(
            f"| {s['scene']} | {s['samples']:,} | {s['vpls']:,} | {s['dms_t']:.1f} | {100 * s['dms_err']:.2f}% | "
            f"{s['jb_t']:.1f} | {100 * s['jb_err']:.2f}% | {ratio(s['dms_time_at_jb_error_over_jb'], s['dms_time_at_jb_error_how'])} | "
            f"{ratio(s['dms_ms_time_at_jb_error_over_jb_ms'], s['dms_time_at_jb_error_how'])} | "
            f"{ratio(s['dms_over_jb_time_at_dms_error'], s['dms_over_jb_time_at_dms_error_how'])} | "
            f"{Fmt(s.get('arbree_t'), '{:.1f}')} | {Fmt(s.get('arbree_err') and 100 * s['arbree_err'], '{:.2f}%')} | "
            f"{Fmt(s.get('dms_time_at_arbree_error_over_arbree'), '{:.3f}')} |")
    if any("dms_err_gt" in s for s in summary):
        lines += ["", f"**Against Mitsuba 3's converged volumetric path tracing** (block{BLOCK} RMSE/mean; "
                  "the diffusion model's own error is the reference's row):", "",
                  "| scene | Mitsuba spp (CPU s) | its noise | reference err | dms err | jb err | "
                  "Mitsuba time to dms's error | dms time / that (equal error) | jb time / Mitsuba's at jb's error | "
                  "Mitsuba's error at dms's time | dms time to reach it |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for s in summary:
            if "dms_err_gt" not in s:
                continue
            ext = ext2 = ""
            reach = (f"{s['dms_time_to_mitsuba_equal_time_error']:.1f} s"
                     if s["dms_time_to_mitsuba_equal_time_error"] is not None
                     else f"never (best {100 * s['dms_best_err_gt']:.1f}%)")
            lines.append(
                f"| {s['scene']} | {s['mitsuba_spp']} ({s['mitsuba_seconds']:.0f}) | "
                f"{Fmt(s['mitsuba_noise'] and 100 * s['mitsuba_noise'], '{:.2f}%')} | {100 * s['ref_err_gt']:.1f}% | "
                f"{100 * s['dms_err_gt']:.1f}% | {100 * s['jb_err_gt']:.1f}% | {s['mitsuba_time_at_dms_error']:.1f} s{ext} | "
                f"{s['dms_over_mitsuba_time_at_dms_error']:.3f} | {Fmt(s['jb_over_mitsuba_time_at_jb_error'], '{:.3f}')} | "
                f"{100 * s['mitsuba_err_at_dms_time']:.1f}%{ext2} | {reach} |")
    lines += ["", "Ratios below 1: dms is faster. \"≤\": even dms's fastest run in the sweep is more accurate "
              "than the other method's default (an upper bound). \"not reached\": no run of the sweep reached "
              "that error. Mitsuba's time to an error and its error at a time are read from the Monte Carlo "
              "law error = c time^-1/2 fitted to its passes (the measured curve is noisy: a rare bright "
              "path through a dielectric boundary lands in one pass), not from the raw points. Each Mitsuba pass's error is measured against the independent rest of the "
              "converged render and corrected for the rest's own noise (as scripts/mitsuba_convergence.py)."]
    open(os.path.join(S.a.out, "summary.md"), "w").write("\n".join(lines) + "\n")
    keys = sorted({k for s in summary for k in s})
    with open(os.path.join(S.a.out, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(summary)


def WriteMachine(S, started):
    cpu = "unknown"
    try:
        for ln in open("/proc/cpuinfo"):
            if ln.startswith("model name"):
                cpu = ln.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        mem = open("/proc/meminfo").readline().split(":", 1)[1].strip()
    except OSError:
        pass
    ver = subprocess.run([S.dms, "--version"], capture_output=True, text=True).stdout.strip().splitlines()
    git = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    built = os.environ.get("DMS_BENCH_BUILT_FROM", "")
    mver = ""
    if S.a.mitsuba:
        mver = subprocess.run([S.a.mitsuba_python, "-c", "import mitsuba; print(mitsuba.__version__)"],
                              capture_output=True, text=True).stdout.strip()
    lines = ["# Machine", "", f"- CPU: {cpu}, {os.cpu_count()} logical cores; memory {mem}",
             f"- OS: {platform.platform()}; Python {platform.python_version()}",
             f"- dms_render: {ver[0] if ver else '?'} ({'built from ' + built if built else 'worktree at ' + git}); "
             + "; ".join(v.strip() for v in ver[1:3]),
             f"- Mitsuba {mver or '(not run)'} scalar_rgb, volpath",
             f"- threads: {S.threads} for every renderer; mode `{S.a.mode}`",
             (f"- renders run from {min(S.whens)} to {max(S.whens)} (UTC); " if S.whens else "") +
             f"this report written {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}; "
             f"load average at the end {os.getloadavg()[0]:.1f} (the 2 cores were shared with other jobs: "
             "absolute times are inflated, ratios measured close in time are the figures to read)"]
    open(os.path.join(S.a.out, "machine.md"), "w").write("\n".join(lines) + "\n")


# ---------------------------------------------------------------------------------------------
# Scaling and ray ceiling
# ---------------------------------------------------------------------------------------------
def Scaling(S, name):
    scene, skey, tag = S.PrepareScene(name)
    quick = S.a.mode != "full"
    samples = (10000, 40000) if quick else (20000, 80000, 320000, 1280000)
    vpls = (512, 2048) if quick else (1024, 4096)
    rows = []
    for method in ("dms", "jb"):
        for n in samples:
            for th in ((1, 2) if n == samples[1] else (2,)):
                r = S.Render(scene, skey, tag, method, method, {"surfacesamples": n}, threads=th)
                rows.append(("surface_samples", method, n, th, r))
                Log(f"scaling {tag}: {method} {n} samples, {th} threads: {r['wall']:.1f} s "
                    f"(MS {MsSeconds(r['stats']):.1f} s)")
        for v in vpls:
            p = {"envvpls": v // 4, "areavpls": v // 4, "indirectvpls": v // 2}
            r = S.Render(scene, skey, tag, method, method, p, threads=2)
            rows.append(("vpls", method, r["stats"]["counts"]["vpls"], 2, r))
            Log(f"scaling {tag}: {method} {r['stats']['counts']['vpls']} VPLs: {r['wall']:.1f} s")
    with open(os.path.join(S.a.out, "scaling.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "axis", "method", "value", "threads", "surface_samples", "vpls", "wall_s", "cpu_s",
                    "ms_s", "peak_rss_mb", "s_pass2", "s_irradiance"])
        for axis, m, v, th, r in rows:
            c, s = r["stats"]["counts"], r["stats"]["seconds"]
            w.writerow([tag, axis, m, v, th, c["surface_samples"], c["vpls"], f"{r['wall']:.3f}", f"{r['cpu']:.3f}",
                        f"{MsSeconds(r['stats']):.3f}", f"{r['rss_mb']:.1f}", f"{s['rendering']:.3f}",
                        f"{s['irradiance']:.3f}"])
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, axis, xl in ((axes[0], "surface_samples", "surface samples"), (axes[1], "vpls", "VPLs")):
        for m in ("dms", "jb"):
            for th in (1, 2):
                pts = sorted((r["stats"]["counts"][axis], MsCpu(r)) for a_, mm, v, t, r in rows
                             if a_ == axis and mm == m and t == th)
                if pts:
                    ax.plot(*zip(*pts), "-o" if th == 2 else "--s", color=STYLE[m][0], label=f"{m}, {th} thread(s)")
        ax.set_xscale("log"); ax.set_yscale("log"); ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel(xl); ax.set_ylabel("multiple-scattering CPU seconds (estimated)"); ax.legend(fontsize=8)
        ax.set_title(f"{tag}: time against {xl}")
    fig.tight_layout()
    fig.savefig(os.path.join(S.a.out, "scaling.png"), dpi=90)
    plt.close(fig)


def RayCeiling(S, names):
    exe = os.path.join(S.a.build, "bench", "bench_embree")
    if not os.path.exists(exe):
        Log(f"ray ceiling: {exe} not built, skipped")
        return
    out = []
    for name in names:
        scene, skey, tag = S.PrepareScene(name)
        csvp = os.path.join(S.work, f"embree-{tag}.csv")
        csvp = os.path.join(S.work, f"embree-{tag}-{Sha(FileSha(exe), skey)}.csv")
        rc = 0
        if not os.path.exists(csvp):  # cached per binary and scene
            rc, wall, cpu, rss = RunTimed([exe, scene, csvp + ".tmp"], os.path.join(S.work, f"embree-{tag}.log"))
            if rc == 0:
                os.replace(csvp + ".tmp", csvp)
        if rc != 0:
            Log(f"ray ceiling {tag}: bench_embree failed ({rc})")
            continue
        best, best_cpu = {}, {}
        for row in csv.DictReader(open(csvp)):
            if row["query"].startswith("intersect"):
                continue
            th = int(row["threads"])
            best[th] = max(best.get(th, 0.0), float(row["mrays_per_s"]))
            best_cpu[th] = max(best_cpu.get(th, 0.0), float(row["mrays_per_cpu_s"]))
        runs = {}
        for method, label, params in Plan(S.a.mode):
            if label in ("dms", "jb", "dms w/o selective"):
                runs[label] = S.Render(scene, skey, tag, method, label, params)
        for label, r in runs.items():
            c, s = r["stats"]["counts"]["shadow_rays_per_stage"], r["stats"]["seconds"]
            for stage in ("irradiance", "ls_setup"):
                rate = c[stage] / s[stage] / 1e6 if s[stage] > 0 else 0
                # the stage's CPU seconds are not measured: estimated from the run's CPU/wall ratio
                cpu_rate = rate * r["stats"]["seconds"]["total"] / max(r["cpu"], 1e-9)
                out.append([tag, label, stage, c[stage], f"{s[stage]:.3f}", f"{rate:.2f}", f"{cpu_rate:.2f}",
                            f"{best.get(S.threads, 0):.2f}", f"{best_cpu.get(S.threads, 0):.2f}",
                            f"{best.get(1, 0):.2f}", f"{best_cpu.get(1, 0):.2f}"])
        Log(f"ray ceiling {tag}: Embree {best} Mrays/s; " + ", ".join(
            f"{l} irradiance {r['stats']['counts']['shadow_rays_per_stage']['irradiance'] / max(r['stats']['seconds']['irradiance'], 1e-9) / 1e6:.2f} Mrays/s"
            for l, r in runs.items()))
    with open(os.path.join(S.a.out, "raycap.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "run", "stage", "shadow_rays", "stage_wall_s", "stage_mrays_per_wall_s",
                    "stage_mrays_per_cpu_s_est", f"embree_raw_mrays_per_wall_s_{S.threads}threads",
                    f"embree_raw_mrays_per_cpu_s_{S.threads}threads", "embree_raw_mrays_per_wall_s_1thread",
                    "embree_raw_mrays_per_cpu_s_1thread"])
        w.writerows(out)


def WriteIndex(S, names):
    """bench/results/README.md: the summary, then every scene's plot and equal-time strip."""
    a = S.a
    lines = ["# Speed against error: results", "",
             f"Written by `scripts/bench.sh{' --' + a.mode if a.mode != 'full' else ''}` "
             "(scripts/bench.py); the machine and the run's time are in [machine.md](machine.md). "
             "Scenes: `data/scenes/bench/` (scripts/bench_scenes.py). Per-run data: `<scene>.csv`; "
             "per-stage breakdown: [breakdown.md](breakdown.md)."
             + (" Scaling: [scaling.csv](scaling.csv), ![scaling](scaling.png)." if os.path.exists(
                 os.path.join(a.out, "scaling.png")) else "")
             + (" Ray ceiling: [raycap.csv](raycap.csv)." if os.path.exists(os.path.join(a.out, "raycap.csv")) else ""),
             ""]
    summ = open(os.path.join(a.out, "summary.md")).read().split("\n", 2)[2]
    lines += [summ, ""]
    for n in names:
        tag = n + ("-shared" if a.shared else "")
        lines += [f"## {tag}", "", f"![{tag}: time against error]({tag}-time-error.png)", "",
                  f"![{tag}: equal-time images]({tag}-strip.png)", "", f"Data: [{tag}.csv]({tag}.csv)", ""]
    open(os.path.join(a.out, "README.md"), "w").write("\n".join(lines))


def SmokeCheck(a, names, runs):
    """The CTest bench_smoke: every output written, every run's error against the exact reference
    small (all methods approximate the same sum; at this size they are within a few %)."""
    ok = True
    need = ["summary.md", "summary.csv", "breakdown.md"]
    for n in names:
        need += [f"{n}.csv", f"{n}-time-error.png", f"{n}-strip.png"]
    for f in need:
        if not os.path.getsize(os.path.join(a.out, f)) > 0:
            print(f"bench smoke: FAILED: {f} not written")
            ok = False
    for n in names:
        for r in runs[n][4]:
            if not (r["err_ref"] < 0.10):
                print(f"bench smoke: FAILED: {n} {r['label']}: RMSE/mean {r['err_ref']:.4f} against the reference (> 10%)")
                ok = False
    print("bench smoke: " + ("passed" if ok else "FAILED"))
    return ok


# ---------------------------------------------------------------------------------------------
def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", help="64x48 films, 8 runs a scene, Mitsuba 128 spp (< 10 min)")
    g.add_argument("--smoke", action="store_true", help="CI: a 32x24 film of one scene, a tiny problem, no Mitsuba")
    ap.add_argument("--scene", action="append", choices=SCENES, help="only this scene (repeatable)")
    ap.add_argument("--out", help="output directory (default: bench/results, or .cache/bench/<mode>/results)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--mitsuba-python", default=os.path.join(ROOT, ".cache", "mitsuba-venv", "bin", "python"))
    ap.add_argument("--mitsuba-spp", type=int)
    ap.add_argument("--no-mitsuba", action="store_true")
    ap.add_argument("--shared", action="store_true", help="the *-shared variants on DMS_SHARED_DATA_DIR's meshes")
    ap.add_argument("--parts", default="core", help="comma list of core, scaling, raycap (default core)")
    ap.add_argument("--fresh", action="store_true", help="rerun every method (the reference stays cached)")
    ap.add_argument("--work", help="scene copies, runs and caches (default .cache/bench/<mode>)")
    a = ap.parse_args()
    a.mode = "quick" if a.quick else "smoke" if a.smoke else "full"
    a.mitsuba = not a.no_mitsuba and a.mode != "smoke"
    if a.mitsuba_spp is None:
        a.mitsuba_spp = {"full": 2048, "quick": 128, "smoke": 16}[a.mode]
    if a.out is None:
        a.out = os.path.join(ROOT, "bench", "results") if a.mode == "full" else \
            os.path.join(ROOT, ".cache", "bench", a.mode, "results")
    if a.shared:
        a.shared_dir = os.environ.get("DMS_SHARED_DATA_DIR", "")
        if not a.shared_dir or not os.path.isdir(os.path.join(a.shared_dir, "meshes")):
            print("bench: --shared needs DMS_SHARED_DATA_DIR with meshes/: skipped")
            return 77
        if a.out == os.path.join(ROOT, "bench", "results"):
            a.out = os.path.join(a.out, "shared")
    if a.mitsuba and not os.path.exists(a.mitsuba_python):
        sys.exit(f"bench: no Mitsuba at {a.mitsuba_python} (scripts/mitsuba-venv.sh, or --no-mitsuba)")
    names = a.scene or (["closeup"] if a.mode == "smoke" else SCENES)
    parts = set(a.parts.split(","))
    S = Study(a)
    started = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    Log(f"bench: mode {a.mode}, scenes {' '.join(names)}, {a.threads} threads, out {a.out}")
    if "core" in parts:
        summary, breakdown, runs = [], [], {}
        for n in names:
            t0 = time.time()
            runs[n] = RunScene(S, n)
            Log(f"{n}: runs done in {time.time() - t0:.0f} s")
        for n in names:
            StudyScene(S, n, runs[n], summary, breakdown)
        WriteBreakdown(S, breakdown)
        WriteSummary(S, summary)
        print(open(os.path.join(a.out, "summary.md")).read())
        if a.mode == "smoke" and not SmokeCheck(a, names, runs):
            return 1
    if "scaling" in parts:
        Scaling(S, "closeup")
    if "raycap" in parts:
        RayCeiling(S, names)
    WriteMachine(S, started)
    if os.path.exists(os.path.join(a.out, "summary.md")):
        WriteIndex(S, names)
    Log(f"bench: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

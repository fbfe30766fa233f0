#!/usr/bin/env python3
"""Translucent bodies in isolation, dms_render against Mitsuba 3 (docs/validation.md, "Translucent
bodies in isolation"): spheres, the bench scenes' Potato vase and Skin1 statue, thin
Skin1 slabs, each alone under a uniform sky (or, for the thin slabs' transmission, a uniform area
light below), split into single scattering (SS) and multiple scattering (MS).

Usage (with the interpreter of scripts/mitsuba-venv.sh):
    .cache/mitsuba-venv/bin/python scripts/isolate_media.py [--only GLOB] [--dms build/apps/dms_render]
        [--out .cache/isolation] [--mitsuba-spp 512] [--dms-spp 16] [--threads 2] [--grey]

Per case: dms_render --method reference with the defaults, with `singlescattering false`, and
with `singlescattering false` + `kernel planar`; Mitsuba (scripts/to_mitsuba.py) full, with
--max-depth 4 (adds paths of one scattering event) and --max-depth 2 (mirror only; 3 for the
transmission slabs: also the unscattered light). SS = depth 4 - depth 2 (3), MS = full - depth 4;
dms: SS = default - no SS, MS = no SS - Mitsuba's depth 2 (3) image. Means over the pixels whose
four corner rays hit the body (the slabs: the centre half of the image). --grey renders Mitsuba
once per channel with a grey medium of that channel's coefficients (a chromatic medium's
high-albedo channel is heavy-tailed in volpath: Potato's red at albedo 0.9965). Every image is
kept in --out; an existing image is not rendered again (delete it to redo).
"""
import argparse, fnmatch, hashlib, os, subprocess, sys
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import to_mitsuba as tm  # noqa: E402

MEDIA = {"Potato": ([0.0024, 0.009, 0.12], [0.68, 0.7, 0.55]),
         "Skin1": ([0.032, 0.17, 0.48], [0.74, 0.88, 1.01])}
MESHES = os.path.join(ROOT, "data", "scenes", "bench", "meshes")


def Header(lookat, fov, res, sky=True):
    return (f'Scale -1 1 1\nLookAt {lookat}\nCamera "perspective" "float fov" [ {fov} ]\n'
            f'Film "rgb" "integer xresolution" [ {res} ] "integer yresolution" [ {res} ]\n'
            'Sampler "zsobol" "integer pixelsamples" [ 4 ]\nPixelFilter "box"\nIntegrator "dms"\n'
            'WorldBegin\n' + ('LightSource "infinite" "rgb L" [ 1 1 1 ]\n' if sky else ""))


def Material(medium, scale):
    return f'  Material "subsurface" "string name" [ "{medium}" ] "float scale" [ {scale} ] "float eta" [ 1.33 ]\n'


def Box(hx, y0, hz):
    return ('  Shape "trianglemesh"\n'
            f'      "point3 P" [ -{hx} {y0} -{hz}   {hx} {y0} -{hz}   {hx} 0 -{hz}   -{hx} 0 -{hz}\n'
            f'                   -{hx} {y0}  {hz}   {hx} {y0}  {hz}   {hx} 0  {hz}   -{hx} 0  {hz} ]\n'
            '      "integer indices" [ 3 7 6  3 6 2    0 1 5  0 5 4    4 5 6  4 6 7\n'
            '                          0 3 2  0 2 1    0 4 7  0 7 3    1 2 6  1 6 5 ]\n')


def Cases():
    """name -> (scene text, medium, centre-only mask, depth of the 'unscattered' image)."""
    c = {}
    top = "0 100 0   0 0 0   0 0 -1"
    # No Potato half-space here: a slab many red diffusion lengths across needs ~1.6M surface
    # samples, far too many for --method reference; on a plane dms_render is the closed form of
    # tests/test_validation.cpp (docs/validation.md compares that with Mitsuba's half-space).
    for s in (14, 28, 57):  # radius 1 = 1 / 2 / 4 red diffusion lengths
        c[f"potato-sphere{s}"] = (Header("0 0 10   0 0 0   0 1 0", 3, 32) + "AttributeBegin\n" +
                                  Material("Potato", s) + '  Shape "sphere" "float radius" [ 1 ]\n'
                                  "AttributeEnd\n", "Potato", False, 2)
    c["potato-vase"] = (Header("0 0.6 6   0 0.6 0   0 1 0", 14, 48) + "AttributeBegin\n" +
                        Material("Potato", 10) + "  Scale 0.9 0.9 0.9\n"
                        f'  Shape "plymesh" "string filename" [ "{MESHES}/vase.ply" ]\nAttributeEnd\n',
                        "Potato", False, 2)
    c["skin1-statue"] = (Header("0 0.65 6   0 0.65 0   0 1 0", 13, 64) + "AttributeBegin\n" +
                         Material("Skin1", 10) + "  Scale 0.5 1.3 0.4\n"
                         f'  Shape "plymesh" "string filename" [ "{MESHES}/statue1.ply" ]\nAttributeEnd\n',
                         "Skin1", False, 3)
    for t in ("0.2", "0.4", "2"):
        slab = "AttributeBegin\n" + Material("Skin1", 10) + Box(4, "-" + t, 4) + "AttributeEnd\n"
        c[f"skin1-slab{t}-R"] = (Header(top, 2, 16) + "AttributeBegin\n"
                                 '  Material "diffuse" "rgb reflectance" [ 0 0 0 ]\n'
                                 '  Shape "trianglemesh" "point3 P" [ -500 -3 -500   500 -3 -500   500 -3 500   -500 -3 500 ]'
                                 ' "integer indices" [ 0 1 2  0 2 3 ]\nAttributeEnd\n' + slab, "Skin1", True, 2)
        c[f"skin1-slab{t}-T"] = (Header(top, 2, 16, sky=False) + "AttributeBegin\n"
                                 '  AreaLightSource "diffuse" "rgb L" [ 1 1 1 ]\n'
                                 '  Material "diffuse" "rgb reflectance" [ 0 0 0 ]\n'
                                 '  Shape "trianglemesh" "point3 P" [ -50 -3 -50   50 -3 -50   50 -3 50   -50 -3 50 ]'
                                 ' "integer indices" [ 0 2 1  0 3 2 ]\nAttributeEnd\n' + slab, "Skin1", True, 3)
    return c


def Grey(text, medium, k):
    a, s = MEDIA[medium]
    return text.replace(f'"string name" [ "{medium}" ]',
                        f'"rgb sigma_a" [ {a[k]} {a[k]} {a[k]} ] "rgb sigma_s" [ {s[k]} {s[k]} {s[k]} ]')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", default="*")
    ap.add_argument("--dms", default=os.path.join(ROOT, "build", "apps", "dms_render"))
    ap.add_argument("--out", default=os.path.join(ROOT, ".cache", "isolation"))
    ap.add_argument("--mitsuba-spp", type=int, default=512)
    ap.add_argument("--dms-spp", type=int, default=16)  # single scattering under the sky needs ~16
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--grey", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    import mitsuba as mi
    mi.set_variant("scalar_rgb")

    def Read(p):
        return np.array(mi.Bitmap(p).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False), dtype=np.float64)

    def Run(cmd, out):
        if not os.path.exists(out):
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        return out

    def Mitsuba(scene, out, *extra):
        return Run([sys.executable, os.path.join(ROOT, "scripts", "to_mitsuba.py"), scene, "--spp",
                    str(a.mitsuba_spp), "--out", out, "--threads", str(a.threads), "--quiet", *extra], out)

    def Dms(scene, out, *sets):
        cmd = [a.dms, scene, "--method", "reference", "--spp", str(a.dms_spp), "--nthreads", str(a.threads),
               "--quiet", "--outfile", out]
        for s in sets:
            cmd += ["--set", s]
        return Run(cmd, out)

    f = lambda v: "/".join(f"{x:.4f}" for x in v)
    pc = lambda x, y: "/".join(f"{100 * (p / q - 1):+.1f}" for p, q in zip(x, y))
    print("case: Mitsuba MS | dms MS oriented, planar (dms/Mitsuba - 1, %) | SS Mitsuba, dms (%) | total (%)")
    for name, (text, medium, centre, unscattered) in Cases().items():
        if not fnmatch.fnmatch(name, a.only):
            continue
        base = os.path.join(a.out, name)
        with open(base + ".pbrt", "w") as fh:
            fh.write(text)
        scene = base + ".pbrt"
        sc = tm.ParseScene(scene)
        W, H = sc.film
        if centre:
            mask = np.zeros((H, W), bool)
            mask[H // 4:3 * H // 4, W // 4:3 * W // 4] = True
        else:
            msc = mi.load_dict(tm.ToMitsuba(mi, sc, a.out, hashlib.sha256()))
            sensor = msc.sensors()[0]
            mask = np.ones((H, W), bool)
            for y in range(H):
                for x in range(W):
                    for ox, oy in ((0.02, 0.02), (0.98, 0.02), (0.02, 0.98), (0.98, 0.98)):
                        ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f((x + ox) / W, (y + oy) / H), mi.Point2f(0.5, 0.5))
                        si = msc.ray_intersect(ray)
                        mask[y, x] &= bool(si.is_valid()) and si.shape.interior_medium() is not None
        M = lambda p: Read(p)[mask].mean(0)
        if a.grey:
            full, d4 = np.zeros(3), np.zeros(3)
            for k in range(3):
                gs = f"{base}-grey{k}.pbrt"
                with open(gs, "w") as fh:
                    fh.write(Grey(text, medium, k))
                full[k] = M(Mitsuba(gs, f"{base}-grey{k}-mi.exr"))[k]
                d4[k] = M(Mitsuba(gs, f"{base}-grey{k}-mi-d4.exr", "--max-depth", "4"))[k]
        else:
            full = M(Mitsuba(scene, base + "-mi.exr"))
            d4 = M(Mitsuba(scene, base + "-mi-d4.exr", "--max-depth", "4"))
        dlow = M(Mitsuba(scene, base + f"-mi-d{unscattered}.exr", "--max-depth", str(unscattered)))
        dd = M(Dms(scene, base + "-dms.exr"))
        dn = M(Dms(scene, base + "-dms-noss.exr", "singlescattering=false"))
        dp = M(Dms(scene, base + "-dms-planar-noss.exr", "singlescattering=false", "kernel=planar"))
        ms, ss = full - d4, d4 - dlow
        print(f"{name}: {f(ms)} | {pc(dn - dlow, ms)}, {pc(dp - dlow, ms)} | {f(ss)}, {pc(dd - dn, ss)} | {pc(dd, full)}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Writes the benchmark scenes of scripts/bench.sh: data/scenes/bench/*.pbrt, their meshes
(data/scenes/bench/meshes/*.ply) and the variants on the public meshes (*-shared.pbrt.in).

Usage: python3 scripts/bench_scenes.py [--out DIR] [--check]
  --check  write into a temporary directory and compare with DIR byte for byte (exit 1 if they
           differ): the committed scenes are this script's output.

All geometry is made here (numpy only, deterministic): surfaces of revolution (chess pieces,
vases, cups, columns, pedestals), displaced icospheres (the "statues"), boxes and quads (rooms,
walls with door and window openings, the board). Meshes carry no normals: they are flat-shaded
in dms_render and in Mitsuba alike (scripts/to_mitsuba.py), so both render the same surface.

Units: 1 scene unit = 10 mm; the measured media (mm^-1) get "float scale" 10.

The six scenes recreate the paper's situations (Wu et al. 2015, Sec. 6) at a size that renders
on 2 cores in seconds to a minute per method:
  closeup     Sculpture: a large statue seen close, about a tenth of its surface in view
  backlit     Cathedral: translucent figures in front of a bright light behind them
  difficult   Room: light reaches the objects only through a door, plus a dim indoor light
  many        ChessGame: many pieces of two media, a vase and cups on a board
  occlusion   Exhibition: statues in a row of rooms, most of their surface hidden
  massive     Museum: translucent columns, statues and benches in a hall lit through windows
The *-shared.pbrt.in variants swap the made statues for the public meshes (Stanford models,
the Open Chess Set) of DMS_SHARED_DATA_DIR (the string @DMS_SHARED_DATA_DIR@ is replaced by
scripts/bench.sh); they are optional and skipped without the data.
"""
import argparse
import filecmp
import math
import os
import shutil
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# ---------------------------------------------------------------------------------------------
# Meshes
# ---------------------------------------------------------------------------------------------
def WritePly(path, P, T):
    """Binary little-endian PLY, float32 positions, int32 triangles (deterministic bytes)."""
    P = np.ascontiguousarray(P, dtype="<f4")
    T = np.asarray(T, dtype=np.int64)
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\ncomment made by scripts/bench_scenes.py\n"
                 "element vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face %d\nproperty list uchar int vertex_indices\nend_header\n"
                 % (len(P), len(T))).encode())
        f.write(P.tobytes())
        rec = np.zeros(len(T), dtype=[("n", "u1"), ("i", "<i4", (3,))])
        rec["n"] = 3
        rec["i"] = T
        f.write(rec.tobytes())


def Revolve(profile, segments=64):
    """Surface of revolution about +y of a profile [(r, y), ...] running from the bottom axis
    (r = 0) to the top axis (r = 0), as a closed, outward-wound triangle mesh. Interior points
    with r = 0 are not allowed; the profile may go back down (a cup's inner wall)."""
    prof = [(float(r), float(y)) for r, y in profile]
    assert prof[0][0] == 0 and prof[-1][0] == 0
    P = [(0.0, prof[0][1], 0.0)]
    rings = []
    for r, y in prof[1:-1]:
        assert r > 0
        base = len(P)
        for s in range(segments):
            a = 2 * math.pi * s / segments
            P.append((r * math.cos(a), y, -r * math.sin(a)))
        rings.append(base)
    top = len(P)
    P.append((0.0, prof[-1][1], 0.0))
    T = []
    # outward with the profile going up on the outside: (ring k, seg s) -> (k, s+1) -> (k+1, s)
    r0 = rings[0]
    for s in range(segments):
        T.append((0, r0 + (s + 1) % segments, r0 + s))
    for k in range(len(rings) - 1):
        a, b = rings[k], rings[k + 1]
        for s in range(segments):
            s1 = (s + 1) % segments
            T.append((a + s, a + s1, b + s1))
            T.append((a + s, b + s1, b + s))
    rl = rings[-1]
    for s in range(segments):
        T.append((rl + s, rl + (s + 1) % segments, top))
    P = np.array(P)
    T = np.array(T)
    return Orient(P, T)


def Orient(P, T):
    """Flips every triangle if the mesh's signed volume is negative (outward winding)."""
    v = np.einsum("ij,ij->i", P[T[:, 0]], np.cross(P[T[:, 1]], P[T[:, 2]])).sum() / 6
    return (P, T) if v > 0 else (P, T[:, [0, 2, 1]])


def Icosphere(level):
    t = (1 + 5 ** 0.5) / 2
    P = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    T = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    P = [np.array(p, dtype=np.float64) / np.linalg.norm(p) for p in P]
    for _ in range(level):
        mid = {}
        NT = []

        def M(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                m = P[a] + P[b]
                P.append(m / np.linalg.norm(m))
                mid[key] = len(P) - 1
            return mid[key]
        for a, b, c in T:
            ab, bc, ca = M(a, b), M(b, c), M(c, a)
            NT += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        T = NT
    return np.array(P), np.array(T)


def Statue(level=4, seed=1, stretch=(1.0, 1.6, 0.8), bumps=7, amp=0.12):
    """A displaced icosphere: a smooth random radial displacement (sum of a few low-frequency
    spherical waves) over an ellipsoid, standing on y = 0, about 1 unit tall."""
    P, T = Icosphere(level)
    rng = np.random.default_rng(seed)
    d = np.zeros(len(P))
    for _ in range(bumps):
        k = rng.normal(size=3)
        k /= np.linalg.norm(k)
        f = rng.uniform(1.5, 4.0)
        d += np.sin(f * (P @ k) * math.pi + rng.uniform(0, 2 * math.pi)) / bumps ** 0.5
    P = P * (1 + amp * d)[:, None] * np.array(stretch)
    P[:, 1] -= P[:, 1].min()
    P /= P[:, 1].max()
    return Orient(P, T)


def Box(x0, y0, z0, x1, y1, z1):
    P = np.array([(x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)], dtype=float)
    T = np.array([(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
                  (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)])
    return Orient(P, T)


# Profiles (r, y) of the made pieces, about 1 unit tall for a king.
def Smooth(pts, n=6):
    """Catmull-Rom through the interior control points (keeps the axis end points)."""
    pts = [np.array(p, dtype=float) for p in pts]
    out = [pts[0]]
    inner = pts[1:-1]
    ext = [inner[0]] + inner + [inner[-1]]
    for i in range(1, len(ext) - 2):
        p0, p1, p2, p3 = ext[i - 1], ext[i], ext[i + 1], ext[i + 2]
        for k in range(n):
            t = k / n
            out.append(0.5 * (2 * p1 + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t +
                              (-p0 + 3 * p1 - 3 * p2 + p3) * t ** 3))
    out.append(inner[-1])
    out.append(pts[-1])
    return [(0.0, float(out[0][1]))] + [(max(float(p[0]), 1e-3), float(p[1])) for p in out[1:-1]] + \
        [(0.0, float(out[-1][1]))]


PROFILES = {
    "pawn": [(0, 0), (0.19, 0), (0.19, 0.05), (0.15, 0.09), (0.1, 0.14), (0.07, 0.3),
             (0.12, 0.33), (0.06, 0.36), (0.1, 0.42), (0.11, 0.49), (0.07, 0.56), (0.02, 0.59),
             (0, 0.595)],
    "rook": [(0, 0), (0.22, 0), (0.22, 0.06), (0.17, 0.1), (0.13, 0.2), (0.12, 0.5),
             (0.17, 0.55), (0.17, 0.68), (0.12, 0.68), (0.12, 0.63), (0, 0.63)],
    "bishop": [(0, 0), (0.21, 0), (0.21, 0.06), (0.15, 0.1), (0.09, 0.22), (0.07, 0.5),
               (0.14, 0.53), (0.07, 0.56), (0.12, 0.66), (0.1, 0.76), (0.05, 0.82),
               (0.03, 0.85), (0.04, 0.87), (0, 0.9)],
    "king": [(0, 0), (0.23, 0), (0.23, 0.07), (0.17, 0.11), (0.11, 0.25), (0.08, 0.62),
             (0.16, 0.66), (0.09, 0.7), (0.14, 0.8), (0.16, 0.88), (0.06, 0.91), (0.04, 0.98),
             (0.07, 1.0), (0.04, 1.02), (0, 1.03)],
    "vase": [(0, 0), (0.25, 0), (0.3, 0.05), (0.45, 0.3), (0.5, 0.55), (0.42, 0.85),
             (0.22, 1.05), (0.18, 1.2), (0.24, 1.32), (0.2, 1.34), (0, 1.34)],
    # cup: outer wall up, rim, inner wall down to an inner floor (a closed shell)
    "cup": [(0, 0), (0.2, 0), (0.24, 0.04), (0.28, 0.35), (0.3, 0.42), (0.27, 0.42),
            (0.25, 0.36), (0.21, 0.08), (0, 0.07)],
    "column": [(0, 0), (0.42, 0), (0.42, 0.15), (0.32, 0.22), (0.28, 0.3), (0.25, 3.7),
               (0.3, 3.78), (0.42, 3.85), (0.42, 4.0), (0, 4.0)],
    "pedestal": [(0, 0), (0.45, 0), (0.45, 0.1), (0.35, 0.16), (0.3, 0.7), (0.4, 0.76),
                 (0.4, 0.84), (0, 0.84)],
}


def MakeMeshes(meshdir):
    os.makedirs(meshdir, exist_ok=True)
    for name, prof in PROFILES.items():
        pts = prof if name == "cup" else Smooth(prof, 4)
        P, T = Revolve(pts, 72 if name in ("vase", "column", "cup") else 48)
        WritePly(os.path.join(meshdir, f"{name}.ply"), P, T)
    for k, (seed, stretch) in enumerate([(3, (1.0, 1.7, 0.8)), (11, (0.9, 1.4, 0.9)),
                                         (21, (1.1, 1.9, 0.7))]):
        P, T = Statue(4, seed, stretch)
        WritePly(os.path.join(meshdir, f"statue{k}.ply"), P, T)
    P, T = Box(-0.5, 0, -0.5, 0.5, 1, 0.5)
    WritePly(os.path.join(meshdir, "box.ply"), P, T)


# ---------------------------------------------------------------------------------------------
# Scene text
# ---------------------------------------------------------------------------------------------
HEADER = """# Benchmark scene "{name}" ({situation}), written by scripts/bench_scenes.py (do not edit:
# change the script and rerun it). Units: 1 scene unit = {mm} mm (media "scale" {mm}).
# All geometry is made by the script (meshes/); rendered by scripts/bench.sh with every method
# and with Mitsuba 3 (scripts/to_mitsuba.py). {extra}
"""

CAMERA = """Scale -1 1 1   # pbrt-v4 convention: keeps the image un-mirrored for a right-handed world
LookAt {eye}   {look}   0 1 0
Camera "perspective" "float fov" [ {fov} ]
Film "rgb" "integer xresolution" [ {w} ] "integer yresolution" [ {h} ]
    "string filename" [ "{name}.exr" ]
Sampler "zsobol" "integer pixelsamples" [ {spp} ]
PixelFilter "box"
Integrator "dms"{integ}

WorldBegin
"""


def V(v):
    return " ".join(f"{x:g}" for x in v)


def Quad(p0, p1, p2, p3):
    """Two triangles (p0 p1 p2), (p0 p2 p3): the normal is (p1 - p0) x (p2 - p0)."""
    return ('  Shape "trianglemesh" "point3 P" [ %s   %s   %s   %s ]\n'
            '      "integer indices" [ 0 1 2  0 2 3 ]\n' % (V(p0), V(p1), V(p2), V(p3)))


def AreaLight(L, quad):
    return ("AttributeBegin\n"
            f'  AreaLightSource "diffuse" "rgb L" [ {V(L)} ]\n'
            '  Material "diffuse" "rgb reflectance" [ 0 0 0 ]\n' + Quad(*quad) + "AttributeEnd\n")


def DownLight(L, cx, y, cz, hx, hz):
    """A one-sided quad light at height y facing down (-y)."""
    return AreaLight(L, [(cx - hx, y, cz - hz), (cx + hx, y, cz - hz), (cx + hx, y, cz + hz),
                         (cx - hx, y, cz + hz)])


def Diffuse(rgb, body):
    return ("AttributeBegin\n"
            f'  Material "diffuse" "rgb reflectance" [ {V(rgb)} ]\n' + body + "AttributeEnd\n")


MEDIUM_SCALE = [10]  # mm per scene unit of the scene being written


def Medium(name, eta=1.33):
    return (f'  Material "subsurface" "string name" [ "{name}" ] "float scale" [ {MEDIUM_SCALE[0]:g} ]'
            f' "float eta" [ {eta:g} ]\n')


def Object(medium, mesh, translate=(0, 0, 0), scale=1.0, rotate_y=0.0, eta=1.33, shared=None):
    """A translucent plymesh. shared = (file under the data dir, extra transform lines) for the
    variant on the public meshes."""
    s = "AttributeBegin\n" + Medium(medium, eta) + f"  Translate {V(translate)}\n"
    if rotate_y:
        s += f"  Rotate {rotate_y:g} 0 1 0\n"
    if shared is not None:
        s += shared[1] + f'  Shape "plymesh" "string filename" [ "@DMS_SHARED_DATA_DIR@/{shared[0]}" ]\n'
    else:
        if scale != 1.0:
            sc = scale if isinstance(scale, tuple) else (scale, scale, scale)
            s += f"  Scale {V(sc)}\n"
        s += f'  Shape "plymesh" "string filename" [ "meshes/{mesh}.ply" ]\n'
    return s + "AttributeEnd\n"


def Floor(rgb, half, y=0.0):
    return Diffuse(rgb, Quad((-half, y, -half), (-half, y, half), (half, y, half), (half, y, -half)))


def Room(x0, x1, y0, y1, z0, z1, openings=(), rgb=(0.6, 0.6, 0.6), skip=()):
    """Inward-facing floor, ceiling and four walls of a box room. openings: {wall: [(a0, a1,
    b0, b1), ...]} rectangles cut into a wall (a along the wall, b the height). Walls: 'x0', 'x1',
    'z0', 'z1'. Each wall is split into quads around its openings."""
    ops = dict(openings)
    out = ""
    if "floor" not in skip:
        out += Quad((x0, y0, z0), (x0, y0, z1), (x1, y0, z1), (x1, y0, z0))
    if "ceiling" not in skip:
        out += Quad((x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1))

    def wall(name, a0, a1, point, inward_flip):
        rects = WallRects(a0, a1, y0, y1, ops.get(name, []))
        s = ""
        for (u0, u1, v0, v1) in rects:
            q = [point(u0, v0), point(u1, v0), point(u1, v1), point(u0, v1)]
            if inward_flip:
                q = q[::-1]
            s += Quad(*q)
        return s
    # quad (u0 v0) (u1 v0) (u1 v1) (u0 v1): normal +z on a z wall, -x on an x wall
    if "z0" not in skip:
        out += wall("z0", x0, x1, lambda u, v: (u, v, z0), False)
    if "z1" not in skip:
        out += wall("z1", x0, x1, lambda u, v: (u, v, z1), True)
    if "x0" not in skip:
        out += wall("x0", z0, z1, lambda u, v: (x0, v, u), True)
    if "x1" not in skip:
        out += wall("x1", z0, z1, lambda u, v: (x1, v, u), False)
    return Diffuse(rgb, out)


def WallRects(a0, a1, b0, b1, holes):
    """Rectangles covering [a0, a1] x [b0, b1] minus the holes (a grid split)."""
    us = sorted({a0, a1, *[h[0] for h in holes], *[h[1] for h in holes]})
    vs = sorted({b0, b1, *[h[2] for h in holes], *[h[3] for h in holes]})
    rects = []
    for i in range(len(us) - 1):
        for j in range(len(vs) - 1):
            cu, cv = (us[i] + us[i + 1]) / 2, (vs[j] + vs[j + 1]) / 2
            if any(h[0] < cu < h[1] and h[2] < cv < h[3] for h in holes):
                continue
            rects.append((us[i], us[i + 1], vs[j], vs[j + 1]))
    return rects


def Integ(**kw):
    s = ""
    for k, v in kw.items():
        t = "float" if isinstance(v, float) else "integer"
        s += f'\n    "{t} {k}" [ {v:g} ]'
    return s


def Scene(name, situation, cam, integ, world, extra=""):
    return (HEADER.format(name=name, situation=situation, extra=extra, mm=MEDIUM_SCALE[0]) + "\n" +
            CAMERA.format(name=name, integ=integ, **cam) + "\n" + world)


# Film of every scene: small, so that the exact reference and Mitsuba stay affordable.
W, H, SPP = 128, 96, 1
VPLS = dict(envvpls=512, areavpls=512, indirectvpls=1024)


def SceneCloseup(shared):
    cam = dict(eye="0.55 1.75 2.1", look="0.15 1.55 0", fov=30, w=W, h=H, spp=SPP)
    obj = Object("Skin1", "statue0", (0, 0, 0), (2.2, 2.6, 2.2),
                 shared=("meshes/stanford_dragon_100k.ply", "  Scale 0.03 0.03 0.03\n") if shared else None)
    world = ('LightSource "infinite" "rgb L" [ 0.25 0.28 0.35 ]\n' +
             DownLight((14, 13, 12), 1.8, 5.0, 2.5, 0.6, 0.6) + Floor((0.5, 0.5, 0.5), 20) + obj)
    return Scene("closeup", "paper: Sculpture, about 10% of the translucent surface in view", cam,
                 Integ(surfacesamples=40000, **VPLS), world)


def SceneBacklit(shared):
    cam = dict(eye="0 0.9 4.2", look="0 0.75 0", fov=32, w=W, h=H, spp=SPP)
    world = 'LightSource "infinite" "rgb L" [ 0.05 0.05 0.06 ]\n'
    # a bright window behind the figures and above the frame, facing the camera (+z): it lights
    # their far sides, and the light seen in front has crossed them
    world += AreaLight((14, 13, 12), [(-2.5, 2.4, -1.2), (2.5, 2.4, -1.2), (2.5, 4.5, -1.2), (-2.5, 4.5, -1.2)])
    world += Floor((0.4, 0.4, 0.4), 12)
    world += Object("Ketchup", "king", (-0.45, 0, 0), 1.2)
    if shared:
        world += Object("Skin1", None, (0.45, 0, 0), shared=(
            "meshes/happy_buddha_vrip_res3.ply", "  Scale 7 7 7\n  Translate 0 -0.053 0\n"))
    else:
        world += Object("Skin1", "statue1", (0.45, 0, 0), (0.5, 1.3, 0.4))
    world += Object("Skimmilk", "cup", (0.05, 0, 0.7), 0.9)
    return Scene("backlit", "paper: Cathedral, translucent figures lit from behind", cam,
                 Integ(surfacesamples=8000, **VPLS), world)


def SceneDifficult(shared):
    cam = dict(eye="-1.9 1.5 2.2", look="0.5 0.55 -0.5", fov=55, w=W, h=H, spp=SPP)
    # room [-2.5, 2.5] x [0, 2.5] x [-2.5, 2.5], a door in the x1 wall, lit from outside
    world = Room(-2.5, 2.5, 0, 2.5, -2.5, 2.5, {"x1": [(-1.2, -0.2, 0, 1.9)]})
    # outside: a bright panel facing the door (-x), beyond it and above the camera's line of
    # sight through the door (its light enters at a downward angle)
    world += AreaLight((30, 28, 25), [(4.5, 2.3, -2.2), (4.5, 2.3, 0.8), (4.5, 5, 0.8), (4.5, 5, -2.2)])
    world += Diffuse((0.5, 0.5, 0.5), Quad((2.5, 0, -4), (2.5, 0, 3), (6, 0, 3), (6, 0, -4)))
    # a dim indoor ceiling light in the far corner
    world += DownLight((1.5, 1.4, 1.2), -2.0, 2.49, -2.0, 0.25, 0.25)
    world += Object("Potato", "vase", (0.9, 0, -1.2), 0.9)
    if shared:
        world += Object("Skin1", None, (0.2, 0, 0.2), shared=(
            "meshes/stanford_bunny.ply", "  Scale 7 7 7\n  Translate 0.017 -0.033 0\n"))
    else:
        world += Object("Skin1", "statue2", (0.2, 0, 0.2), (0.6, 1.0, 0.6))
    world += Object("Skimmilk", "cup", (1.2, 0, 0.5), 1.0)
    return Scene("difficult", "paper: Room, light reaches the objects only through a door", cam,
                 Integ(surfacesamples=8000, **VPLS), world)


def SceneMany(shared):
    cam = dict(eye="0 3.2 4.2", look="0 0.2 0", fov=40, w=W, h=H, spp=SPP)
    world = 'LightSource "infinite" "rgb L" [ 0.2 0.22 0.26 ]\n'
    world += DownLight((10, 9.5, 9), -1.5, 5.0, 1.0, 0.8, 0.8)
    world += Floor((0.35, 0.3, 0.25), 15)
    # board: 8 x 8 squares of 0.5, two colours, on top of the floor
    light, dark = "", ""
    for i in range(8):
        for j in range(8):
            x0, z0 = -2 + 0.5 * i, -2 + 0.5 * j
            q = Quad((x0, 0.01, z0), (x0, 0.01, z0 + 0.5), (x0 + 0.5, 0.01, z0 + 0.5), (x0 + 0.5, 0.01, z0))
            if (i + j) % 2:
                light += q
            else:
                dark += q
    world += Diffuse((0.75, 0.72, 0.65), light) + Diffuse((0.12, 0.1, 0.09), dark)
    pieces = [("king", 3.5), ("rook", 0.5), ("bishop", 2.5), ("pawn", 1.5), ("pawn", 4.5),
              ("pawn", 5.5), ("rook", 7.5), ("bishop", 5.5)]
    rng = np.random.default_rng(5)
    for side, (med, row) in enumerate([("Skimmilk", 1.5), ("Ketchup", 5.5)]):
        for k, (piece, col) in enumerate(pieces):
            r = row + (1 if piece == "pawn" else 0) * (1 if side == 0 else -1)
            x, z = -2 + 0.5 * col, -2 + 0.5 * r + float(rng.uniform(-0.02, 0.02))
            if shared:
                world += ChessShared(med, piece, x, z)
            else:
                world += Object(med, piece, (round(x, 3), 0.01, round(z, 3)), 0.9)
    world += Object("Potato", "vase", (2.8, 0, -1.0), 1.0)
    world += Object("Apple", "cup", (2.6, 0, 0.6), 1.0)
    world += Object("Skin1", "cup", (-2.7, 0, 0.2), 1.0)
    return Scene("many", "paper: ChessGame, many pieces of two media, a vase, cups", cam,
                 Integ(surfacesamples=2000, **VPLS), world)


def ChessShared(med, piece, x, z):
    """The Open Chess Set's piece (metres, +y up, ~0.1 tall) scaled to the made pieces' size."""
    f = {"king": "king.ply", "rook": "rook.ply", "bishop": "bishop.ply", "pawn": "pawn_body.ply"}[piece]
    return Object(med, None, (round(x, 3), 0.01, round(z, 3)), shared=(
        f"meshes/chess/{f}", "  Scale 6.5 6.5 6.5\n"))


def SceneOcclusion(shared):
    cam = dict(eye="0.3 1.6 4.8", look="-0.1 1.0 -3", fov=60, w=W, h=H, spp=SPP)
    # a row of three rooms along -z, 4 wide, 3 high, 4 deep; narrow doorways between them, two
    # statues on pedestals in each room, placed beside the doorways so that walls and pedestals
    # hide most of their surface from the camera in the first room
    world = ""
    door = (-0.6, 0.6, 0, 2.2)
    for k in range(3):
        z1 = 5.0 - 4.0 * k
        z0 = z1 - 4.0
        ops = {"z0": [door]} if k < 2 else {}
        skip = ("z1",) if k > 0 else ()
        world += Room(-2, 2, 0, 3, z0, z1, ops, skip=skip)
        world += DownLight((5, 4.8, 4.5), 0, 2.99, (z0 + z1) / 2, 0.4, 0.4)
        for j, x in enumerate((-1.0, 0.95) if k else (-1.5, 1.45)):
            stat = ["statue0", "statue1", "statue2"][(k + j) % 3]
            zz = z0 + (1.2 if k else 1.6) + 0.5 * j
            med = "Skin1" if j == 0 else "Marble"
            world += Object(med, "pedestal", (x, 0, zz), 0.9, eta=1.33 if j == 0 else 1.5)
            if shared:
                world += Object("Skin2", None, (x, 0.75, zz), shared=(
                    "meshes/stanford_dragon_vrip_res3.ply", "  Scale 8 8 8\n  Translate 0 -0.053 0\n"))
            else:
                world += Object("Skin2", stat, (x, 0.75, zz), (0.55, 1.1, 0.55), rotate_y=40 * k + 25 * j)
    return Scene("occlusion", "paper: Exhibition, statues in rooms, most samples hidden", cam,
                 Integ(**VPLS), world)


def SceneMassive(shared):
    cam = dict(eye="-2.2 1.6 5.5", look="0.5 1.3 -1", fov=55, w=W, h=H, spp=SPP)
    # a hall [-3.5, 3.5] x [0, 4] x [-4, 6] with three windows in the x1 wall, sky and a sun-like
    # panel outside them
    wins = [(-3, -1.6, 1.4, 3.0), (-0.7, 0.7, 1.4, 3.0), (1.6, 3.0, 1.4, 3.0)]
    world = 'LightSource "infinite" "rgb L" [ 0.4 0.45 0.55 ]\n'
    world += Room(-3.5, 3.5, 0, 4, -4, 6, {"x1": wins}, rgb=(0.55, 0.53, 0.5), skip=("floor",))
    # the hall's outside: a second wall set would be needed for sky-only light; the sky lights
    # the room through the windows, the panel adds a bright patch on the floor
    world += AreaLight((25, 23, 20), [(7, 1.0, -4), (7, 1.0, 4), (7, 6, 4), (7, 6, -4)])
    # translucent floor slab and benches
    world += Object("Marble", "box", (0, -0.2, 1), (7, 0.2, 10), eta=1.5)
    for k, z in enumerate((-3, -1, 1, 3, 5)):
        world += Object("Marble", "column", (2.8, 0, z), 1.0, eta=1.5)
        world += Object("Marble", "column", (-2.8, 0, z), 1.0, eta=1.5)
    for k, z in enumerate((-2, 0, 2, 4)):
        med = ("Skin1", "Potato", "Apple", "Skin2")[k]
        if shared:
            world += Object(med, None, (0, 0, z), rotate_y=30 * k, shared=(
                "meshes/lucy_100k.ply", "  Scale 0.0011 0.0011 0.0011\n  Translate 691 605.9 121\n"))
        else:
            world += Object(med, "pedestal", (0, 0, z), 1.0)
            world += Object(med, f"statue{k % 3}", (0, 0.84, z), (0.5, 1.2, 0.5), rotate_y=30 * k)
    world += Object("Skimmilk", "box", (-1.4, 0, 0.8), (1.6, 0.4, 0.5))
    return Scene("massive", "paper: Museum, translucent surfaces everywhere, light through windows",
                 cam, Integ(**VPLS), world)


# mm per scene unit: the museum hall is large, so its media are made more translucent (2 mm per
# unit) to keep its surface samples (and the exact reference) affordable
SCALES = {"massive": 2}
SCENES = {"closeup": SceneCloseup, "backlit": SceneBacklit, "difficult": SceneDifficult,
          "many": SceneMany, "occlusion": SceneOcclusion, "massive": SceneMassive}


def WriteAll(out):
    MakeMeshes(os.path.join(out, "meshes"))
    for name, f in SCENES.items():
        MEDIUM_SCALE[0] = SCALES.get(name, 10)
        with open(os.path.join(out, f"{name}.pbrt"), "w") as fh:
            fh.write(f(False))
        with open(os.path.join(out, f"{name}-shared.pbrt.in"), "w") as fh:
            fh.write(f(True).replace("\nWorldBegin", "\n# Variant on the public meshes: scripts/bench.sh "
                                     "--shared replaces @DMS_SHARED_DATA_DIR@.\nWorldBegin", 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "data", "scenes", "bench"))
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    if not a.check:
        os.makedirs(a.out, exist_ok=True)
        WriteAll(a.out)
        print(f"bench_scenes: wrote {a.out}")
        return 0
    tmp = tempfile.mkdtemp()
    try:
        WriteAll(tmp)
        bad = []
        for dp, _, files in os.walk(tmp):
            for fn in files:
                rel = os.path.relpath(os.path.join(dp, fn), tmp)
                ref = os.path.join(a.out, rel)
                if not os.path.exists(ref) or not filecmp.cmp(os.path.join(dp, fn), ref, shallow=False):
                    bad.append(rel)
        if bad:
            print("bench_scenes: differ from the script's output: " + " ".join(sorted(bad)))
            return 1
        print("bench_scenes: scenes are up to date")
        return 0
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    sys.exit(main())

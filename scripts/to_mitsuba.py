#!/usr/bin/env python3
"""Converts a scene in dms_render's pbrt-v4 subset to a Mitsuba 3 scene and renders it with
volumetric path tracing: the physical ground truth of docs/validation.md.

Usage (with the interpreter of scripts/mitsuba-venv.sh):
    .cache/mitsuba-venv/bin/python scripts/to_mitsuba.py SCENE.pbrt --spp 1024 --out ref.exr
        [--cache DIR] [--threads N] [--seed N] [--progressive] [--max-depth N] [--print-dict]

The subset converted (what data/scenes/validation/ uses; anything else is an error naming it):
  Camera "perspective" (fov of the shorter axis, as pbrt), Film "rgb" (x/yresolution),
  Sampler pixelsamples (ignored: --spp), Integrator (ignored), transforms (Translate, Scale,
  Rotate, LookAt, Transform, ConcatTransform, Identity), AttributeBegin/End, Include/Import,
  Shape "trianglemesh" / "sphere" / "plymesh", Material "diffuse" / "subsurface",
  AreaLightSource "diffuse" (one-sided), LightSource "infinite" (constant or equirectangular map).

Conventions (why each conversion is what it is):
- Image orientation. pbrt's camera space has +x to the right of the image, Mitsuba's to the left
  (Mitsuba's image is pbrt's mirror image). The sensor's to_world is pbrt's world-from-camera
  times Scale(-1, 1, 1), so the Mitsuba image is directly comparable pixel for pixel.
- Subsurface material -> smooth "dielectric" (int_ior eta, ext_ior 1) whose interior is a
  "homogeneous" medium: sigma_t = (sigma_a + sigma_s) * scale per scene unit, albedo =
  sigma_s / sigma_t, Henyey-Greenstein phase with g (isotropic for g = 0). For "name" the
  measured reduced coefficients (sigma_s', g = 0) are read from libdms/src/diffusion/media.cpp, the table
  the renderer uses (Jensen et al. 2001; Narasimhan et al. 2006).
- Area lights: pbrt's "diffuse" area light emits radiance L * scale on the side of the surface
  normal, cross(p1 - p0, p2 - p0) flipped if ReverseOrientation xor the transform swaps
  handedness; Mitsuba's "area" emitter emits "radiance" on the side of its face normal. Meshes
  are written in world space with the winding that gives pbrt's normal, so the sides agree.
  rgb L passes through unchanged in both (pbrt-v4 normalises an RGB illuminant to its RGB).
- Infinite light: constant radiance L * scale -> "constant"; an equirectangular image (pbrt-v3
  lat-long: theta = v pi from the light's +z, phi = atan2(y, x) = 2 pi u, see
  pbrt_integration/include/dms_pbrt/envmap.h) is resampled (bilinear, same resolution) to
  Mitsuba's lat-long (u = atan2(d.x, -d.z) / 2 pi, v = acos(d.y) / pi in world space).
- Meshes without normals are flat-shaded in both (Mitsuba "face_normals"); the sphere is
  Mitsuba's analytic sphere (the host tessellates it finely with exact normals).
- Film: box pixel filter (the host averages stratified samples inside each pixel).

Cache: with --cache DIR, the converged image is stored as DIR/<key>.exr with a DIR/<key>.json
beside it (seconds, spp, per-pass timings; with --progressive also the cumulative image after
each pass, DIR/<key>-spp<N>.exr, for the equal-time comparison of docs/validation.md); key = SHA-256 of the converted scene (every
number, mesh bytes and image bytes), the spp, the seed and the Mitsuba version. A cache hit
renders nothing.
"""
import argparse
import hashlib
import json
import math
import os
import re
import struct
import sys
import time

import numpy as np

SCRIPT_VERSION = "1"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class SceneError(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# Tokenizer and parameter lists
# ---------------------------------------------------------------------------------------------
TOKEN_RE = re.compile(r'\s+|#[^\n]*|"((?:[^"\\\n]|\\.)*)"|(\[)|(\])|([^\s"\[\]#]+)')


def Tokenize(text, filename):
    pos, line = 0, 1
    out = []
    while pos < len(text):
        m = TOKEN_RE.match(text, pos)
        if not m:
            raise SceneError(f"{filename}:{line}: cannot tokenize {text[pos:pos + 20]!r}")
        if m.group(1) is not None:
            out.append(("str", bytes(m.group(1), "utf-8").decode("unicode_escape"), line))
        elif m.group(2):
            out.append(("[", "[", line))
        elif m.group(3):
            out.append(("]", "]", line))
        elif m.group(4):
            out.append(("word", m.group(4), line))
        line += text.count("\n", pos, m.end())
        pos = m.end()
    return out


def Number(tok, where):
    try:
        return float(tok[1])
    except ValueError:
        raise SceneError(f"{where}:{tok[2]}: expected a number, got {tok[1]!r}")


class Params(dict):
    """name -> (type, [values]); records which were read so unknown ones are errors."""

    def __init__(self, where):
        super().__init__()
        self.where = where
        self.used = set()

    def get(self, name, default=None, n=None):
        if name not in self:
            return default
        self.used.add(name)
        t, v = self[name]
        if n == 1:
            return v[0]
        return v

    def rgb(self, name, default=None):
        if name not in self:
            return default
        t, v = self[name]
        self.used.add(name)
        if t == "rgb":
            return np.array(v, dtype=np.float64)
        if t == "float" and len(v) == 1:
            return np.array([v[0]] * 3, dtype=np.float64)
        raise SceneError(f"{self.where}: parameter {name!r} of type {t!r} is not converted (rgb only)")

    def check(self, what):
        unused = set(self) - self.used
        if unused:
            raise SceneError(f"{self.where}: {what}: parameters not converted: {sorted(unused)}")


def ReadParams(toks, i, where):
    params = Params(where)
    while i < len(toks) and toks[i][0] == "str" and " " in toks[i][1].strip():
        decl = toks[i][1].split()
        if len(decl) != 2:
            raise SceneError(f"{where}:{toks[i][2]}: bad parameter declaration {toks[i][1]!r}")
        t, name = decl
        i += 1
        vals = []
        if toks[i][0] == "[":
            i += 1
            while toks[i][0] != "]":
                vals.append(toks[i])
                i += 1
            i += 1
        else:
            vals.append(toks[i])
            i += 1
        if t in ("string", "texture"):
            v = [x[1] for x in vals]
        elif t == "bool":
            v = [x[1] == "true" for x in vals]
        elif t in ("float", "integer", "rgb", "point", "point3", "point2", "normal", "normal3",
                   "vector", "vector3", "vector2"):
            v = [Number(x, where) for x in vals]
        else:
            raise SceneError(f"{where}:{vals[0][2] if vals else '?'}: parameter type {t!r} is not converted")
        params[name] = (t, v)
    return params, i


# ---------------------------------------------------------------------------------------------
# Transforms (pbrt-v4: CTM = CTM * T)
# ---------------------------------------------------------------------------------------------
def Translate(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def ScaleM(x, y, z):
    return np.diag([x, y, z, 1.0])


def RotateM(angle, x, y, z):
    a = np.array([x, y, z], dtype=np.float64)
    a /= np.linalg.norm(a)
    s, c = math.sin(math.radians(angle)), math.cos(math.radians(angle))
    m = np.eye(4)
    m[0, 0] = a[0] * a[0] + (1 - a[0] * a[0]) * c
    m[0, 1] = a[0] * a[1] * (1 - c) - a[2] * s
    m[0, 2] = a[0] * a[2] * (1 - c) + a[1] * s
    m[1, 0] = a[0] * a[1] * (1 - c) + a[2] * s
    m[1, 1] = a[1] * a[1] + (1 - a[1] * a[1]) * c
    m[1, 2] = a[1] * a[2] * (1 - c) - a[0] * s
    m[2, 0] = a[0] * a[2] * (1 - c) - a[1] * s
    m[2, 1] = a[1] * a[2] * (1 - c) + a[0] * s
    m[2, 2] = a[2] * a[2] + (1 - a[2] * a[2]) * c
    return m


def LookAtM(e, l, u):
    """pbrt-v4 LookAt: camera-from-world (left-handed camera space: +x right, +y up, +z ahead)."""
    e, l, u = (np.array(v, dtype=np.float64) for v in (e, l, u))
    d = l - e
    d /= np.linalg.norm(d)
    right = np.cross(u / np.linalg.norm(u), d)
    right /= np.linalg.norm(right)
    newUp = np.cross(d, right)
    worldFromCamera = np.eye(4)
    worldFromCamera[:3, 0], worldFromCamera[:3, 1], worldFromCamera[:3, 2] = right, newUp, d
    worldFromCamera[:3, 3] = e
    return np.linalg.inv(worldFromCamera)


# ---------------------------------------------------------------------------------------------
# Scene description
# ---------------------------------------------------------------------------------------------
def MeasuredMedia():
    """name -> (sigma_a, sigma_s', eta) in mm^-1, read from the renderer's own table."""
    src = open(os.path.join(ROOT, "libdms", "src", "diffusion", "media.cpp"), encoding="utf-8").read()
    num = r"\s*([-+0-9.eE]+)\s*"
    row = re.compile(r'Row\(\s*"([^"]+)",\s*\{' + num + "," + num + "," + num + r"\},\s*\{" +
                     num + "," + num + "," + num + r"\},\s*([-+0-9.eE]+)")
    out = {}
    for m in row.finditer(src):
        g = m.groups()
        out[g[0]] = (np.array(g[1:4], dtype=np.float64), np.array(g[4:7], dtype=np.float64), float(g[7]))
    if not out:
        raise SceneError("libdms/src/diffusion/media.cpp: no medium rows found")
    return out


def ReadPly(path):
    """Vertex positions (N, 3) and triangles (M, 3) of a PLY file (ascii or binary)."""
    data = open(path, "rb").read()
    end = data.find(b"end_header")
    if end < 0:
        raise SceneError(f"{path}: no end_header")
    header = data[:end].decode("ascii", "replace").splitlines()
    body = data[data.index(b"\n", end) + 1:]
    fmt = header[1].split()[1] if len(header) > 1 else ""
    elements = []
    for ln in header:
        w = ln.split()
        if not w:
            continue
        if w[0] == "element":
            elements.append([w[1], int(w[2]), []])
        elif w[0] == "property":
            elements[-1][2].append(w[1:])
    types = {"char": "b", "int8": "b", "uchar": "B", "uint8": "B", "short": "h", "int16": "h",
             "ushort": "H", "uint16": "H", "int": "i", "int32": "i", "uint": "I", "uint32": "I",
             "float": "f", "float32": "f", "double": "d", "float64": "d"}
    verts, faces = None, []
    if fmt == "ascii":
        vals = body.decode("ascii").split()
        k = 0
        for name, count, props in elements:
            for _ in range(count):
                row = {}
                for p in props:
                    if p[0] == "list":
                        n = int(vals[k])
                        row[p[3]] = [int(vals[k + 1 + j]) for j in range(n)]
                        k += 1 + n
                    else:
                        row[p[1]] = float(vals[k])
                        k += 1
                if name == "vertex":
                    verts = [] if verts is None else verts
                    verts.append((row["x"], row["y"], row["z"]))
                elif name == "face":
                    faces.append(row.get("vertex_indices", row.get("vertex_index")))
        verts = np.array(verts, dtype=np.float64)
    else:
        endian = "<" if fmt == "binary_little_endian" else ">"
        off = 0
        for name, count, props in elements:
            if all(p[0] != "list" for p in props):
                dt = np.dtype([(p[1], endian + types[p[0]]) for p in props])
                arr = np.frombuffer(body, dtype=dt, count=count, offset=off)
                off += dt.itemsize * count
                if name == "vertex":
                    verts = np.stack([arr["x"], arr["y"], arr["z"]], axis=1).astype(np.float64)
                continue
            for _ in range(count):
                for p in props:
                    if p[0] == "list":
                        cf, vf = endian + types[p[1]], endian + types[p[2]]
                        (n,) = struct.unpack_from(cf, body, off)
                        off += struct.calcsize(cf)
                        idx = struct.unpack_from(endian + types[p[2]] * n, body, off)
                        off += struct.calcsize(vf) * n
                        if name == "face":
                            faces.append(idx)
                    else:
                        off += struct.calcsize(endian + types[p[0]])
    tris = []
    for f in faces:
        for j in range(1, len(f) - 1):  # fan: quads -> (v0 v1 v2), (v0 v2 v3) as the host
            tris.append((f[0], f[j], f[j + 1]))
    return verts, np.array(tris, dtype=np.int64)


class Scene:
    def __init__(self):
        self.camera = None         # (worldFromCamera, fov)
        self.film = (1280, 720)
        self.shapes = []           # dicts: kind, P, indices | radius, xf, material, area, flip
        self.infinite = []         # dicts: L or (image, lightToWorld, scale)
        self.materials = {}


def ParseFile(path, scene, state):
    text = open(path, encoding="utf-8-sig").read()
    toks = Tokenize(text, path)
    base = os.path.dirname(os.path.abspath(path))
    i = 0
    while i < len(toks):
        kind, word, line = toks[i]
        where = f"{path}:{line}"
        if kind != "word":
            raise SceneError(f"{where}: expected a directive, got {word!r}")
        i += 1

        def nums(n):
            nonlocal i
            if toks[i][0] == "[":
                i += 1
            v = [Number(toks[i + k], path) for k in range(n)]
            i += n
            if i < len(toks) and toks[i][0] == "]":
                i += 1
            return v

        def name():
            nonlocal i
            if toks[i][0] != "str":
                raise SceneError(f"{where}: {word} expects a quoted name")
            i += 1
            return toks[i - 1][1]

        if word == "Translate":
            state["ctm"] = state["ctm"] @ Translate(*nums(3))
        elif word == "Scale":
            state["ctm"] = state["ctm"] @ ScaleM(*nums(3))
        elif word == "Rotate":
            state["ctm"] = state["ctm"] @ RotateM(*nums(4))
        elif word == "LookAt":
            v = nums(9)
            state["ctm"] = state["ctm"] @ LookAtM(v[0:3], v[3:6], v[6:9])
        elif word in ("Transform", "ConcatTransform"):
            m = np.array(nums(16), dtype=np.float64).reshape(4, 4).T  # pbrt: column-major
            state["ctm"] = m if word == "Transform" else state["ctm"] @ m
        elif word == "Identity":
            state["ctm"] = np.eye(4)
        elif word in ("AttributeBegin", "TransformBegin"):
            state["stack"].append(dict(state, stack=None))
        elif word in ("AttributeEnd", "TransformEnd"):
            if not state["stack"]:
                raise SceneError(f"{where}: unmatched {word}")
            top = state["stack"].pop()
            if word == "TransformEnd":
                state["ctm"] = top["ctm"]
            else:
                for k, v in top.items():
                    if k != "stack":
                        state[k] = v
        elif word == "ReverseOrientation":
            state["reverse"] = not state["reverse"]
        elif word in ("Include", "Import"):
            ParseFile(os.path.join(base, name()), scene, state)
        elif word == "WorldBegin":
            state["ctm"] = np.eye(4)
        elif word in ("Camera", "Film", "Sampler", "Integrator", "PixelFilter", "ColorSpace",
                      "Material", "LightSource", "AreaLightSource", "Shape", "MakeNamedMaterial",
                      "NamedMaterial"):
            typ = name()
            params, i = ReadParams(toks, i, where)
            Entity(word, typ, params, where, base, scene, state)
        else:
            raise SceneError(f"{where}: directive {word!r} is not converted")


def Entity(word, typ, params, where, base, scene, state):
    if word == "Camera":
        if typ != "perspective":
            raise SceneError(f"{where}: Camera {typ!r} is not converted")
        fov = params.get("fov", [90.0], 1)
        for p in ("lensradius",):
            if params.get(p, 0.0, 1) != 0:
                raise SceneError(f"{where}: Camera: {p} is not converted")
        params.get("focaldistance")
        params.check("Camera")
        scene.camera = (np.linalg.inv(state["ctm"]), fov)
    elif word == "Film":
        scene.film = (int(params.get("xresolution", 1280, 1)), int(params.get("yresolution", 720, 1)))
        params.get("filename")
        params.check("Film")
    elif word in ("Sampler", "Integrator", "PixelFilter", "ColorSpace"):
        pass  # the path tracer's own sampling replaces them
    elif word == "Material":
        state["material"] = MaterialOf(typ, params, where)
    elif word == "MakeNamedMaterial":
        t = params.get("type", None, 1)
        scene.materials[typ] = MaterialOf(t, params, where)
    elif word == "NamedMaterial":
        if typ not in scene.materials:
            raise SceneError(f"{where}: NamedMaterial {typ!r} undefined")
        state["material"] = scene.materials[typ]
    elif word == "AreaLightSource":
        if typ != "diffuse":
            raise SceneError(f"{where}: AreaLightSource {typ!r} is not converted")
        L = params.rgb("L", np.ones(3)) * params.get("scale", 1.0, 1)
        if params.get("twosided", False, 1):
            raise SceneError(f"{where}: two-sided area lights are not converted")
        params.check("AreaLightSource")
        state["area"] = L
    elif word == "LightSource":
        if typ != "infinite":
            raise SceneError(f"{where}: LightSource {typ!r} is not converted")
        scale = params.get("scale", 1.0, 1)
        fn = params.get("filename", None, 1)
        if fn is None:
            scene.infinite.append({"L": params.rgb("L", np.ones(3)) * scale})
        else:
            scene.infinite.append({"file": os.path.join(base, fn), "scale": scale,
                                   "worldFromLight": state["ctm"].copy()})
        params.check("LightSource")
    elif word == "Shape":
        s = {"material": state["material"], "area": state["area"], "reverse": state["reverse"],
             "xf": state["ctm"].copy(), "where": where}
        if typ == "trianglemesh":
            P = np.array(params.get("P"), dtype=np.float64).reshape(-1, 3)
            idx = params.get("indices", [0, 1, 2] if len(P) == 3 else None)
            if idx is None:
                raise SceneError(f"{where}: trianglemesh without indices")
            s.update(kind="mesh", P=P, indices=np.array(idx, dtype=np.int64).reshape(-1, 3))
            if params.get("N") is not None:
                raise SceneError(f"{where}: trianglemesh normals are not converted")
            params.get("uv")
        elif typ == "plymesh":
            P, idx = ReadPly(os.path.join(base, params.get("filename", None, 1)))
            s.update(kind="mesh", P=P, indices=idx)
        elif typ == "sphere":
            s.update(kind="sphere", radius=params.get("radius", 1.0, 1))
        else:
            raise SceneError(f"{where}: Shape {typ!r} is not converted")
        params.check(f"Shape {typ!r}")
        scene.shapes.append(s)
    else:
        raise SceneError(f"{where}: {word} is not converted")


def MaterialOf(typ, params, where):
    if typ == "diffuse":
        m = {"type": "diffuse", "reflectance": params.rgb("reflectance", np.full(3, 0.5))}
    elif typ == "subsurface":
        scale = params.get("scale", 1.0, 1)
        eta = params.get("eta", 1.33, 1)
        g = params.get("g", 0.0, 1)
        med = params.get("name", None, 1)
        params.get("profile")  # the host's kernel choice; the path tracer needs none
        if med is not None:
            table = MeasuredMedia()
            if med not in table:
                raise SceneError(f"{where}: unknown measured medium {med!r}")
            sa, ss, _ = table[med]
        elif "reflectance" in params:
            raise SceneError(f"{where}: subsurface \"reflectance\" is not converted (give sigma_a/sigma_s)")
        else:
            sa = params.rgb("sigma_a", np.array([.0011, .0024, .014]))
            ss = params.rgb("sigma_s", np.array([2.55, 3.21, 3.77]))
        m = {"type": "subsurface", "sigma_a": sa * scale, "sigma_s": ss * scale, "g": g, "eta": eta}
    else:
        raise SceneError(f"{where}: Material {typ!r} is not converted")
    params.get("type")
    params.check(f"Material {typ!r}")
    return m


def ParseScene(path):
    scene = Scene()
    state = {"ctm": np.eye(4), "material": {"type": "diffuse", "reflectance": np.full(3, 0.5)},
             "area": None, "reverse": False, "stack": []}
    ParseFile(path, scene, state)
    if scene.camera is None:
        scene.camera = (np.eye(4), 90.0)
    return scene


# ---------------------------------------------------------------------------------------------
# Mitsuba dictionary
# ---------------------------------------------------------------------------------------------
def WritePly(path, P, tris):
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\n"
                 "property float y\nproperty float z\nelement face %d\n"
                 "property list uchar int vertex_indices\nend_header\n" % (len(P), len(tris))).encode())
        f.write(np.ascontiguousarray(P, dtype="<f4").tobytes())
        rec = np.zeros(len(tris), dtype=[("n", "u1"), ("i", "<i4", (3,))])
        rec["n"] = 3
        rec["i"] = tris
        f.write(rec.tobytes())


def ResampleEnvmap(mi, light):
    """Our equirectangular map (light space, +z = top row) -> Mitsuba's lat-long in world space."""
    img = np.array(mi.Bitmap(light["file"]).convert(mi.Bitmap.PixelFormat.RGB,
                                                    mi.Struct.Type.Float32, False), dtype=np.float64)
    H, W = img.shape[:2]
    if W != 2 * H:
        raise SceneError(f"{light['file']}: only 2:1 equirectangular maps are converted")
    v, u = np.meshgrid((np.arange(H) + 0.5) / H, (np.arange(W) + 0.5) / W, indexing="ij")
    theta, phi = v * math.pi, u * 2 * math.pi
    # Mitsuba: u = atan2(d.x, -d.z) / (2 pi), v = acos(d.y) / pi
    d = np.stack([np.sin(theta) * np.sin(phi), np.cos(theta), -np.sin(theta) * np.cos(phi)], -1)
    R = light["worldFromLight"][:3, :3]
    dl = d @ np.linalg.inv(R).T  # light-space directions (rows)
    dl /= np.linalg.norm(dl, axis=-1, keepdims=True)
    th = np.arccos(np.clip(dl[..., 2], -1, 1))
    ph = np.mod(np.arctan2(dl[..., 1], dl[..., 0]), 2 * math.pi)
    x = ph / (2 * math.pi) * W - 0.5
    y = th / math.pi * H - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    def at(yy, xx):
        return img[np.clip(yy, 0, H - 1), np.mod(xx, W)]
    out = ((1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
           fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1)))
    return (out * light["scale"]).astype(np.float32)


def ToMitsuba(mi, scene, workdir, hasher, maxDepth=-1):
    """Returns the Mitsuba scene dictionary; every input that changes the image goes to hasher.
    maxDepth: volpath's longest path (-1: unbounded; 2: emitters and the boundary's specular
    reflection of them only; 4: adds single scattering, one medium vertex between two refractions)."""
    W, H = scene.film
    worldFromCamera, fov = scene.camera
    toWorld = worldFromCamera @ ScaleM(-1, 1, 1)
    hasher.update(repr((W, H, fov, np.round(toWorld, 12).tolist())).encode())
    if maxDepth != -1:
        hasher.update(f"max_depth {maxDepth}".encode())
    d = {"type": "scene",
         "integrator": {"type": "volpath", "max_depth": maxDepth},
         "sensor": {"type": "perspective", "fov": fov, "fov_axis": "smaller",
                    "to_world": mi.ScalarTransform4f(toWorld.tolist()),
                    "film": {"type": "hdrfilm", "width": W, "height": H,
                             "rfilter": {"type": "box"}, "pixel_format": "rgb"}}}
    for k, light in enumerate(scene.infinite):
        if "L" in light:
            hasher.update(repr(("constant", light["L"].tolist())).encode())
            d[f"sky{k}"] = {"type": "constant", "radiance": {"type": "rgb", "value": light["L"].tolist()}}
        else:
            img = ResampleEnvmap(mi, light)
            hasher.update(img.tobytes())
            d[f"sky{k}"] = {"type": "envmap", "bitmap": mi.Bitmap(img)}
    for k, s in enumerate(scene.shapes):
        m = s["material"]
        if m["type"] == "diffuse":
            bsdf = {"type": "diffuse", "reflectance": {"type": "rgb", "value": m["reflectance"].tolist()}}
        else:
            st = m["sigma_a"] + m["sigma_s"]
            albedo = np.divide(m["sigma_s"], st, out=np.zeros(3), where=st > 0)
            bsdf = {"type": "dielectric", "int_ior": m["eta"], "ext_ior": 1.0}
        hasher.update(repr((s["kind"], m["type"], {k2: (v.tolist() if hasattr(v, "tolist") else v)
                                                   for k2, v in m.items()},
                            None if s["area"] is None else s["area"].tolist())).encode())
        xf = s["xf"]
        if s["kind"] == "sphere":
            if s["area"] is not None:
                raise SceneError(f"{s['where']}: emissive spheres are not converted")
            toW = xf @ ScaleM(s["radius"], s["radius"], s["radius"])
            hasher.update(np.round(toW, 12).tobytes())
            sd = {"type": "sphere", "to_world": mi.ScalarTransform4f(toW.tolist())}
        else:
            P = (np.c_[s["P"], np.ones(len(s["P"]))] @ xf.T)[:, :3]
            tris = s["indices"].copy()
            if s["reverse"] != (np.linalg.det(xf[:3, :3]) < 0):
                tris = tris[:, [0, 2, 1]]  # pbrt flips the normal: so does the winding here
            raw = np.ascontiguousarray(P, "<f4").tobytes() + np.ascontiguousarray(tris, "<i4").tobytes()
            hasher.update(raw)
            fn = os.path.join(workdir, "mesh-%s.ply" % hashlib.sha256(raw).hexdigest()[:16])
            if not os.path.exists(fn):
                WritePly(fn + ".tmp", P, tris)
                os.replace(fn + ".tmp", fn)
            sd = {"type": "ply", "filename": fn, "face_normals": True}
        sd["bsdf"] = bsdf
        if m["type"] == "subsurface":
            phase = {"type": "isotropic"} if m["g"] == 0 else {"type": "hg", "g": m["g"]}
            # Mitsuba reads an rgb sigma_t as a reflectance in [0, 1]: give it over its maximum
            stMax = float(st.max())
            sd["interior"] = {"type": "homogeneous", "scale": stMax,
                              "sigma_t": {"type": "rgb", "value": (st / stMax).tolist()},
                              "albedo": {"type": "rgb", "value": albedo.tolist()}, "phase": phase}
        if s["area"] is not None:
            sd["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": s["area"].tolist()}}
        d[f"shape{k}"] = sd
    return d


def Render(mi, sceneDict, spp, seed, progressive, log, snapshot=None):
    """Renders in passes of doubling spp (1/2^k of the total each) and averages them; returns the
    image, the cumulative (spp, wall seconds) and (spp, CPU seconds) after each pass. snapshot(done, image): called with
    the cumulative image after every pass but the last (progressive only)."""
    scene = mi.load_dict(sceneDict)
    passes = [spp]
    if progressive:
        passes, rest = [], spp
        while rest > 16:
            passes.append(rest - rest // 2)
            rest //= 2
        passes.append(rest)
        passes.reverse()
    acc, done, t0, timings = None, 0, time.time(), []
    c0, cpu = time.process_time(), []  # CPU seconds of every render thread of this process
    for k, n in enumerate(passes):
        img = np.array(mi.render(scene, spp=n, seed=seed + 7919 * k), dtype=np.float64)
        acc = img * n if acc is None else acc + img * n
        done += n
        timings.append((done, time.time() - t0))
        cpu.append((done, time.process_time() - c0))
        log(f"  mitsuba: {done}/{spp} spp, {timings[-1][1]:.1f} s")
        if snapshot is not None and done < spp:
            snapshot(done, (acc / done).astype(np.float32))
    return (acc / done).astype(np.float32), timings, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--spp", type=int, default=1024)
    ap.add_argument("--out", help="output EXR (copied from the cache when --cache is given)")
    ap.add_argument("--cache", help="cache directory for converged images")
    ap.add_argument("--threads", type=int, default=0, help="0: Mitsuba default (all cores); at least 2")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--progressive", action="store_true",
                    help="render in doubling passes and record time against spp")
    ap.add_argument("--max-depth", type=int, default=-1,
                    help="volpath max_depth (-1 unbounded; 2 specular only; 4 + single scattering)")
    ap.add_argument("--print-dict", action="store_true")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    log = (lambda s: None) if a.quiet else (lambda s: print(s, file=sys.stderr, flush=True))

    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    if a.threads > 0:
        import drjit as dr
        dr.set_thread_count(max(a.threads, 2))  # 1 deadlocks Bitmap.write (Mitsuba 3.9.1)
    try:
        scene = ParseScene(a.scene)
    except SceneError as e:
        print(f"to_mitsuba: error: {e}", file=sys.stderr)
        return 1
    cache = a.cache or os.path.join(ROOT, ".cache", "mitsuba")
    os.makedirs(cache, exist_ok=True)
    hasher = hashlib.sha256()
    hasher.update(f"to_mitsuba {SCRIPT_VERSION} mitsuba {mi.__version__} spp {a.spp} seed {a.seed}".encode())
    try:
        d = ToMitsuba(mi, scene, cache, hasher, a.max_depth)
    except SceneError as e:
        print(f"to_mitsuba: error: {e}", file=sys.stderr)
        return 1
    if a.print_dict:
        print(d)
    key = hasher.hexdigest()[:24]
    exr, meta = os.path.join(cache, key + ".exr"), os.path.join(cache, key + ".json")
    if a.cache is not None and os.path.exists(exr) and os.path.exists(meta):
        log(f"to_mitsuba: cached {exr}")
        img = np.array(mi.Bitmap(exr), dtype=np.float32)[..., :3]
    else:
        log(f"to_mitsuba: rendering {a.scene} at {a.spp} spp ({scene.film[0]}x{scene.film[1]})")
        snaps = []
        snapshot = None
        if a.cache is not None and a.progressive:
            def snapshot(done, im):
                mi.Bitmap(im).write(os.path.join(cache, f"{key}-spp{done}.exr"))
                snaps.append(done)
        img, timings, cpu = Render(mi, d, a.spp, a.seed, a.progressive, log, snapshot)
        info = {"scene": os.path.abspath(a.scene), "spp": a.spp, "seed": a.seed,
                "mitsuba": mi.__version__, "variant": "scalar_rgb", "integrator": "volpath",
                "seconds": timings[-1][1], "time_vs_spp": timings,
                "cpu_seconds": cpu[-1][1], "cpu_vs_spp": cpu,
                "threads": a.threads or os.cpu_count(), "load": os.getloadavg(),
                "snapshots": {str(n): f"{key}-spp{n}.exr" for n in snaps}}
        if a.cache is not None:
            mi.Bitmap(img).write(exr + ".tmp.exr")
            os.replace(exr + ".tmp.exr", exr)
            with open(meta, "w") as f:
                json.dump(info, f, indent=1)
        log(f"to_mitsuba: {info['seconds']:.1f} s")
    if a.out:
        mi.Bitmap(img).write(a.out)
    print(exr if a.cache is not None else (a.out or ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())

#include <dms_pbrt/shapes.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <optional>

namespace dms::pbrt {
namespace {

std::string Warn(const FileLoc &loc, const std::string &msg) {
    return loc.ToString() + ": warning: " + msg;
}

void CheckFinite(const std::vector<Vec3f> &v, const ParameterDictionary &params,
                 const char *name) {
    for (size_t i = 0; i < v.size(); ++i)
        if (!IsFinite(v[i]))
            throw SceneError(params.Loc(name), std::string("\"") + name + "\" value " +
                                                   std::to_string(i) + " is not finite");
}

// Checks indices against the vertex count; converts to uint32.
std::vector<uint32_t> CheckedIndices(const std::vector<int> &idx, size_t nVertices,
                                     const ParameterDictionary &params, const char *shape) {
    std::vector<uint32_t> out(idx.size());
    for (size_t i = 0; i < idx.size(); ++i) {
        if (idx[i] < 0 || size_t(idx[i]) >= nVertices)
            throw SceneError(params.Loc("indices"),
                             std::string(shape) + ": index " + std::to_string(idx[i]) +
                                 " (at position " + std::to_string(i) + ") is out of range: " +
                                 std::to_string(nVertices) + " vertices given in \"P\"");
        out[i] = uint32_t(idx[i]);
    }
    return out;
}

// Reads the optional per-vertex N and uv of a mesh with `nv` vertices.
void ReadNormalsAndUV(TriangleMesh &m, const ParameterDictionary &params, const char *shape) {
    m.n = params.GetNormal3fArray("N");
    m.uv = params.GetPoint2fArray("uv");
    if (!m.n.empty() && m.n.size() != m.p.size())
        throw SceneError(params.Loc("N"), std::string(shape) + ": \"N\" has " +
                                              std::to_string(m.n.size()) + " normals but \"P\" has " +
                                              std::to_string(m.p.size()) + " points");
    if (!m.uv.empty() && m.uv.size() != m.p.size())
        throw SceneError(params.Loc("uv"), std::string(shape) + ": \"uv\" has " +
                                               std::to_string(m.uv.size()) +
                                               " values but \"P\" has " +
                                               std::to_string(m.p.size()) + " points");
    CheckFinite(m.n, params, "N");
    for (const auto &t : m.uv)
        if (!std::isfinite(t[0]) || !std::isfinite(t[1]))
            throw SceneError(params.Loc("uv"), std::string(shape) + ": \"uv\" is not finite");
}

std::string ResolvePath(const std::string &rel, const std::string &includingFile) {
    namespace fs = std::filesystem;
    fs::path p(rel);
    if (p.is_absolute()) return p.lexically_normal().string();
    fs::path dir = fs::path(includingFile).parent_path();
    return (dir / p).lexically_normal().string();
}

}  // namespace

size_t RemoveDegenerateTriangles(TriangleMesh &m) {
    size_t out = 0, removed = 0;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
        bool bad = a == b || b == c || a == c;
        if (!bad) {
            const Vec3f &p0 = m.p[a], &p1 = m.p[b], &p2 = m.p[c];
            double e1[3] = {double(p1.x) - p0.x, double(p1.y) - p0.y, double(p1.z) - p0.z};
            double e2[3] = {double(p2.x) - p0.x, double(p2.y) - p0.y, double(p2.z) - p0.z};
            double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                   cz = e1[0] * e2[1] - e1[1] * e2[0];
            double area2 = cx * cx + cy * cy + cz * cz;
            // Zero area, or so small that the float geometric normal would be zero.
            bad = !(area2 > 0) || !(float(std::sqrt(area2)) > 0);
        }
        if (bad) {
            ++removed;
            continue;
        }
        m.indices[out++] = a;
        m.indices[out++] = b;
        m.indices[out++] = c;
    }
    m.indices.resize(out);
    return removed;
}

TriangleMesh MakeSphereMesh(float radius, int rings, int segments) {
    // pbrt-v4's sphere parameterisation: u = phi / 2pi, v = 1 - theta / pi (v = 1 at the top,
    // z = +radius). Each ring has segments + 1 vertices so that the seam (phi = 0 = 2pi) has
    // u = 0 on one side and u = 1 on the other (the seam vertices share their positions).
    TriangleMesh m;
    const double pi = std::numbers::pi;
    m.p.push_back(Vec3f(0, 0, radius));  // top pole (theta = 0)
    m.uv.push_back({0.5f, 1.f});
    for (int i = 1; i < rings; ++i) {
        double theta = pi * i / rings;
        for (int j = 0; j <= segments; ++j) {
            double phi = 2 * pi * (j % segments) / segments;
            m.p.push_back(Vec3f(float(radius * std::sin(theta) * std::cos(phi)),
                                float(radius * std::sin(theta) * std::sin(phi)),
                                float(radius * std::cos(theta))));
            m.uv.push_back({float(double(j) / segments), float(1 - theta / pi)});
        }
    }
    m.p.push_back(Vec3f(0, 0, -radius));  // bottom pole
    m.uv.push_back({0.5f, 0.f});
    const uint32_t bottom = uint32_t(m.p.size() - 1);
    auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * (segments + 1) + j); };
    for (int j = 0; j < segments; ++j)
        m.indices.insert(m.indices.end(), {0u, ring(1, j), ring(1, j + 1)});
    for (int i = 1; i + 1 < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            uint32_t a = ring(i, j), b = ring(i + 1, j), c = ring(i + 1, j + 1), d = ring(i, j + 1);
            m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
        }
    for (int j = 0; j < segments; ++j)
        m.indices.insert(m.indices.end(), {ring(rings - 1, j), bottom, ring(rings - 1, j + 1)});
    m.n.reserve(m.p.size());
    for (const Vec3f &p : m.p) m.n.push_back(p / radius);
    return m;
}

namespace {

/// Removes degenerate triangles (a warning says how many) and stores the mesh in *res; throws
/// if none is left.
void FinishShapeMesh(TriangleMesh m, const FileLoc &loc, const std::string &shape, ShapeMeshResult *res) {
    res->degenerateSkipped = RemoveDegenerateTriangles(m);
    if (res->degenerateSkipped > 0)
        res->warnings.push_back(Warn(loc, shape + ": skipped " + std::to_string(res->degenerateSkipped) +
                                              " degenerate (zero-area) triangles"));
    if (m.TriangleCount() == 0) throw SceneError(loc, shape + " has no (non-degenerate) triangles");
    res->mesh = std::make_shared<const TriangleMesh>(std::move(m));
}

/// A cached result (marked fromCache, its warnings cleared when `clearWarnings`: they were
/// reported at its first use), if `key` is in the cache.
std::optional<ShapeMeshResult> FromCache(PlyMeshCache *cache, const std::string &key, bool clearWarnings) {
    if (!cache) return std::nullopt;
    auto it = cache->find(key);
    if (it == cache->end()) return std::nullopt;
    ShapeMeshResult r = it->second;
    if (clearWarnings) r.warnings.clear();
    r.fromCache = true;
    return r;
}

/// "trianglemesh" (3 indices per face) and "bilinearmesh" (4 per quad, two triangles each).
TriangleMesh ReadIndexedMesh(const std::string &name, const ParameterDictionary &params,
                             const std::string &shape) {
    const bool tri = name == "trianglemesh";
    const size_t per = tri ? 3 : 4;
    TriangleMesh m;
    m.p = params.GetPoint3fArray("P");
    if (m.p.empty()) throw SceneError(params.Loc("P"), shape + ": \"point3 P\" is required");
    CheckFinite(m.p, params, "P");
    std::vector<int> idx = params.GetIntArray("indices");
    if (idx.empty()) {
        if (m.p.size() != per)
            throw SceneError(params.Loc("indices"),
                             shape + ": \"integer indices\" is required (it may be omitted "
                                     "only when \"P\" has exactly " +
                                 std::to_string(per) + " points)");
        for (size_t i = 0; i < per; ++i) idx.push_back(int(i));
    }
    if (idx.size() % per != 0)
        throw SceneError(params.Loc("indices"),
                         shape + ": the number of indices (" + std::to_string(idx.size()) +
                             ") is not a multiple of " + std::to_string(per));
    std::vector<uint32_t> u = CheckedIndices(idx, m.p.size(), params, shape.c_str());
    ReadNormalsAndUV(m, params, shape.c_str());
    if (tri) {
        m.indices = std::move(u);
        return m;
    }
    m.indices.reserve(u.size() / 4 * 6);
    for (size_t q = 0; q < u.size(); q += 4) {
        uint32_t p00 = u[q], p10 = u[q + 1], p01 = u[q + 2], p11 = u[q + 3];
        m.indices.insert(m.indices.end(), {p00, p10, p11, p00, p11, p01});
    }
    return m;
}

/// "plymesh": the PLY file (cached by its resolved path).
ShapeMeshResult ReadPlyShape(const ParameterDictionary &params, const FileLoc &loc,
                             const std::string &includingFile, const ShapeOptions &opts,
                             PlyMeshCache *plyCache, const std::string &shape) {
    std::string file = params.GetOneString("filename", "");
    if (file.empty()) throw SceneError(params.Loc("filename"), shape + ": \"string filename\" is required");
    std::string path = ResolvePath(file, includingFile);
    if (std::optional<ShapeMeshResult> cached = FromCache(plyCache, path, true)) return *cached;
    PlyMesh ply;
    try {
        ply = ReadPly(path, opts.ply);
    } catch (const SceneError &e) {
        // Errors with a position inside the PLY (header, ASCII data) keep it; the others
        // (missing file, binary data) are reported at the "filename" parameter.
        if (e.Loc().HasPosition()) throw;
        throw SceneError(params.Loc("filename"), shape + ": PLY file \"" + path + "\": " + e.Message());
    }
    TriangleMesh m;
    m.p = std::move(ply.p);
    m.n = std::move(ply.n);
    m.uv = std::move(ply.uv);
    m.indices = std::move(ply.indices);
    ShapeMeshResult res;
    if (ply.skippedFaces > 0)
        res.warnings.push_back(Warn(loc, shape + ": \"" + file + "\": skipped " +
                                             std::to_string(ply.skippedFaces) +
                                             " faces that are neither triangles nor quads"));
    FinishShapeMesh(std::move(m), loc, shape, &res);
    if (plyCache) (*plyCache)[path] = res;
    return res;
}

}  // namespace

ShapeMeshResult CreateShapeMesh(const std::string &name, const ParameterDictionary &params,
                                const FileLoc &loc, const std::string &includingFile,
                                const ShapeOptions &opts, PlyMeshCache *plyCache) {
    std::string why;
    if (!opts.IsValid(&why)) throw std::invalid_argument(why);
    const std::string shape = "Shape \"" + name + "\"";
    ShapeMeshResult res;
    if (name == "trianglemesh" || name == "bilinearmesh") {
        FinishShapeMesh(ReadIndexedMesh(name, params, shape), loc, shape, &res);
        return res;
    }
    if (name == "sphere") {
        float radius = params.GetPositiveFloat("radius", 1.f);
        const std::string key = "sphere:" + std::to_string(std::bit_cast<uint32_t>(radius)) + ":" +
                                std::to_string(opts.sphereRings) + ":" +
                                std::to_string(opts.sphereSegments);
        if (std::optional<ShapeMeshResult> cached = FromCache(plyCache, key, false)) return *cached;
        FinishShapeMesh(MakeSphereMesh(radius, opts.sphereRings, opts.sphereSegments), loc, shape, &res);
        if (plyCache) (*plyCache)[key] = res;
        return res;
    }
    if (name == "plymesh") return ReadPlyShape(params, loc, includingFile, opts, plyCache, shape);
    throw SceneError(loc, "unknown shape \"" + name +
                              "\" (supported: trianglemesh, plymesh, sphere, bilinearmesh)");
}

}  // namespace dms::pbrt

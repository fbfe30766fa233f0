// Test-only meshes for the surface-sample, hierarchy and reference tests (and the benchmark).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <dms/geometry.h>
#include <dms/scene_input.h>

namespace dms::test {

/// An owned triangle mesh that hands out a TriangleMeshView.
struct OwnedMesh {
    std::vector<Vec3f> positions;
    std::vector<uint32_t> indices;
    std::vector<Vec3f> normals;
    TriangleMeshView View() const { return {positions, indices, normals}; }
    size_t NumTriangles() const { return indices.size() / 3; }
};

/// Icosphere of `radius` around `center` with `subdivisions` levels (20 * 4^s triangles),
/// counter-clockwise seen from outside; with per-vertex normals if `withNormals`.
inline OwnedMesh MakeIcosphere(int subdivisions, float radius = 1, Vec3f center = {},
                               bool withNormals = true) {
    const float t = (1.f + std::sqrt(5.f)) / 2.f;
    std::vector<Vec3f> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                            {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (Vec3f &p : v) p = Normalize(p);
    std::vector<std::array<uint32_t, 3>> f = {
        {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back(Normalize(v[a] + v[b]));
            return mid[key] = uint32_t(v.size() - 1);
        };
        std::vector<std::array<uint32_t, 3>> g;
        g.reserve(f.size() * 4);
        for (auto [a, b, c] : f) {
            uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            g.push_back({a, ab, ca});
            g.push_back({b, bc, ab});
            g.push_back({c, ca, bc});
            g.push_back({ab, bc, ca});
        }
        f = std::move(g);
    }
    OwnedMesh m;
    for (const Vec3f &p : v) {
        m.positions.push_back(center + p * radius);
        if (withNormals) m.normals.push_back(p);
    }
    for (auto [a, b, c] : f) m.indices.insert(m.indices.end(), {a, b, c});
    return m;
}

/// Flat square [-h, h]^2 at height z, facing +z, made of 2 * n * n triangles.
inline OwnedMesh MakeSquare(float h, int n = 1, float z = 0) {
    OwnedMesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            m.positions.push_back({-h + 2 * h * i / n, -h + 2 * h * j / n, z});
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
    return m;
}

/// Area of a triangle mesh in double.
inline double OwnedMeshArea(const OwnedMesh &m) {
    double a = 0;
    for (size_t t = 0; t < m.NumTriangles(); ++t) {
        Vec3f p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
              p2 = m.positions[m.indices[3 * t + 2]];
        a += 0.5 * Length(Cross(p1 - p0, p2 - p0));
    }
    return a;
}

}  // namespace dms::test

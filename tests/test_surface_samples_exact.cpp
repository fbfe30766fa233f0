// Guards of the fast surface-sample generation (grid neighbours by merge joins, octant conflict
// tests, radix-sorted candidates, plane-clipped exact Voronoi areas with walked seeds): checks
// against independent brute-force computations on small meshes chosen to hit the special cases
// (faces lying exactly on grid-cell planes, a fold whose cells wrap across it, a slab thinner
// than r whose cells reach the other side, a curved mesh), and bit-identity across thread counts
// in every area mode.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include <tbb/task_arena.h>

#include <dms/sampling/surface_samples.h>

#include "samples_test_meshes.h"

namespace dms {
namespace {

using test::OwnedMesh;

struct D3 {
    double x, y, z;
};
D3 Sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double Dot3(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 Cross3(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
D3 ToD3(Vec3f p) { return {p.x, p.y, p.z}; }

double PolygonArea(const std::vector<D3> &v) {
    if (v.size() < 3) return 0;
    D3 s{0, 0, 0};
    for (size_t i = 1; i + 1 < v.size(); ++i) {
        D3 c = Cross3(Sub(v[i], v[0]), Sub(v[i + 1], v[0]));
        s = {s.x + c.x, s.y + c.y, s.z + c.z};
    }
    return 0.5 * std::sqrt(Dot3(s, s));
}

/// Part of triangle `tri` closer to pts[i] than to every other point: clipped by ALL bisectors.
double BruteCellArea(std::vector<D3> poly, const std::vector<D3> &pts, size_t i) {
    const D3 s = pts[i];
    for (size_t j = 0; j < pts.size() && !poly.empty(); ++j) {
        if (j == i) continue;
        const D3 n = Sub(pts[j], s);
        const double c = 0.5 * (Dot3(pts[j], pts[j]) - Dot3(s, s));
        std::vector<D3> out;
        for (size_t k = 0; k < poly.size(); ++k) {
            const D3 a = poly[k], b = poly[(k + 1) % poly.size()];
            const double fa = Dot3(n, a) - c, fb = Dot3(n, b) - c;
            if (fa <= 0) out.push_back(a);
            if ((fa <= 0) != (fb <= 0)) {
                const double t = fa / (fa - fb);
                out.push_back({a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t});
            }
        }
        poly = std::move(out);
    }
    return PolygonArea(poly);
}

/// Brute-force restricted Voronoi areas on a triangle mesh. Per triangle, a point can own part of
/// it only if |p - c| - R <= |q - c| + R for the point q nearest to the centroid c (R: the largest
/// distance from c to a vertex); those are clipped by every other point.
std::vector<double> BruteAreas(const OwnedMesh &m, const std::vector<SurfaceSample> &s) {
    std::vector<D3> pts;
    for (const SurfaceSample &x : s) pts.push_back(ToD3(x.p));
    std::vector<double> a(s.size(), 0);
    for (size_t t = 0; t < m.NumTriangles(); ++t) {
        const std::vector<D3> tri = {ToD3(m.positions[m.indices[3 * t]]), ToD3(m.positions[m.indices[3 * t + 1]]),
                                     ToD3(m.positions[m.indices[3 * t + 2]])};
        const D3 c = {(tri[0].x + tri[1].x + tri[2].x) / 3, (tri[0].y + tri[1].y + tri[2].y) / 3,
                      (tri[0].z + tri[1].z + tri[2].z) / 3};
        double R = 0, nearest = 1e300;
        for (const D3 &v : tri) R = std::max(R, std::sqrt(Dot3(Sub(v, c), Sub(v, c))));
        for (const D3 &p : pts) nearest = std::min(nearest, std::sqrt(Dot3(Sub(p, c), Sub(p, c))));
        for (size_t i = 0; i < pts.size(); ++i)
            if (std::sqrt(Dot3(Sub(pts[i], c), Sub(pts[i], c))) - R <= nearest + R + 1e-9)
                a[i] += BruteCellArea(tri, pts, i);
    }
    return a;
}

void AddQuad(OwnedMesh &m, Vec3f o, Vec3f u, Vec3f v, int n) {
    const uint32_t base = uint32_t(m.positions.size());
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) m.positions.push_back(o + u * (float(i) / n) + v * (float(j) / n));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const uint32_t a = base + uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
            m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
}

/// Axis-aligned unit cube [0, 1]^3 of 12 triangles: with r = 1/16 its faces lie exactly on the
/// planes of the sampler's grid (cells of 2r from the bounds' minimum).
OwnedMesh Cube() {
    OwnedMesh m;
    AddQuad(m, {0, 0, 0}, {0, 1, 0}, {1, 0, 0}, 1);
    AddQuad(m, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, 1);
    AddQuad(m, {0, 0, 0}, {1, 0, 0}, {0, 0, 1}, 1);
    AddQuad(m, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, 1);
    AddQuad(m, {0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 1);
    AddQuad(m, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1);
    return m;
}

/// Two 2 x 2 sheets `gap` apart, facing away from each other (a slab thinner than r).
OwnedMesh Slab(float gap) {
    OwnedMesh m;
    AddQuad(m, {-1, -1, 0}, {0, 2, 0}, {2, 0, 0}, 4);
    AddQuad(m, {-1, -1, gap}, {2, 0, 0}, {0, 2, 0}, 4);
    return m;
}

/// Two 2 x 1 sheets meeting at a 30-degree fold along the x axis.
OwnedMesh Fold() {
    OwnedMesh m;
    const float a = float(M_PI) / 12;
    AddQuad(m, {-1, 0, 0}, {2, 0, 0}, {0, std::cos(a), std::sin(a)}, 5);
    AddQuad(m, {-1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {2, 0, 0}, 5);
    return m;
}

std::vector<SurfaceSample> Sample(const OwnedMesh &m, float r, uint64_t seed, SampleAreas areas, int threads) {
    SurfaceSamplerOptions o;
    o.seed = seed;
    o.areas = areas;
    tbb::task_arena arena(threads);
    std::vector<SurfaceSample> s;
    arena.execute([&] { s = SampleMeshPoissonDisk(m.View(), r, 0, o); });
    return s;
}

struct Case {
    const char *name;
    OwnedMesh mesh;
    float r;
};

std::vector<Case> Cases() {
    std::vector<Case> c;
    c.push_back({"cube on grid planes", Cube(), 1.f / 16});
    c.push_back({"slab 0.3 r", Slab(0.03f), 0.1f});
    c.push_back({"fold", Fold(), 0.08f});
    c.push_back({"icosphere", test::MakeIcosphere(2), 0.12f});
    return c;
}

TEST(SurfaceSamplesExact, VoronoiAreasEqualBruteForce) {
    for (const Case &c : Cases()) {
        const std::vector<SurfaceSample> s = Sample(c.mesh, c.r, 4, SampleAreas::Voronoi, 2);
        ASSERT_GT(s.size(), 200u) << c.name;
        const std::vector<double> want = BruteAreas(c.mesh, s);
        double maxRel = 0, sum = 0, wantSum = 0;
        for (size_t i = 0; i < s.size(); ++i) {
            maxRel = std::max(maxRel, std::abs(s[i].area - want[i]) / want[i]);
            sum += s[i].area;
            wantSum += want[i];
        }
        EXPECT_LT(maxRel, 1e-5) << c.name << ", " << s.size() << " samples";
        EXPECT_NEAR(sum, wantSum, 1e-6 * wantSum) << c.name;
    }
}

TEST(SurfaceSamplesExact, PoissonDiskPropertyAndDensityByBruteForce) {
    for (const Case &c : Cases()) {
        const std::vector<SurfaceSample> s = Sample(c.mesh, c.r, 9, SampleAreas::Uniform, 3);
        ASSERT_GT(s.size(), 200u) << c.name;
        double minD2 = 1e300;
        for (size_t i = 0; i < s.size(); ++i)
            for (size_t j = i + 1; j < s.size(); ++j) minD2 = std::min(minD2, double(DistanceSquared(s[i].p, s[j].p)));
        EXPECT_GE(std::sqrt(minD2), c.r * (1 - 1e-6)) << c.name;
        EXPECT_LT(std::sqrt(minD2), 1.1 * c.r) << c.name;  // dense: some pairs are near r
        // Same density as documented (kAreaPerSampleFactor r^2 per sample), within 12% (these
        // meshes are small: their borders and the slab's mutual suppression count).
        double area = 0;
        for (const SurfaceSample &x : s) area += x.area;
        const double perSample = area / double(s.size()) / (double(c.r) * c.r);
        if (std::string(c.name).rfind("slab", 0) != 0) {
            EXPECT_GT(perSample, kAreaPerSampleFactor * 0.88) << c.name;
            EXPECT_LT(perSample, kAreaPerSampleFactor * 1.12) << c.name;
        }
        // No sample is farther than 2r from any mesh vertex (coverage, maximality of the set).
        for (const Vec3f &v : c.mesh.positions) {
            float best = 1e30f;
            for (const SurfaceSample &x : s) best = std::min(best, DistanceSquared(v, x.p));
            EXPECT_LE(std::sqrt(best), 2 * c.r) << c.name;
        }
    }
}

TEST(SurfaceSamplesExact, BitIdenticalAcrossThreadCountsInEveryAreaMode) {
    std::vector<Case> cases = Cases();
    cases.push_back({"large triangles", test::MakeSquare(1.f, 1), 0.01f});  // sub-triangles
    cases.push_back({"icosphere 4", test::MakeIcosphere(4), 0.015f});
    for (const Case &c : cases)
        for (SampleAreas mode : {SampleAreas::Voronoi, SampleAreas::MonteCarlo, SampleAreas::Uniform}) {
            const std::vector<SurfaceSample> a = Sample(c.mesh, c.r, 21, mode, 1);
            ASSERT_GT(a.size(), 200u) << c.name;
            for (int threads : {2, 3, 5}) {
                const std::vector<SurfaceSample> b = Sample(c.mesh, c.r, 21, mode, threads);
                ASSERT_EQ(a.size(), b.size()) << c.name << ", " << threads << " threads";
                EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(SurfaceSample)))
                    << c.name << ", mode " << int(mode) << ", " << threads << " threads";
            }
        }
}

}  // namespace
}  // namespace dms

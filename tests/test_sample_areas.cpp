// Surface-sample areas (issue 13): the exact restricted Voronoi areas against an independent
// brute-force computation (every face polygon clipped by the bisector planes of ALL other
// samples), on a finely triangulated square and on a closed box whose cells wrap around edges;
// the uniform mode; all modes sum to the mesh area.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <dms/sampling/surface_samples.h>

#include "samples_test_meshes.h"

namespace {

using namespace dms;

struct D3 {
    double x, y, z;
};
D3 Sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double Dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 Cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

double PolygonArea(const std::vector<D3> &v) {
    if (v.size() < 3) return 0;
    D3 s{0, 0, 0};
    for (size_t i = 1; i + 1 < v.size(); ++i) {
        D3 c = Cross(Sub(v[i], v[0]), Sub(v[i + 1], v[0]));
        s = {s.x + c.x, s.y + c.y, s.z + c.z};
    }
    return 0.5 * std::sqrt(Dot(s, s));
}

/// Area of polygon `face` closer to samples[i] than to every other sample: O(N) clips.
double BruteCellArea(std::vector<D3> poly, const std::vector<D3> &pts, size_t i) {
    const D3 s = pts[i];
    for (size_t j = 0; j < pts.size() && !poly.empty(); ++j) {
        if (j == i) continue;
        const D3 n = Sub(pts[j], s);
        const double c = 0.5 * (Dot(pts[j], pts[j]) - Dot(s, s));
        std::vector<D3> out;
        for (size_t k = 0; k < poly.size(); ++k) {
            const D3 a = poly[k], b = poly[(k + 1) % poly.size()];
            const double fa = Dot(n, a) - c, fb = Dot(n, b) - c;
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

/// Brute-force restricted Voronoi areas over planar convex faces (given as polygons).
std::vector<double> BruteAreas(const std::vector<std::vector<D3>> &faces, const std::vector<SurfaceSample> &s) {
    std::vector<D3> pts;
    for (const SurfaceSample &x : s) pts.push_back({x.p.x, x.p.y, x.p.z});
    std::vector<double> a(s.size(), 0);
    for (size_t i = 0; i < s.size(); ++i)
        for (const auto &f : faces) a[i] += BruteCellArea(f, pts, i);
    return a;
}

void ExpectAreasMatch(const std::vector<SurfaceSample> &s, const std::vector<double> &want) {
    ASSERT_EQ(s.size(), want.size());
    double maxRel = 0;
    for (size_t i = 0; i < s.size(); ++i) maxRel = std::max(maxRel, std::abs(s[i].area - want[i]) / want[i]);
    EXPECT_LT(maxRel, 1e-4) << s.size() << " samples";
}

TEST(SampleAreas, VoronoiEqualsBruteForceOnATriangulatedSquare) {
    const test::OwnedMesh m = test::MakeSquare(1.f, 7);  // 98 triangles, cells cross their edges
    SurfaceSamplerOptions o;
    o.seed = 3;
    const std::vector<SurfaceSample> s = SampleMeshPoissonDisk(m.View(), 0.08f, 0, o);
    ASSERT_GT(s.size(), 300u);
    ExpectAreasMatch(s, BruteAreas({{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}}, s));
    double sum = 0;
    for (const SurfaceSample &x : s) sum += x.area;
    EXPECT_NEAR(sum, 4.0, 1e-5);
}

TEST(SampleAreas, VoronoiEqualsBruteForceOnABox) {
    // A closed 2 x 1 x 0.5 box of 12 large triangles: cells near edges and corners extend onto
    // the neighbouring faces, and each face is split into sub-triangles by the algorithm.
    const float X = 1, Y = 0.5f, Z = 0.25f;
    test::OwnedMesh m;
    m.positions = {{-X, -Y, -Z}, {X, -Y, -Z}, {X, Y, -Z}, {-X, Y, -Z},
                   {-X, -Y, Z},  {X, -Y, Z},  {X, Y, Z},  {-X, Y, Z}};
    m.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    SurfaceSamplerOptions o;
    o.seed = 5;
    const std::vector<SurfaceSample> s = SampleMeshPoissonDisk(m.View(), 0.07f, 0, o);
    ASSERT_GT(s.size(), 500u);
    auto P = [&](int i) { return D3{m.positions[i].x, m.positions[i].y, m.positions[i].z}; };
    const std::vector<std::vector<D3>> faces = {{P(0), P(1), P(2), P(3)}, {P(4), P(5), P(6), P(7)},
                                                {P(0), P(1), P(5), P(4)}, {P(1), P(2), P(6), P(5)},
                                                {P(2), P(3), P(7), P(6)}, {P(3), P(0), P(4), P(7)}};
    ExpectAreasMatch(s, BruteAreas(faces, s));
}

TEST(SampleAreas, EveryModeSumsToTheMeshAreaAndUniformIsAOverN) {
    const test::OwnedMesh m = test::MakeIcosphere(3, 1.f);
    const double area = test::OwnedMeshArea(m);
    for (SampleAreas mode : {SampleAreas::Voronoi, SampleAreas::Uniform, SampleAreas::MonteCarlo}) {
        SurfaceSamplerOptions o;
        o.areas = mode;
        const std::vector<SurfaceSample> s = SampleMeshPoissonDisk(m.View(), 0.05f, 0, o);
        double sum = 0, mn = 1e30, mx = 0;
        for (const SurfaceSample &x : s) {
            sum += x.area;
            mn = std::min(mn, double(x.area));
            mx = std::max(mx, double(x.area));
        }
        EXPECT_NEAR(sum, area, 1e-5 * area);
        if (mode == SampleAreas::Uniform) EXPECT_NEAR(mn, mx, 1e-6 * mx);
        else EXPECT_GT(mx, mn * 1.05);
    }
}

}  // namespace

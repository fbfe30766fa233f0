// Embree scene: closest hits and occlusion against analytic ray/triangle results, normals and
// orientation, instancing, and the batched visibility service against brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <dms_pbrt/embree_scene.h>

using namespace dms;
using namespace dms::pbrt;

namespace {
/// Unit quad [0,1]^2 at z = 0 (two triangles, normal +z).
std::shared_ptr<TriangleMesh> Quad() {
    auto m = std::make_shared<TriangleMesh>();
    m->p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m->indices = {0, 1, 2, 0, 2, 3};
    return m;
}
EmbreeMeshDesc Desc(std::shared_ptr<TriangleMesh> m, Transform t = Transform(), int mat = -1) {
    EmbreeMeshDesc d;
    d.mesh = std::move(m);
    d.renderFromObject = t;
    d.material = mat;
    return d;
}
/// Analytic ray/triangle intersection (Moller-Trumbore, double): t or -1.
double RayTriangle(Vec3f o, Vec3f d, Vec3f a, Vec3f b, Vec3f c) {
    auto sub = [](Vec3f x, Vec3f y) { return std::array<double, 3>{double(x.x) - y.x, double(x.y) - y.y, double(x.z) - y.z}; };
    auto cross = [](std::array<double, 3> x, std::array<double, 3> y) {
        return std::array<double, 3>{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
    };
    auto dot = [](std::array<double, 3> x, std::array<double, 3> y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
    std::array<double, 3> e1 = sub(b, a), e2 = sub(c, a), dd{d.x, d.y, d.z};
    auto pv = cross(dd, e2);
    double det = dot(e1, pv);
    if (std::abs(det) < 1e-14) return -1;
    auto tv = sub(o, a);
    double u = dot(tv, pv) / det;
    if (u < 0 || u > 1) return -1;
    auto qv = cross(tv, e1);
    double v = dot(dd, qv) / det;
    if (v < 0 || u + v > 1) return -1;
    double t = dot(e2, qv) / det;
    return t > 0 ? t : -1;
}
}  // namespace

TEST(Embree, ClosestHitOnQuadMatchesAnalytic) {
    EmbreeSceneDesc desc;
    desc.meshes.push_back(Desc(Quad(), Transform::Translate({0, 0, 2}), 7));
    EmbreeScene scene(desc);
    SurfaceHit h;
    ASSERT_TRUE(scene.Intersect(Ray{{0.25f, 0.5f, 0}, {0, 0, 1}}, &h));
    EXPECT_NEAR(h.t, 2, 1e-6);
    EXPECT_NEAR(h.p.x, 0.25f, 1e-6);
    EXPECT_NEAR(h.p.y, 0.5f, 1e-6);
    EXPECT_NEAR(h.p.z, 2, 1e-6);
    EXPECT_NEAR(h.ng.z, 1, 1e-6);
    EXPECT_EQ(h.material, 7);
    EXPECT_EQ(h.instance, -1);
    EXPECT_EQ(h.mesh, 0u);
    // Oblique ray onto the second triangle.
    Vec3f d = Normalize(Vec3f(0.1f, 0.3f, 1));
    ASSERT_TRUE(scene.Intersect(Ray{{0.2f, 0.1f, 0}, d}, &h));
    double t = RayTriangle({0.2f, 0.1f, 0}, d, {0, 0, 2}, {1, 1, 2}, {0, 1, 2});
    EXPECT_NEAR(h.t, t, 1e-5);
    EXPECT_EQ(h.primitive, 1u);
    EXPECT_FALSE(scene.Intersect(Ray{{1.5f, 0.5f, 0}, {0, 0, 1}}, &h));
    EXPECT_FALSE(scene.Intersect(Ray{{0.5f, 0.5f, 0}, {0, 0, 1}, 0, 1.9f}, &h));  // tMax short
    EXPECT_FALSE(scene.Intersect(Ray{{0.5f, 0.5f, 0}, {0, 0, -1}}, &h));
    EXPECT_TRUE(scene.Occluded(Ray{{0.5f, 0.5f, 0}, {0, 0, 1}, 0, 3}));
    EXPECT_FALSE(scene.Occluded(Ray{{0.5f, 0.5f, 0}, {0, 0, 1}, 0, 1.9f}));
    EXPECT_FALSE(scene.Occluded(Ray{{0.5f, 0.5f, 0}, {0, 0, 1}, 5, 5}));  // empty segment
    EXPECT_NEAR(scene.BoundingRadius(), 0.5f * std::sqrt(2.f), 1e-6);
    EXPECT_EQ(scene.TriangleCount(), 2);
}

TEST(Embree, OrientationAndShadingNormals) {
    // ReverseOrientation flips; a mirroring transform does not (pbrt's rule).
    EmbreeSceneDesc desc;
    EmbreeMeshDesc rev = Desc(Quad());
    rev.reverseOrientation = true;
    desc.meshes.push_back(rev);
    desc.meshes.push_back(Desc(Quad(), Transform::Translate({0, 0, 1}) * Transform::Scale(-1, 1, 1)));
    auto withN = Quad();
    withN->n = {{0, 0, 1}, {0, 0, 1}, {1, 0, 1}, {0, 0, 1}};
    desc.meshes.push_back(Desc(withN, Transform::Translate({0, 0, 2}) * Transform::Scale(1, 1, -1)));
    EmbreeScene scene(desc);
    SurfaceHit h;
    ASSERT_TRUE(scene.Intersect(Ray{{0.5f, 0.5f, -1}, {0, 0, 1}}, &h));
    EXPECT_NEAR(h.ng.z, -1, 1e-6);
    ASSERT_TRUE(scene.Intersect(Ray{{-0.5f, 0.5f, 0.5f}, {0, 0, 1}}, &h));
    EXPECT_NEAR(h.ng.z, 1, 1e-6);  // Scale(-1,1,1) keeps the object-space +z normal
    ASSERT_TRUE(scene.Intersect(Ray{{0.6f, 0.5f, 1.5f}, {0, 0, 1}}, &h));
    // Scale(1,1,-1): normals become -z; interpolated ns has a +x component from vertex 2.
    EXPECT_LT(h.ns.z, 0);
    EXPECT_GT(h.ns.x, 0);
    EXPECT_NEAR(Length(h.ns), 1, 1e-5);
    EXPECT_NEAR(h.ng.z, -1, 1e-6);
}

TEST(Embree, InstancesOfOneDefinitionAreBothHit) {
    EmbreeSceneDesc desc;
    EmbreePrototype proto;
    proto.meshes.push_back(Desc(Quad(), Transform(), 3));
    desc.prototypes.push_back(proto);
    desc.instances.push_back({0, Transform::Translate({0, 0, 5})});
    desc.instances.push_back({0, Transform::Translate({10, 0, 0}) * Transform::Rotate(90, {0, 1, 0})});
    desc.meshes.push_back(Desc(Quad(), Transform::Translate({0, 0, -3})));
    EmbreeScene scene(desc);
    SurfaceHit h;
    ASSERT_TRUE(scene.Intersect(Ray{{0.5f, 0.5f, 0}, {0, 0, 1}}, &h));
    EXPECT_EQ(h.instance, 0);
    EXPECT_NEAR(h.t, 5, 1e-5);
    EXPECT_EQ(h.material, 3);
    // Rotate 90 about y takes the quad to the plane x = 0 (normal +x), then to x = 10.
    ASSERT_TRUE(scene.Intersect(Ray{{0, 0.5f, -0.5f}, {1, 0, 0}}, &h));
    EXPECT_EQ(h.instance, 1);
    EXPECT_NEAR(h.t, 10, 1e-5);
    EXPECT_NEAR(h.p.x, 10, 1e-5);
    EXPECT_NEAR(h.ng.x, 1, 1e-5);
    ASSERT_TRUE(scene.Intersect(Ray{{0.5f, 0.5f, 0}, {0, 0, -1}}, &h));
    EXPECT_EQ(h.instance, -1);
    EXPECT_EQ(scene.TriangleCount(), 6);
    Bounds3f b = scene.Bounds();
    EXPECT_NEAR(b.pMax.x, 10, 1e-5);
    EXPECT_NEAR(b.pMax.z, 5, 1e-5);
    EXPECT_NEAR(b.pMin.z, -3, 1e-5);
}

TEST(Embree, BatchedQueriesMatchBruteForce) {
    // A random triangle soup; rays between random points; compare every packet width with an
    // analytic brute-force test.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(-1, 1);
    auto soup = std::make_shared<TriangleMesh>();
    for (int i = 0; i < 60; ++i) {
        Vec3f c(U(rng), U(rng), U(rng));
        for (int k = 0; k < 3; ++k) soup->p.push_back(c + Vec3f(U(rng), U(rng), U(rng)) * 0.3f);
        for (int k = 0; k < 3; ++k) soup->indices.push_back(uint32_t(3 * i + k));
    }
    EmbreeSceneDesc desc;
    desc.meshes.push_back(Desc(soup));
    std::vector<Ray> rays;
    std::vector<uint8_t> want;
    std::vector<double> wantT;
    for (int i = 0; i < 1000; ++i) {
        Vec3f a(U(rng) * 1.5f, U(rng) * 1.5f, U(rng) * 1.5f), b(U(rng) * 1.5f, U(rng) * 1.5f, U(rng) * 1.5f);
        float len = Distance(a, b);
        Ray r{a, (b - a) / len, 0, len};
        double best = 1e30;
        for (int t = 0; t < 60; ++t) {
            double tt = RayTriangle(a, r.d, soup->p[3 * t], soup->p[3 * t + 1], soup->p[3 * t + 2]);
            if (tt > 0 && tt < best) best = tt;
        }
        // Skip rays grazing a triangle edge or ending right at a surface (ambiguous in float).
        bool ambiguous = std::abs(best - len) < 1e-3;
        if (ambiguous) continue;
        rays.push_back(r);
        want.push_back(best < len);
        wantT.push_back(best);
    }
    for (int width : {1, 4, 8, 16}) {
        EmbreeScene scene(desc, width);
        std::vector<uint8_t> occ(rays.size()), found(rays.size());
        std::vector<SurfaceHit> hits(rays.size());
        scene.Occluded(rays, occ);
        scene.Intersect(rays, hits, found);
        int mismatches = 0, tMismatch = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
            mismatches += occ[i] != want[i];
            mismatches += found[i] != want[i];
            if (found[i] && want[i]) tMismatch += std::abs(hits[i].t - wantT[i]) > 1e-4;
        }
        // Rays through shared edges may legitimately differ; allow a handful in 1000.
        EXPECT_LE(mismatches, 3) << "packet width " << width;
        EXPECT_EQ(tMismatch, 0) << "packet width " << width;
        EmbreeVisibility vis(scene);
        std::vector<uint8_t> occ2(rays.size());
        vis.Occluded(rays, occ2);
        EXPECT_EQ(occ, occ2);
        EXPECT_EQ(vis.RayCount(), int64_t(rays.size()));
    }
}

TEST(Embree, RejectsMalformedMeshes) {
    auto bad = Quad();
    bad->indices.push_back(9);
    bad->indices.push_back(0);
    bad->indices.push_back(1);
    EmbreeSceneDesc desc;
    desc.meshes.push_back(Desc(bad));
    EXPECT_THROW(EmbreeScene{desc}, std::invalid_argument);
    EmbreeSceneDesc d2;
    d2.instances.push_back({3, Transform()});
    EXPECT_THROW(EmbreeScene{d2}, std::invalid_argument);
    EmbreeSceneDesc empty;
    EmbreeScene s(empty);
    SurfaceHit h;
    EXPECT_FALSE(s.Intersect(Ray{{0, 0, 0}, {0, 0, 1}}, &h));
    EXPECT_EQ(s.BoundingRadius(), 0);
}

// Tests of the exact irradiance and the reference method (dms/lights/irradiance.h, dms/reference.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include <dms/diffusion/fresnel.h>
#include <dms/lights/irradiance.h>
#include <dms/diffusion/profile.h>
#include <dms/reference.h>
#include <dms/sampling/surface_samples.h>

#include "samples_test_meshes.h"

namespace dms {
namespace {

/// Nothing is ever occluded.
class AllVisible final : public Visibility {
  public:
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occluded) const override {
        for (size_t i = 0; i < rays.size(); ++i) occluded[i] = 0;
    }
};

/// Brute-force occlusion by a list of triangles (Moller-Trumbore), test only.
class TriangleOccluder final : public Visibility {
  public:
    explicit TriangleOccluder(const test::OwnedMesh &m) {
        for (size_t t = 0; t < m.NumTriangles(); ++t)
            tris.push_back({m.positions[m.indices[3 * t]], m.positions[m.indices[3 * t + 1]],
                            m.positions[m.indices[3 * t + 2]]});
    }
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occluded) const override {
        for (size_t i = 0; i < rays.size(); ++i) {
            occluded[i] = 0;
            for (const auto &t : tris)
                if (Hit(rays[i], t)) { occluded[i] = 1; break; }
        }
    }

  private:
    struct Tri { Vec3f a, b, c; };
    static bool Hit(const ShadowRay &r, const Tri &t) {
        Vec3f e1 = t.b - t.a, e2 = t.c - t.a, pv = Cross(r.d, e2);
        float det = Dot(e1, pv);
        if (std::abs(det) < 1e-12f) return false;
        Vec3f tv = r.o - t.a;
        float u = Dot(tv, pv) / det;
        if (u < 0 || u > 1) return false;
        Vec3f qv = Cross(tv, e1);
        float v = Dot(r.d, qv) / det;
        if (v < 0 || u + v > 1) return false;
        float d = Dot(e2, qv) / det;
        return d >= r.tMin && d <= r.tMax;
    }
    std::vector<Tri> tris;
};

/// Medium of the slab tests: mean free path ~0.2, diffusion lengths 1.15 / 0.81 / 0.57.
DiffusionProfile SlabProfile() {
    MediumCoefficients mc{RGB(0.05f, 0.1f, 0.2f), RGB(5.f), 1.3f};
    return DiffusionProfile::Create(ProfileModel::BetterDipole, mc);
}

/// A square slab [-16, 16]^2 (two triangles, facing +z): ~14 diffusion lengths from the centre to
/// the edge in the widest channel, so the truncated tail is below 1e-5 of R_total.
struct SlabScene {
    test::OwnedMesh mesh = test::MakeSquare(16.f, 1);
    std::vector<TranslucentObject> objects;
    std::vector<DiffusionProfile> media{SlabProfile()};
    std::vector<Vpl> lights;
    std::vector<CameraSample> cams;
    AllVisible vis;
    SceneInput scene;
    explicit SlabScene(int nCams = 64, uint32_t seed = 1) {
        objects = {{mesh.View(), 0}};
        Vpl sun;
        sun.type = VplType::Directional;
        sun.p = {0, 0, 1};
        sun.intensity = RGB(2.f, 1.f, 0.5f);  // irradiance at normal incidence
        lights = {sun};
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-1, 1);
        for (int i = 0; i < nCams; ++i) {
            Vec3f wo = Normalize(Vec3f(0.5f * u(rng), 0.5f * u(rng), 1.f));
            cams.push_back({{u(rng), u(rng), 0.f}, {0, 0, 1}, wo, 0});
        }
        scene.objects = objects;
        scene.media = media;
        scene.lights = lights;
        scene.cameraSamples = cams;
        scene.visibility = &vis;
    }
    /// Closed form (1/pi) Ft(eta, w_o) Ft(eta, 0) E R_total for camera sample i.
    RGB Expected(size_t i) const {
        const DiffusionProfile &p = media[0];
        double ftIn = FtDielectric(1.0, p.Eta()), ftOut = FtDielectric(Dot(cams[i].n, cams[i].wo), p.Eta());
        std::array<double, 3> total = p.TotalReflectanceDouble();
        RGB e = lights[0].intensity;
        return RGB(float(ftOut * ftIn * e.r * total[0] / M_PI), float(ftOut * ftIn * e.g * total[1] / M_PI),
                   float(ftOut * ftIn * e.b * total[2] / M_PI));
    }
};

struct SlabError {
    double meanBias[3] = {0, 0, 0};  ///< mean of L/L_expected - 1 over the camera samples
    double rms = 0;                  ///< RMS of the relative error over camera samples and channels
    double maxAbs = 0;
    int64_t samples = 0;
};

SlabError MeasureSlab(float radius, uint64_t seed) {
    SlabScene s;
    CommonOptions o;
    o.sampleRadius = radius;
    o.seed = seed;
    Result r = RenderReference(s.scene, o);
    SlabError err;
    err.samples = r.stats.counts.surfaceSamples;
    for (size_t i = 0; i < s.cams.size(); ++i) {
        RGB want = s.Expected(i);
        for (int c = 0; c < 3; ++c) {
            double rel = r.radiance[i][c] / want[c] - 1;
            err.meanBias[c] += rel / double(s.cams.size());
            err.rms += rel * rel;
            err.maxAbs = std::max(err.maxAbs, std::abs(rel));
        }
    }
    err.rms = std::sqrt(err.rms / (3.0 * s.cams.size()));
    return err;
}

TEST(Reference, SlabMatchesClosedFormAndConverges) {
    // Radii 0.4 .. 0.05 = 2 .. 0.25 mean free paths (the default is 0.5 mfp).
    const float radii[] = {0.4f, 0.2f, 0.1f, 0.05f};
    SlabError e[4];
    for (int i = 0; i < 4; ++i) {
        e[i] = MeasureSlab(radii[i], 7);
        std::printf("[ slab ] r = %.3f: %lld samples, mean bias (%+.5f %+.5f %+.5f), rms %.5f, max %.5f\n",
                    radii[i], (long long)e[i].samples, e[i].meanBias[0], e[i].meanBias[1], e[i].meanBias[2],
                    e[i].rms, e[i].maxAbs);
    }
    // Stated discretisation error (measured: r = 0.1, the default 0.5 mfp: rms 2.9%, max 7.9%,
    // mean -0.4%; r = 0.05: rms 1.6%, max 4.5%, mean +0.9%). Bounds with some margin:
    EXPECT_LT(e[2].rms, 0.04);
    EXPECT_LT(e[2].maxAbs, 0.12);
    EXPECT_LT(e[3].rms, 0.025);
    EXPECT_LT(e[3].maxAbs, 0.07);
    for (int c = 0; c < 3; ++c) {
        EXPECT_LT(std::abs(e[2].meanBias[c]), 0.02);
        EXPECT_LT(std::abs(e[3].meanBias[c]), 0.02);
    }
    // Convergence: the error shrinks with the radius (about linearly).
    EXPECT_LT(e[1].rms, e[0].rms);
    EXPECT_LT(e[2].rms, e[1].rms);
    EXPECT_LT(e[3].rms, e[2].rms);
    EXPECT_LT(e[3].rms, 0.25 * e[0].rms);
}

TEST(Reference, IdenticalForOneAndTwoThreads) {
    // A sphere under several VPL types with an occluder: exercises shadows and every VPL kind.
    test::OwnedMesh sphere = test::MakeIcosphere(4, 1.f);
    test::OwnedMesh occ = test::MakeSquare(0.6f, 1, 1.5f);
    std::vector<TranslucentObject> objects{{sphere.View(), 0}};
    std::vector<DiffusionProfile> media{SlabProfile()};
    std::vector<Vpl> lights;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int i = 0; i < 40; ++i) {
        Vpl l;
        l.type = VplType(i % 3);
        Vec3f d = Normalize(Vec3f(u(rng), u(rng), u(rng) + 1.5f));
        l.p = l.type == VplType::Directional ? d : d * 3.f;
        l.n = -d;
        l.intensity = RGB(1.f + u(rng), 1.f, 0.5f);
        lights.push_back(l);
    }
    std::vector<CameraSample> cams;
    for (int i = 0; i < 200; ++i) {
        Vec3f n = Normalize(Vec3f(u(rng), u(rng), u(rng)));
        cams.push_back({n, n, Normalize(n + Vec3f(0, 0, 0.5f)), 0});
    }
    TriangleOccluder vis(occ);
    SceneInput scene;
    scene.objects = objects;
    scene.media = media;
    scene.lights = lights;
    scene.cameraSamples = cams;
    scene.visibility = &vis;
    CommonOptions o;
    o.sampleRadius = 0.05f;
    o.vplClampDistance = 0.1f;
    o.seed = 11;
    Result r[2];
    for (int t = 0; t < 2; ++t) {
        o.nthreads = t + 1;
        r[t] = RenderReference(scene, o);
    }
    ASSERT_EQ(r[0].radiance.size(), cams.size());
    EXPECT_EQ(0, std::memcmp(r[0].radiance.data(), r[1].radiance.data(), cams.size() * sizeof(RGB)));
    EXPECT_EQ(r[0].stats.counts.shadowRays, r[1].stats.counts.shadowRays);
    EXPECT_GT(r[0].stats.counts.shadowRays, 0);
    EXPECT_EQ(r[0].stats.counts.nonfinite, 0);
    EXPECT_EQ(r[0].stats.counts.cameraSamples, 200);
    EXPECT_EQ(r[0].stats.counts.irradianceFull, r[0].stats.counts.surfaceSamples);
    int lit = 0;
    for (const RGB &L : r[0].radiance) {
        EXPECT_TRUE(IsFinite(L));
        EXPECT_GE(L.r, 0.f);
        lit += L.r > 0;
    }
    EXPECT_GT(lit, 150);
}

TEST(Irradiance, ShadowedSamplesGetZero) {
    // Slab z = 0 under a sun at normal incidence; an occluder covers x < 0 at height 1.
    test::OwnedMesh slab = test::MakeSquare(2.f, 2);
    test::OwnedMesh occ;
    occ.positions = {{-3, -3, 1}, {0, -3, 1}, {0, 3, 1}, {-3, 3, 1}};
    occ.indices = {0, 1, 2, 0, 2, 3};
    TriangleOccluder vis(occ);
    std::vector<SurfaceSample> s = SampleMeshPoissonDisk(slab.View(), 0.05f, 0, {});
    Vpl sun;
    sun.type = VplType::Directional;
    sun.p = {0, 0, 1};
    sun.intensity = RGB(3.f);
    std::vector<Vpl> lights{sun};
    std::vector<float> eta{1.3f};
    IrradianceOptions io;
    int64_t rays = 0;
    std::vector<RGB> e = ComputeIrradianceExact(s, {}, eta, lights, vis, io, &rays);
    ASSERT_EQ(e.size(), s.size());
    EXPECT_EQ(rays, int64_t(s.size()));
    const float lit = 3.f * float(FtDielectric(1.0, 1.3));
    int shadowed = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i].p.x < -1e-3f) {
            EXPECT_EQ(e[i], RGB()) << "sample at x = " << s[i].p.x;
            ++shadowed;
        } else if (s[i].p.x > 1e-3f) {
            EXPECT_NEAR(e[i].r, lit, 1e-5f);
        }
    }
    EXPECT_GT(shadowed, int(s.size()) / 3);

    // Subset by indices, other batch sizes: identical values.
    std::vector<uint32_t> idx{5, 0, 17};
    io.raysPerBatch = 1;
    std::vector<RGB> sub = ComputeIrradianceExact(s, idx, eta, lights, vis, io);
    for (size_t k = 0; k < idx.size(); ++k) EXPECT_EQ(sub[k], e[idx[k]]);
    idx.push_back(uint32_t(s.size()));
    EXPECT_THROW(ComputeIrradianceExact(s, idx, eta, lights, vis, io), std::invalid_argument);
    EXPECT_THROW(ComputeIrradianceExact(s, {}, {}, lights, vis, io), std::invalid_argument);
}

TEST(Irradiance, OrientedVplClosedFormWithFresnel) {
    SurfaceSample s;
    s.p = {0, 0, 0};
    s.n = {0, 0, 1};
    Vpl l;
    l.type = VplType::Oriented;
    l.p = {1, 0, 1};
    l.n = Normalize(Vec3f(-1, 0, -2));
    l.intensity = RGB(5.f);
    AllVisible vis;
    std::vector<SurfaceSample> samples{s};
    std::vector<Vpl> lights{l};
    std::vector<float> eta{1.5f};
    std::vector<RGB> e = ComputeIrradianceExact(samples, {}, eta, lights, vis, {});
    Vec3f w = Normalize(l.p - s.p);
    double cosS = Dot(s.n, w), cosL = -Dot(l.n, w);
    double want = 5.0 * cosS * cosL / 2.0 * FtDielectric(cosS, 1.5);
    EXPECT_NEAR(e[0].g, want, 1e-5 * want);
    // Behind the surface: nothing, and no ray.
    lights[0].p = {1, 0, -1};
    int64_t rays = -1;
    e = ComputeIrradianceExact(samples, {}, eta, lights, vis, {}, &rays);
    EXPECT_EQ(e[0], RGB());
    EXPECT_EQ(rays, 0);
}

TEST(Reference, SkipsObjectsWithoutCameraSamplesAndCullsFrustum) {
    test::OwnedMesh a = test::MakeIcosphere(3, 1.f, {0, 0, 0});
    test::OwnedMesh b = test::MakeIcosphere(3, 1.f, {5, 0, 0});
    test::OwnedMesh c = test::MakeIcosphere(3, 1.f, {-50, 0, 0});
    std::vector<TranslucentObject> objects{{a.View(), 0}, {b.View(), 0}, {c.View(), 0}};
    std::vector<DiffusionProfile> media{SlabProfile()};
    Vpl sun;
    sun.type = VplType::Directional;
    sun.p = {0, 0, 1};
    sun.intensity = RGB(1.f);
    std::vector<Vpl> lights{sun};
    std::vector<CameraSample> cams{{{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, 0}};
    ViewFrustum frustum;
    for (Plane &p : frustum.planes) p = {{0, 0, 0}, 1};
    frustum.planes[0] = {{1, 0, 0}, 10};  // x >= -10
    AllVisible vis;
    SceneInput scene;
    scene.objects = objects;
    scene.media = media;
    scene.lights = lights;
    scene.cameraSamples = cams;
    scene.visibility = &vis;
    scene.frustum = &frustum;
    CommonOptions o;
    o.sampleRadius = 0.1f;
    std::vector<std::string> stages;
    o.progress = [&](const char *stage, int64_t done, int64_t total) {
        if (done == total) stages.push_back(stage);
    };
    Result r = RenderReference(scene, o);
    EXPECT_EQ(r.stats.counts.culledObjects, 1);
    EXPECT_EQ(r.stats.counts.skippedObjects, 1);
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, o);
    EXPECT_EQ(r.stats.counts.surfaceSamples, int64_t(set.size()));
    EXPECT_EQ(r.stats.counts.irradianceFull, int64_t(set.objects[0].count));
    EXPECT_GT(r.radiance[0].r, 0.f);
    EXPECT_NE(std::find(stages.begin(), stages.end(), "irradiance"), stages.end());
    EXPECT_NE(std::find(stages.begin(), stages.end(), "rendering"), stages.end());
    EXPECT_GE(r.stats.seconds.surfaceSamples, 0.0);
    // The prebuilt-sample overload gives the same radiance.
    Result r2 = RenderReference(scene, o, set);
    EXPECT_EQ(r2.radiance[0], r.radiance[0]);
    // Bad input.
    scene.visibility = nullptr;
    EXPECT_THROW(RenderReference(scene, o), std::invalid_argument);
    scene.visibility = &vis;
    set.objects.pop_back();
    EXPECT_THROW(RenderReference(scene, o, set), std::invalid_argument);
}

TEST(Reference, NonFiniteLightIsCountedAndZeroed) {
    SlabScene s(4);
    s.lights[0].intensity = RGB(NAN, 1.f, 1.f);
    s.scene.lights = s.lights;
    CommonOptions o;
    o.sampleRadius = 0.5f;
    Result r = RenderReference(s.scene, o);
    EXPECT_EQ(r.stats.counts.nonfinite, 4);
    for (const RGB &L : r.radiance) EXPECT_EQ(L, RGB());
}

}  // namespace
}  // namespace dms

// Tests of the Poisson-disk surface samples (dms/sampling/surface_samples.h).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include <tbb/task_arena.h>

#include <dms/multiple_scattering.h>
#include <dms/sampling/surface_samples.h>

#include "sample_checks.h"
#include "samples_test_meshes.h"

namespace dms {
namespace {

using test::MakeIcosphere;
using test::NearestSampleDistances;
using test::PoissonDiskCheck;
using test::MakeSquare;
using test::OwnedMesh;
using test::VerifyPoissonDisk;

std::vector<SurfaceSample> SampleIn(int threads, const OwnedMesh &m, float r, uint64_t seed) {
    SurfaceSamplerOptions o;
    o.seed = seed;
    tbb::task_arena arena(threads);
    std::vector<SurfaceSample> s;
    arena.execute([&] { s = SampleMeshPoissonDisk(m.View(), r, 0, o); });
    return s;
}

SurfaceSampleSet AsSet(std::vector<SurfaceSample> s) {
    SurfaceSampleSet set;
    set.objects.resize(1);
    set.objects[0].count = uint32_t(s.size());
    set.samples = std::move(s);
    return set;
}

/// Uniform random points on a mesh (area-weighted triangle choice), independent of the sampler.
std::vector<Vec3f> RandomSurfacePoints(const OwnedMesh &m, int n, uint32_t seed) {
    std::vector<double> cdf;
    double acc = 0;
    for (size_t t = 0; t < m.NumTriangles(); ++t) {
        Vec3f p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
              p2 = m.positions[m.indices[3 * t + 2]];
        acc += Length(Cross(p1 - p0, p2 - p0));
        cdf.push_back(acc);
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3f> pts;
    for (int i = 0; i < n; ++i) {
        size_t t = std::lower_bound(cdf.begin(), cdf.end(), u(rng) * acc) - cdf.begin();
        t = std::min(t, m.NumTriangles() - 1);
        double a = u(rng), b = u(rng);
        if (a + b > 1) { a = 1 - a; b = 1 - b; }
        Vec3f p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
              p2 = m.positions[m.indices[3 * t + 2]];
        pts.push_back(p0 + (p1 - p0) * float(a) + (p2 - p0) * float(b));
    }
    return pts;
}

TEST(SurfaceSamples, AreasSumToMeshArea) {
    for (int subdiv : {1, 4, 6}) {  // 20 big triangles ... 81920 triangles smaller than r
        OwnedMesh m = MakeIcosphere(subdiv);
        double meshArea = test::OwnedMeshArea(m);
        std::vector<SurfaceSample> s = SampleIn(2, m, 0.03f, 1);
        ASSERT_GT(s.size(), 1000u);
        double sum = 0;
        for (const SurfaceSample &x : s) {
            sum += x.area;
            EXPECT_GT(x.area, 0.f);
        }
        EXPECT_NEAR(sum, meshArea, 1e-5 * meshArea) << "subdivisions " << subdiv;
        EXPECT_NEAR(MeshArea(m.View()), meshArea, 1e-6 * meshArea);
    }
}

TEST(SurfaceSamples, AreasFollowLocalDensityNotPiR2) {
    // Mean area per sample is ~~1.8 r^2 for this sampler (1.44 for a jammed set) (pbrt-v2's pi (r/2)^2 = 0.785 r^2).
    OwnedMesh m = MakeSquare(1.f, 8);
    const float r = 0.01f;
    std::vector<SurfaceSample> s = SampleIn(2, m, r, 3);
    double perSample = 4.0 / double(s.size()) / (double(r) * r);
    EXPECT_GT(perSample, 1.3);
    EXPECT_LT(perSample, 2.0);
    EXPECT_NEAR(perSample, kAreaPerSampleFactor, 0.1);
    // Individual Voronoi areas scatter around the mean, never wildly.
    for (const SurfaceSample &x : s) {
        EXPECT_GT(x.area, 0.2 * r * r);
        EXPECT_LT(x.area, 6.0 * r * r);
    }
}

TEST(SurfaceSamples, PoissonDiskMinimumDistance) {
    OwnedMesh m = MakeIcosphere(4);
    const float r = 0.02f;
    SurfaceSampleSet set = AsSet(SampleIn(2, m, r, 7));
    PoissonDiskCheck c = VerifyPoissonDisk(set, r * (1 - 1e-4f));
    EXPECT_EQ(c.violations, 0);
    EXPECT_GE(c.minDistance, r * (1 - 1e-5));
    EXPECT_LT(c.minDistance, 1.05 * r);  // and the set is dense: some pairs are close to r
    // A stricter radius must find violations (the check itself works).
    EXPECT_GT(VerifyPoissonDisk(set, 1.5f * r).violations, 100);
}

TEST(SurfaceSamples, CoverageNoHoleLargerThan2r) {
    OwnedMesh m = MakeIcosphere(4);
    const float r = 0.02f;
    SurfaceSampleSet set = AsSet(SampleIn(2, m, r, 11));
    std::vector<Vec3f> q = RandomSurfacePoints(m, 200000, 5);
    std::vector<float> d = NearestSampleDistances(set, 0, q);
    float worst = *std::max_element(d.begin(), d.end());
    EXPECT_LE(worst, 2 * r);
    // Typical distance well below r.
    double mean = 0;
    for (float x : d) mean += x;
    EXPECT_LT(mean / d.size(), 0.7 * r);
}

TEST(SurfaceSamples, NormalsPositionsObject) {
    const Vec3f c{1, 2, 3};
    for (bool withNormals : {true, false}) {
        OwnedMesh m = MakeIcosphere(3, 0.5f, c, withNormals);
        SurfaceSamplerOptions o;
        std::vector<SurfaceSample> s = SampleMeshPoissonDisk(m.View(), 0.02f, 42, o);
        ASSERT_FALSE(s.empty());
        for (const SurfaceSample &x : s) {
            EXPECT_NEAR(Length(x.n), 1.f, 1e-5f);
            Vec3f radial = Normalize(x.p - c);
            EXPECT_GT(Dot(x.n, radial), withNormals ? 0.999f : 0.98f);
            EXPECT_NEAR(Length(x.p - c), 0.5f, 0.01f);  // on the (flat-faceted) surface
            EXPECT_EQ(x.object, 42u);
        }
    }
}

TEST(SurfaceSamples, DeterministicForSeedAndThreadCount) {
    OwnedMesh m = MakeIcosphere(5);
    std::vector<SurfaceSample> a = SampleIn(1, m, 0.01f, 99);
    std::vector<SurfaceSample> b = SampleIn(2, m, 0.01f, 99);
    std::vector<SurfaceSample> c = SampleIn(2, m, 0.01f, 99);
    std::vector<SurfaceSample> d = SampleIn(2, m, 0.01f, 100);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 50000u);
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(SurfaceSample)));
    ASSERT_EQ(b.size(), c.size());
    EXPECT_EQ(0, std::memcmp(b.data(), c.data(), b.size() * sizeof(SurfaceSample)));
    EXPECT_TRUE(d.size() != a.size() ||
                std::memcmp(a.data(), d.data(), a.size() * sizeof(SurfaceSample)) != 0);
}

TEST(SurfaceSamples, InvalidInputThrows) {
    OwnedMesh m = MakeIcosphere(1);
    SurfaceSamplerOptions o;
    EXPECT_THROW(SampleMeshPoissonDisk(m.View(), 0.f, 0, o), std::invalid_argument);
    EXPECT_THROW(SampleMeshPoissonDisk(m.View(), NAN, 0, o), std::invalid_argument);
    EXPECT_THROW(SampleMeshPoissonDisk(m.View(), 1e-7f, 0, o), std::invalid_argument);  // grid too fine
    OwnedMesh bad = m;
    bad.indices.back() = 100000;
    EXPECT_THROW(SampleMeshPoissonDisk(bad.View(), 0.1f, 0, o), std::invalid_argument);
    o.candidatesPerDisk = 0;
    EXPECT_THROW(SampleMeshPoissonDisk(m.View(), 0.1f, 0, o), std::invalid_argument);
}

TEST(SurfaceSamples, TinyObjectGetsOneSampleWithAllItsArea) {
    OwnedMesh m = MakeSquare(1e-3f);
    SurfaceSamplerOptions o;
    std::vector<SurfaceSample> s = SampleMeshPoissonDisk(m.View(), 1.f, 0, o);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_NEAR(s[0].area, 4e-6f, 1e-11f);
}

// ---- scene level: radius resolution, culling, limits -------------------------------------------

struct TwoSphereScene {
    OwnedMesh a = MakeIcosphere(4, 1.f, {0, 0, 0});
    OwnedMesh b = MakeIcosphere(4, 1.f, {10, 0, 0});
    std::vector<TranslucentObject> objects;
    std::vector<DiffusionProfile> media;
    ViewFrustum frustum;
    SceneInput scene;
    TwoSphereScene() {
        objects = {{a.View(), 0}, {b.View(), 0}};
        MediumCoefficients mc{RGB(0.01f), RGB(10.f, 20.f, 40.f), 1.3f};  // min mfp = 1/40.01
        media.push_back(DiffusionProfile::Create(ProfileModel::BetterDipole, mc));
        // Frustum: the half-space x <= 5 (other planes never cull).
        for (Plane &p : frustum.planes) p = {{0, 0, 0}, 1};
        frustum.planes[0] = {{-1, 0, 0}, 5};
        scene.objects = objects;
        scene.media = media;
    }
};

TEST(SurfaceSamples, SceneRadiusFromMeanFreePath) {
    TwoSphereScene s;
    CommonOptions o;
    o.radiusPerMfp = 2.f;
    Stats stats;
    SurfaceSampleSet set = GenerateSurfaceSamples(s.scene, o, &stats);
    ASSERT_EQ(set.objects.size(), 2u);
    float mfp = s.media[0].MeanFreePath().b;
    EXPECT_NEAR(set.objects[0].radius, 2.f * mfp, 1e-6f);
    EXPECT_EQ(stats.counts.culledObjects, 0);
    EXPECT_EQ(stats.counts.surfaceSamples, int64_t(set.size()));
    EXPECT_EQ(set.objects[1].first, set.objects[0].count);
    for (uint32_t k = 0; k < 2; ++k)
        for (const SurfaceSample &x : set.ObjectSamples(k)) EXPECT_EQ(x.object, k);
    // Predicted count (kAreaPerSampleFactor) within 10%.
    double predicted = set.objects[0].surfaceArea / (kAreaPerSampleFactor * set.objects[0].radius * set.objects[0].radius);
    EXPECT_NEAR(double(set.objects[0].count), predicted, 0.1 * predicted);
}

TEST(SurfaceSamples, SceneTargetCountAndExplicitRadius) {
    TwoSphereScene s;
    CommonOptions o;
    o.surfaceSamplesPerObject = 20000;
    SurfaceSampleSet set = GenerateSurfaceSamples(s.scene, o);
    for (const ObjectSampleRange &r : set.objects) EXPECT_NEAR(double(r.count), 20000.0, 2000.0);
    o.surfaceSamplesPerObject = 0;
    o.sampleRadius = 0.05f;
    set = GenerateSurfaceSamples(s.scene, o);
    EXPECT_EQ(set.objects[1].radius, 0.05f);
}

TEST(SurfaceSamples, FrustumCulling) {
    TwoSphereScene s;
    s.scene.frustum = &s.frustum;
    CommonOptions o;
    o.sampleRadius = 0.05f;
    Stats stats;
    SurfaceSampleSet set = GenerateSurfaceSamples(s.scene, o, &stats);
    EXPECT_EQ(stats.counts.culledObjects, 1);
    EXPECT_FALSE(set.objects[0].culled);
    EXPECT_TRUE(set.objects[1].culled);
    EXPECT_GT(set.objects[0].count, 0u);
    EXPECT_EQ(set.objects[1].count, 0u);
    EXPECT_GT(set.objects[1].surfaceArea, 12.0);  // still reported
    for (const SurfaceSample &x : set.samples) EXPECT_EQ(x.object, 0u);
}

TEST(SurfaceSamples, RefusesTooManySamples) {
    TwoSphereScene s;
    CommonOptions o;
    o.sampleRadius = 1e-4f;  // ~1e9 samples per sphere
    try {
        GenerateSurfaceSamples(s.scene, o);
        FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument &e) {
        std::string msg = e.what();
        EXPECT_NE(msg.find("maxSurfaceSamples"), std::string::npos) << msg;
        EXPECT_NE(msg.find("MiB"), std::string::npos) << msg;
    }
    o.sampleRadius = -1;
    EXPECT_THROW(GenerateSurfaceSamples(s.scene, o), std::invalid_argument);
}

TEST(SurfaceSamples, WritesPly) {
    SurfaceSampleSet set = AsSet(SampleIn(1, MakeIcosphere(2), 0.1f, 1));
    std::string path = std::string(DMS_BINARY_DIR) + "/test_surface_samples.ply";
    EXPECT_TRUE(WriteSurfaceSamplesPly(set, path));
    EXPECT_FALSE(WriteSurfaceSamplesPly(set, "/nonexistent-dir/x.ply"));
}

}  // namespace
}  // namespace dms

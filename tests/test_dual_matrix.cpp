// Dual-Matrix Sampling (issue 6): exactness with every approximation off, the error trend as
// epsilon and delta fall, determinism across thread counts, selective reconstruction savings,
// stats, and the pass-1 building blocks.
#include <dms/dual_matrix.h>
#include <dms/methods/gather_kernel.h>
#include <dms/lights/light_clusters.h>
#include <dms/methods/ls_pass.h>
#include <dms/reference.h>
#include <dms/methods/sc_pass.h>
#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <dms/lights/irradiance.h>

#include "dms_test_scene.h"

using namespace dms;
using namespace dms_test;

namespace {

CommonOptions Common(int64_t samplesPerObject = 2500, int threads = 2) {
    CommonOptions c;
    c.surfaceSamplesPerObject = samplesPerObject;
    c.nthreads = threads;
    c.seed = 5;
    return c;
}

TestScene DefaultScene(bool occluder = true) {
    return MakeSphereScene(3, 0.08f, 150, 50, 0.3f, 1000, Normalize(Vec3f(0.3f, 0, 1)), 0.2f,
                           occluder);
}

// The default scene, its samples and the brute-force image, computed once.
struct Fixture {
    TestScene ts;
    SceneInput scene;
    SurfaceSampleSet set;
    std::vector<RGB> ref;
    double mean = 0;
};
const Fixture &Default() {
    static const Fixture *f = [] {
        auto *x = new Fixture;
        x->ts = DefaultScene();
        x->scene = x->ts.Input();
        x->set = GenerateSurfaceSamples(x->scene, Common());
        x->ref = BruteForce(x->scene, Common(), x->set);
        x->mean = Mean(x->ref);
        return x;
    }();
    return *f;
}

DualMatrixOptions ExactOptions() {
    DualMatrixOptions o;
    o.epsilon = 0;
    o.delta = 0;
    o.exactLights = true;
    o.surfaceClusters = 256;
    o.cameraClusters = 256;
    return o;
}

}  // namespace

TEST(DualMatrix, AllApproximationsOffEqualsBruteForce) {
    const Fixture &f = Default();
    const SceneInput &scene = f.scene;
    CommonOptions common = Common();
    const SurfaceSampleSet &set = f.set;
    ASSERT_GT(set.size(), 2000u);
    const std::vector<RGB> &ref = f.ref;
    ASSERT_GT(Mean(ref), 0);
    Result r = RenderDualMatrix(scene, common, ExactOptions(), set);
    ASSERT_EQ(r.radiance.size(), ref.size());
    EXPECT_LT(MaxRelDiff(r.radiance, ref), 1e-4);
    EXPECT_LT(Rmse(r.radiance, ref) / Mean(ref), 1e-5);
    EXPECT_EQ(r.stats.counts.irradianceFull, int64_t(set.size()));
    EXPECT_EQ(r.stats.counts.nonfinite, 0);
    // And the library's reference method on the same samples.
    Result rr = RenderReference(scene, common, set);
    EXPECT_LT(MaxRelDiff(r.radiance, rr.radiance), 1e-4);
    EXPECT_LT(Rmse(r.radiance, rr.radiance) / Mean(rr.radiance), 1e-5);
    EXPECT_LT(MaxRelDiff(rr.radiance, ref), 1e-4);
}

TEST(DualMatrix, ErrorFallsAsEpsilonAndDeltaFall) {
    const Fixture &f = Default();
    const SceneInput &scene = f.scene;
    CommonOptions common = Common();
    const SurfaceSampleSet &set = f.set;
    const std::vector<RGB> &ref = f.ref;
    const double mean = f.mean;
    DualMatrixOptions o = ExactOptions();
    std::vector<double> errs;
    std::vector<int64_t> nodes, full;
    for (float t : {1.f, 0.3f, 0.1f, 0.01f}) {
        o.epsilon = t;
        o.delta = t;
        Result r = RenderDualMatrix(scene, common, o, set);
        errs.push_back(Rmse(r.radiance, ref) / mean);
        nodes.push_back(r.stats.counts.gatherNodes);
        full.push_back(r.stats.counts.irradianceFull);
    }
    for (size_t i = 1; i < errs.size(); ++i) {
        EXPECT_LE(errs[i], errs[i - 1] * 1.05 + 1e-7) << "step " << i;
        EXPECT_GE(nodes[i], nodes[i - 1]);
        EXPECT_GE(full[i], full[i - 1]);
    }
    EXPECT_LT(errs.back(), 0.5 * errs.front());
    EXPECT_LT(errs.back(), 0.01);
    EXPECT_GT(errs.front(), 0);  // the loosest setting does approximate something
}

TEST(DualMatrix, DeltaAloneAndEpsilonAloneConverge) {
    const Fixture &f = Default();
    const SceneInput &scene = f.scene;
    CommonOptions common = Common();
    const SurfaceSampleSet &set = f.set;
    const std::vector<RGB> &ref = f.ref;
    const double mean = f.mean;
    DualMatrixOptions o = ExactOptions();
    double prev = 1e30;
    for (float d : {0.5f, 0.05f, 0.005f}) {
        o.delta = d;
        double e = Rmse(RenderDualMatrix(scene, common, o, set).radiance, ref) / mean;
        EXPECT_LT(e, prev);
        prev = e;
    }
    o.delta = 0;
    prev = 1e30;
    for (float eps : {1.f, 0.1f, 0.f}) {
        o.epsilon = eps;
        double e = Rmse(RenderDualMatrix(scene, common, o, set).radiance, ref) / mean;
        EXPECT_LE(e, prev);
        prev = e;
    }
    EXPECT_LT(prev, 1e-5);
}

TEST(DualMatrix, AbsoluteThresholds) {
    const Fixture &f = Default();
    const SceneInput &scene = f.scene;
    CommonOptions common = Common();
    const SurfaceSampleSet &set = f.set;
    const std::vector<RGB> &ref = f.ref;
    const double mean = f.mean;
    DualMatrixOptions o = ExactOptions();
    o.relativeThresholds = false;
    double prev = 1e30;
    for (double frac : {0.1, 0.01, 0.0}) {
        o.epsilon = float(frac * mean);
        o.delta = float(frac * mean);
        double e = Rmse(RenderDualMatrix(scene, common, o, set).radiance, ref) / mean;
        EXPECT_LE(e, prev);
        prev = e;
    }
    EXPECT_LT(prev, 1e-5);
}

TEST(DualMatrix, DefaultsAreAccurateAndDeterministicAcrossThreads) {
    const Fixture &f = Default();
    const SceneInput &scene = f.scene;
    CommonOptions c1 = Common(2500, 1), c2 = Common(2500, 2);
    const SurfaceSampleSet &set = f.set;
    DualMatrixOptions o;  // LightSlice, relative thresholds, selective
    o.surfaceClusters = 256;
    o.cameraClusters = 256;
    o.lightClusters = 60;
    Result a = RenderDualMatrix(scene, c1, o, set);
    Result b = RenderDualMatrix(scene, c2, o, set);
    ASSERT_EQ(a.radiance.size(), b.radiance.size());
    for (size_t i = 0; i < a.radiance.size(); ++i) ASSERT_EQ(a.radiance[i], b.radiance[i]) << i;
    EXPECT_EQ(a.stats.counts.irradianceFull, b.stats.counts.irradianceFull);
    EXPECT_EQ(a.stats.counts.gatherNodes, b.stats.counts.gatherNodes);
    EXPECT_EQ(a.stats.counts.shadowRays, b.stats.counts.shadowRays);
    EXPECT_LT(Rmse(a.radiance, f.ref) / f.mean, 0.05);
    // The samples handed over (reordered in place, no private copy): the same result.
    SurfaceSampleSet own = set;
    Result m = RenderDualMatrix(scene, c2, o, std::move(own));
    ASSERT_EQ(m.radiance.size(), a.radiance.size());
    for (size_t i = 0; i < a.radiance.size(); ++i) ASSERT_EQ(a.radiance[i], m.radiance[i]) << i;
    // Also the whole pipeline including sample generation.
    Result g1 = RenderDualMatrix(scene, c1, o), g2 = RenderDualMatrix(scene, c2, o);
    for (size_t i = 0; i < g1.radiance.size(); ++i) ASSERT_EQ(g1.radiance[i], g2.radiance[i]) << i;
}

// The surface-cluster count is max(surfaceClusters, ceil(N / surfaceClusterSamples)): a size
// rule that gives the floor's count changes nothing, a finer one changes the clusters.
TEST(DualMatrix, SurfaceClusterCountFollowsTheSampleCount) {
    const Fixture &f = Default();
    const uint32_t n = uint32_t(f.set.size());
    CommonOptions c = Common(2500, 2);
    DualMatrixOptions o;
    o.surfaceClusters = 64;
    o.cameraClusters = 256;
    o.lightClusters = 60;
    o.surfaceClusterSamples = int(n);  // S = 64 (the floor)
    Result a = RenderDualMatrix(f.scene, c, o, f.set);
    o.surfaceClusterSamples = int((n + 63) / 64);  // ceil(N / that) <= 64: S = 64 again
    Result b = RenderDualMatrix(f.scene, c, o, f.set);
    o.surfaceClusterSamples = int(std::max(1u, n / 1024));  // S ~ 1024
    Result d = RenderDualMatrix(f.scene, c, o, f.set);
    ASSERT_EQ(a.radiance.size(), b.radiance.size());
    for (size_t i = 0; i < a.radiance.size(); ++i) ASSERT_EQ(a.radiance[i], b.radiance[i]) << i;
    size_t differ = 0;
    for (size_t i = 0; i < a.radiance.size(); ++i) differ += !(a.radiance[i] == d.radiance[i]);
    EXPECT_GT(differ, a.radiance.size() / 10);
    EXPECT_LT(Rmse(d.radiance, f.ref) / f.mean, 0.05);
    o.surfaceClusterSamples = 0;
    EXPECT_THROW(RenderDualMatrix(f.scene, c, o, f.set), std::invalid_argument);
}

TEST(DualMatrix, SelectiveSkipsTheDarkUnseenHalf) {
    // Lights only from a narrow cone around +z, camera samples only where n.z >= 0.5: the
    // lower half is dark and far from every camera sample.
    TestScene ts = MakeSphereScene(3, 0.05f, 150, 0, 0.85f, 1500, Vec3f(0, 0, 1), 0.5f, false);
    SceneInput scene = ts.Input();
    CommonOptions common = Common(4000);
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, common);
    DualMatrixOptions o;
    o.exactLights = true;
    o.surfaceClusters = 512;
    o.cameraClusters = 512;
    Result sel = RenderDualMatrix(scene, common, o, set);
    o.selective = false;
    Result all = RenderDualMatrix(scene, common, o, set);
    EXPECT_EQ(all.stats.counts.irradianceFull, int64_t(set.size()));
    std::printf("selective: %lld of %zu samples accurate (%.1f%%)\n",
                (long long)sel.stats.counts.irradianceFull, set.size(),
                100.0 * double(sel.stats.counts.irradianceFull) / double(set.size()));
    EXPECT_LT(sel.stats.counts.irradianceFull, int64_t(0.6 * double(set.size())));
    EXPECT_GT(sel.stats.counts.irradianceFull, 0);
    EXPECT_LT(sel.stats.counts.shadowRays, all.stats.counts.shadowRays);
    std::vector<RGB> ref = BruteForce(scene, common, set);
    EXPECT_LT(Rmse(sel.radiance, ref) / Mean(ref), 0.01);
    EXPECT_LT(Rmse(all.radiance, ref) / Mean(ref), 0.01);
}

TEST(DualMatrix, ObjectsWithoutCameraSamplesCostNothing) {
    TestScene ts = DefaultScene(false);
    // A second sphere far away, same medium, no camera samples on it.
    Mesh m2 = Icosphere(3, 1.f, Vec3f(5, 0, 0));
    TranslucentObject o2;
    o2.mesh.positions = m2.positions;
    o2.mesh.indices = m2.indices;
    ts.objects.push_back(o2);
    SceneInput scene = ts.Input();
    CommonOptions common = Common();
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, common);
    ASSERT_EQ(set.objects.size(), 2u);
    ASSERT_GT(set.objects[1].count, 0u);
    DualMatrixOptions o = ExactOptions();
    Result r = RenderDualMatrix(scene, common, o, set);
    EXPECT_EQ(r.stats.counts.irradianceFull, int64_t(set.objects[0].count));
    EXPECT_EQ(r.stats.counts.skippedObjects, 1);
    std::vector<RGB> ref = BruteForce(scene, common, set);
    EXPECT_LT(MaxRelDiff(r.radiance, ref), 1e-4);
}

TEST(DualMatrix, StatsAreFilled) {
    const SceneInput &scene = Default().scene;
    CommonOptions common = Common();
    DualMatrixOptions o;
    o.surfaceClusters = 256;
    o.cameraClusters = 256;
    o.lightClusters = 60;
    Result r = RenderDualMatrix(scene, common, o);
    const Stats &s = r.stats;
    EXPECT_GT(s.seconds.surfaceSamples, 0);
    EXPECT_GT(s.seconds.lsSampling, 0);
    EXPECT_GT(s.seconds.scSampling, 0);
    EXPECT_GT(s.seconds.irradiance, 0);
    EXPECT_GT(s.seconds.rendering, 0);
    EXPECT_GT(s.counts.surfaceSamples, 2000);
    EXPECT_LT(s.counts.surfaceSamples, 3000);
    EXPECT_EQ(s.counts.cameraSamples, int64_t(scene.cameraSamples.size()));
    EXPECT_GT(s.counts.irradianceFull, 0);
    EXPECT_LE(s.counts.irradianceFull, s.counts.surfaceSamples);
    EXPECT_GT(s.counts.shadowRays, 0);
    EXPECT_GT(s.counts.gatherNodes, int64_t(scene.cameraSamples.size()));
    EXPECT_EQ(s.counts.nonfinite, 0);
    EXPECT_EQ(s.counts.culledObjects, 0);
}

TEST(DualMatrix, OptionsAndInputValidation) {
    std::string why;
    EXPECT_TRUE(DualMatrixOptions{}.IsValid(&why));
    auto bad = [](auto f) {
        DualMatrixOptions o;
        f(o);
        std::string w;
        return !o.IsValid(&w) && !w.empty();
    };
    EXPECT_TRUE(bad([](DualMatrixOptions &o) { o.surfaceClusters = 0; }));
    EXPECT_TRUE(bad([](DualMatrixOptions &o) { o.cameraClusters = -1; }));
    EXPECT_TRUE(bad([](DualMatrixOptions &o) { o.sparseSamples = 0; }));
    EXPECT_TRUE(bad([](DualMatrixOptions &o) { o.knn = 0; }));
    EXPECT_TRUE(bad([](DualMatrixOptions &o) { o.lightClusters = 0; }));
    EXPECT_TRUE(bad([](DualMatrixOptions &o) { o.epsilon = -1; }));
    EXPECT_TRUE(bad([](DualMatrixOptions &o) { o.delta = NAN; }));
    TestScene ts = DefaultScene();
    SceneInput scene = ts.Input();
    CommonOptions common = Common(500);
    DualMatrixOptions o;
    o.knn = 0;
    EXPECT_THROW(RenderDualMatrix(scene, common, o), std::invalid_argument);
    SceneInput noVis = scene;
    noVis.visibility = nullptr;
    EXPECT_THROW(RenderDualMatrix(noVis, common, DualMatrixOptions{}), std::invalid_argument);
    ts.cameraSamples[0].object = 7;
    SceneInput badCam = ts.Input();
    EXPECT_THROW(RenderDualMatrix(badCam, common, DualMatrixOptions{}), std::invalid_argument);
}

TEST(DualMatrix, EmptyInputs) {
    TestScene ts = DefaultScene();
    ts.lights.clear();
    SceneInput scene = ts.Input();
    Result r = RenderDualMatrix(scene, Common(500), DualMatrixOptions{});
    ASSERT_EQ(r.radiance.size(), scene.cameraSamples.size());
    for (const RGB &c : r.radiance) EXPECT_TRUE(IsBlack(c));
    ts = DefaultScene();
    ts.cameraSamples.clear();
    scene = ts.Input();
    r = RenderDualMatrix(scene, Common(500), DualMatrixOptions{});
    EXPECT_TRUE(r.radiance.empty());
    EXPECT_EQ(r.stats.counts.irradianceFull, 0);
}

// ---- pass-1 building blocks ----

TEST(LsPass, MaxBssrdfUsesNearestBoxesAndObjects) {
    TestScene ts = DefaultScene(false);
    ts.objects.push_back(ts.objects[0]);  // object 1: same mesh, no camera samples
    SceneInput scene = ts.Input();
    std::vector<CameraSample> cams = {CameraSample{Vec3f(0, 0, 1), Vec3f(0, 0, 1), Vec3f(0, 0, 1), 0}};
    CameraClusters cc = BuildCameraClusters(cams);
    std::vector<Slice> range = {{0, 1}, {1, 2}, {2, 3}};
    const Bounds3f top(Vec3f(-0.1f, -0.1f, 0.9f), Vec3f(0.1f, 0.1f, 1.1f));
    std::vector<Bounds3f> boxes = {top, Bounds3f(Vec3f(0, 0, -1.f), Vec3f(0.1f, 0.1f, -0.9f)), top};
    std::vector<uint32_t> obj = {0, 0, 1};
    std::vector<float> area = {1, 1, 1};
    SurfaceClusterView v{range, boxes, obj, area};
    std::vector<RGB> mb = MaxBssrdf(v, cc, scene, 10);
    // MaxBssrdf sees the scene's media as given (planar here): R_d's bound.
    const DiffusionProfile &p = ts.media[0];
    EXPECT_EQ(mb[0], p.KernelUpperBound(0));
    EXPECT_EQ(mb[1], p.KernelUpperBound(1.9f));
    EXPECT_TRUE(IsBlack(mb[2]));  // no camera samples on object 1
    EXPECT_THROW(MaxBssrdf(v, cc, scene, 0), std::invalid_argument);
}

TEST(LsPass, MaxBssrdfBoundsEveryMediumOfItsCameraClusters) {
    // Spatially varying media (CameraSample::medium): every other camera sample has a second
    // medium of a longer mean free path (so a larger bound at a distance). The maximal BSSRDF
    // vector must bound the kernel of every member of the clusters, whatever its medium.
    TestScene ts = DefaultScene(false);
    ts.media.push_back(TestMedium(0.3f));
    for (size_t i = 0; i < ts.cameraSamples.size(); i += 2) ts.cameraSamples[i].medium = 1;
    SceneInput scene = ts.Input();
    CameraClusterOptions cco;
    cco.count = 16;
    CameraClusters cc = BuildCameraClusters(scene.cameraSamples, cco);
    std::vector<Slice> range;
    std::vector<Bounds3f> boxes;
    std::vector<uint32_t> obj;
    std::vector<float> area;
    for (int k = 0; k < 6; ++k) {
        const float z = -1.f + 0.4f * float(k);
        range.push_back({uint32_t(k), uint32_t(k + 1)});
        boxes.push_back(Bounds3f(Vec3f(-0.05f, -0.05f, z), Vec3f(0.05f, 0.05f, z + 0.1f)));
        obj.push_back(0);
        area.push_back(1);
    }
    SurfaceClusterView v{range, boxes, obj, area};
    const std::vector<RGB> mb = MaxBssrdf(v, cc, scene, int(cc.clusters.size()));
    int larger = 0;
    for (size_t c = 0; c < boxes.size(); ++c) {
        RGB expected, objectOnly;
        for (const CameraCluster &k : cc.clusters) {
            const float d = std::sqrt(DistanceSquared(boxes[c], k.bounds));
            objectOnly = Max(objectOnly, ts.media[0].KernelUpperBound(d));
            for (uint32_t i = k.begin; i < k.end; ++i)
                expected = Max(expected, CameraProfile(scene, scene.cameraSamples[cc.order[i]]).KernelUpperBound(d));
        }
        EXPECT_EQ(mb[c], expected) << c;
        larger += MaxComponent(mb[c]) > MaxComponent(objectOnly);
    }
    EXPECT_GT(larger, 0);  // the second medium matters
    // A camera medium with another eta than its object's is refused (the entry Fresnel factor).
    MediumCoefficients other;
    other.sigma_a = RGB(0.1f);
    other.sigma_s_prime = RGB(10.f);
    other.eta = 1.5f;
    ts.media.push_back(DiffusionProfile::Create(ProfileModel::BetterDipole, other));
    ts.cameraSamples[1].medium = 2;
    EXPECT_THROW(RenderDualMatrix(ts.Input(), Common(500), DualMatrixOptions{}), std::invalid_argument);
    ts.cameraSamples[1].medium = 7;  // unknown
    EXPECT_THROW(RenderDualMatrix(ts.Input(), Common(500), DualMatrixOptions{}), std::invalid_argument);
}

TEST(LsPass, SparseSamplingPicksDistinctMembersAndMaxMean) {
    TestScene ts = DefaultScene();
    SceneInput scene = ts.Input();
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, Common(2000));
    SampleHierarchy h = SampleHierarchy::Build(&set);
    std::vector<Vec3f> p, n;
    for (auto &s : set.samples) {
        p.push_back(s.p);
        n.push_back(s.n);
    }
    ReceiverSet rs;
    rs.p = p;
    rs.n = n;
    std::vector<Slice> range;
    std::vector<Bounds3f> b;
    std::vector<uint32_t> obj;
    std::vector<float> area;
    for (uint32_t node : h.SurfaceClusters(64)) {
        range.push_back({h.Node(node).first, h.Node(node).first + h.Node(node).count});
        b.push_back(h.Node(node).bounds);
        obj.push_back(0);
        area.push_back(h.Node(node).area);
    }
    SurfaceClusterView v{range, b, obj, area};
    ExactIrradianceEstimator est;
    est.Prepare(rs, range, scene.lights, *scene.visibility);
    SparseLsResult r = SparseLsSampling(est, rs, v, {}, 8, 3);
    SparseLsResult r2 = SparseLsSampling(est, rs, v, {}, 8, 3);
    EXPECT_EQ(r.samples, r2.samples);
    for (size_t c = 0; c < v.size(); ++c) {
        uint32_t k = r.offsets[c + 1] - r.offsets[c];
        EXPECT_EQ(k, std::min<uint32_t>(8, range[c].size()));
        RGB mx, sum;
        for (uint32_t i = r.offsets[c]; i < r.offsets[c + 1]; ++i) {
            EXPECT_GE(r.samples[i], range[c].begin);
            EXPECT_LT(r.samples[i], range[c].end);
            if (i > r.offsets[c]) {
                EXPECT_LT(r.samples[i - 1], r.samples[i]);
            }
            RGB e = est.EstimateIrradiance(p[r.samples[i]], n[r.samples[i]], 1.f, uint32_t(c));
            EXPECT_EQ(e, r.values[i]);
            mx = Max(mx, e);
            sum += e;
        }
        EXPECT_EQ(mx, r.maxIrradiance[c]);
        EXPECT_NEAR(r.meanIrradiance[c].g, sum.g / float(k), 1e-5f * (1 + sum.g));
    }
}

// ---- pass 2 on its own: every accepted node errs by at most its Eq. 4 bound ----

TEST(ScPass, Eq4ErrorWithinAcceptedBoundsAndCriteriaAgreeAtZero) {
    const Fixture &f = Default();
    SurfaceSampleSet set = f.set;
    SampleHierarchy h = SampleHierarchy::Build(&set);
    // Irradiance: a smooth, strongly varying field (no lights needed for this test).
    std::vector<RGB> E(set.size());
    for (size_t j = 0; j < set.size(); ++j) {
        float z = set.samples[j].p.z;
        E[j] = RGB(1 + z, 2 * (1 + z) * (1 + z), 0.5f) * 3.f;
    }
    h.Refit(set.samples, E);
    // Both kernel geometries: on this sphere the oriented kernel's bound (over every normal) must
    // hold the same guarantee.
    for (KernelGeometry geo : {KernelGeometry::Planar, KernelGeometry::Oriented}) {
    SCOPED_TRACE(geo == KernelGeometry::Planar ? "planar" : "oriented");
    const DiffusionProfile prof = f.ts.media[0].WithGeometry(geo);
    GatherSettings exact{GatherCriterion::Eq4, 0.f, false};
    GatherSettings msa0{GatherCriterion::MaxSolidAngle, 0.f, false};
    for (size_t i = 0; i < f.scene.cameraSamples.size(); i += 50) {
        Vec3f x = f.scene.cameraSamples[i].p, nx = f.scene.cameraSamples[i].n;
        // Brute force in double.
        double bf[3] = {0, 0, 0};
        for (size_t j = 0; j < set.size(); ++j) {
            RGB rd = prof.Kernel(x - set.samples[j].p, set.samples[j].n, nx);
            for (int c = 0; c < 3; ++c) bf[c] += double(rd[c]) * E[j][c] * set.samples[j].area;
        }
        RGB m0 = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, exact);
        RGB m1 = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, msa0);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(m0[c], bf[c], 1e-5 * bf[c]);
            EXPECT_NEAR(m1[c], bf[c], 1e-5 * bf[c]);
        }
        // Oriented: also with the normal-cone bound (GatherSettings::normalCones), which must
        // keep the guarantee while visiting at most as many nodes.
        for (bool cones : {false, true}) {
        if (cones && geo == KernelGeometry::Planar) continue;
        SCOPED_TRACE(cones ? "normal cones" : "distance bound");
        for (float rel : {0.1f, 0.01f}) {
            const float delta = rel * float(bf[1]);  // absolute, in the units of Mo
            int64_t visited = 0, plain = 0;
            GatherSettings ga{GatherCriterion::Eq4, delta, false};
            ga.normalCones = cones;
            RGB m = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, ga, &visited);
            ASSERT_GT(visited, 0);
            // At most `visited` nodes were accepted, each erring by at most delta (max channel).
            for (int c = 0; c < 3; ++c)
                EXPECT_LE(std::abs(m[c] - bf[c]), double(visited) * delta * 1.0001 + 1e-6 * bf[c]);
            ga.normalCones = false;
            GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, ga, &plain);
            EXPECT_LE(visited, plain);
            // Relative mode: same argument with delta * (running estimate) <= delta * final
            // estimate up to the estimate's own error; check the looser relative form.
            int64_t v2 = 0;
            GatherSettings gr{GatherCriterion::Eq4, rel, true};
            gr.normalCones = cones;
            RGB mr = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, gr, &v2);
            EXPECT_LT(std::abs(mr.g - bf[1]) / bf[1], 0.5 * rel * 10);
        }
        }
    }
    }
}

// ---- issue 11: camera-first pass 1, work-sized LightSlice, floors, stats -----------------------

TEST(LsPass, SparseSampleCountRule) {
    // k(n) = clamp(ceil(density n), min(2, n), maxSamples)
    EXPECT_EQ(SparseSampleCount(1, 8, 1.f / 16), 1u);
    EXPECT_EQ(SparseSampleCount(2, 8, 1.f / 16), 2u);
    EXPECT_EQ(SparseSampleCount(21, 8, 1.f / 16), 2u);
    EXPECT_EQ(SparseSampleCount(40, 8, 1.f / 16), 3u);
    EXPECT_EQ(SparseSampleCount(85, 8, 1.f / 16), 6u);
    EXPECT_EQ(SparseSampleCount(128, 8, 1.f / 16), 8u);
    EXPECT_EQ(SparseSampleCount(5000, 8, 1.f / 16), 8u);
    EXPECT_EQ(SparseSampleCount(5000, 8, 1.f), 8u);
    EXPECT_EQ(SparseSampleCount(5, 8, 1.f), 5u);
    EXPECT_THROW(SparseSampleCount(5, 0, 0.5f), std::invalid_argument);
}

TEST(LsPass, IrradianceUpperBoundBoundsEveryPoint) {
    const Fixture &f = Default();
    Bounds3f box;
    for (const SurfaceSample &s : f.set.samples) box.Extend(s.p);
    RGB ub = IrradianceUpperBound(f.scene.lights, box, 0.f);
    IrradianceOptions io;
    std::vector<float> eta = {f.ts.media[0].Eta()};
    std::vector<RGB> E =
        ComputeIrradianceExact(f.set.samples, {}, eta, f.scene.lights, *f.scene.visibility, io);
    for (const RGB &e : E)
        for (int c = 0; c < 3; ++c) ASSERT_LE(e[c], ub[c] * 1.0001f);
}

TEST(DualMatrix, CameraFirstCullingSkipsLightWorkWithoutChangingTheImage) {
    // Lights from every side, camera samples on a small cap: most clusters are far from every
    // camera sample. Culling must remove their light work (sparse samples included) and keep the
    // image (the culled part is below cullFraction * epsilon).
    TestScene ts = MakeSphereScene(3, 0.03f, 200, 0, -1.f, 800, Vec3f(0, 0, 1), 0.95f, false);
    SceneInput scene = ts.Input();
    CommonOptions common = Common(6000);
    // The planar kernel: with the oriented one light crossing the sphere reaches the cap (its
    // bound allows transmission), so nothing on this small sphere is negligible to cull.
    common.kernelGeometry = KernelGeometry::Planar;
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, common);
    DualMatrixOptions o;
    o.exactLights = true;
    o.surfaceClusters = 512;
    o.cameraClusters = 256;
    o.epsilon = 0.01f;  // culling below cullFraction * epsilon = 1e-4
    Result culled = RenderDualMatrix(scene, common, o, set);
    o.cullFraction = 0;
    Result all = RenderDualMatrix(scene, common, o, set);
    std::printf("culling: sparse rays %lld -> %lld, irradiance rays %lld -> %lld\n",
                (long long)all.stats.rays.lsSampling, (long long)culled.stats.rays.lsSampling,
                (long long)all.stats.rays.irradiance, (long long)culled.stats.rays.irradiance);
    EXPECT_LT(culled.stats.rays.lsSampling, all.stats.rays.lsSampling / 2);
    EXPECT_LE(culled.stats.rays.irradiance, all.stats.rays.irradiance * 1.01);
    std::vector<RGB> ref = BruteForce(scene, common, set);
    double m = Mean(ref);
    // Each culled cluster adds at most ~cullFraction * epsilon = 1e-4 of a pixel; a few hundred
    // of them, mostly far below that bound.
    EXPECT_LT(Rmse(culled.radiance, all.radiance) / m, 3e-3);
    EXPECT_LT(Rmse(culled.radiance, ref) / m, Rmse(all.radiance, ref) / m + 3e-3);
}

TEST(DualMatrix, BlackObjectDoesNotForceFullRefinement) {
    // Every light black: all sparse samples are 0, so L_scale = 0. Without the floor the
    // relative threshold is 0 and every cluster is refined (all samples accurate, all nodes
    // visited to the leaves).
    TestScene ts = DefaultScene(false);
    for (Vpl &l : ts.lights) l.intensity = RGB();
    SceneInput scene = ts.Input();
    CommonOptions common = Common();
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, common);
    DualMatrixOptions o;
    o.surfaceClusters = 256;
    o.cameraClusters = 256;
    o.cullFraction = 0;  // every cluster gets its sparse samples
    Result r = RenderDualMatrix(scene, common, o, set);
    EXPECT_EQ(r.stats.counts.irradianceFull, 0);
    for (const RGB &L : r.radiance) EXPECT_TRUE(IsBlack(L));
    // Pass 2 with a zero running estimate: the root's bound is 0, nothing is refined.
    EXPECT_LE(r.stats.counts.gatherNodes, 4 * int64_t(scene.cameraSamples.size()));
    // epsilon 0 still means every sample accurate.
    o.epsilon = 0;
    Result e = RenderDualMatrix(scene, common, o, set);
    EXPECT_EQ(e.stats.counts.irradianceFull, int64_t(set.size()));
}

TEST(ScPass, FloorStopsRunawayRefinementAtATinyEstimate) {
    // Irradiance 0 everywhere except one far-away sample: the running estimate at x is tiny, so
    // a relative delta without a floor refines nearly everything.
    const Fixture &f = Default();
    SurfaceSampleSet set = f.set;
    SampleHierarchy h = SampleHierarchy::Build(&set);
    const Vec3f x = f.scene.cameraSamples[0].p;
    size_t far = 0;
    for (size_t j = 0; j < set.size(); ++j)
        if (Distance(set.samples[j].p, x) > Distance(set.samples[far].p, x)) far = j;
    std::vector<RGB> E(set.size(), RGB(1e-6f));
    E[far] = RGB(1.f);
    h.Refit(set.samples, E);
    // The kernel the methods gather with (the footprint kernel of these samples).
    const DiffusionProfile prof = GatherKernels(f.scene, f.set, Common())[0];
    int64_t vNo = 0, vFloor = 0;
    GatherSettings g{GatherCriterion::Eq4, 0.01f, true};
    const Vec3f nx = f.scene.cameraSamples[0].n;
    RGB a = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, g, &vNo);
    g.floor = 1e-3f;  // the scene's typical Mo would be ~1: floor 1e-3 of it
    RGB b = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, g, &vFloor);
    // While the estimate stays below the floor, the floored relative rule is the absolute rule
    // with delta * floor: the same nodes.
    int64_t vAbs = 0;
    GatherSettings gAbs{GatherCriterion::Eq4, 0.01f * 1e-3f, false};
    GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, gAbs, &vAbs);
    std::printf("floor: %lld nodes without, %lld with, %lld absolute\n", (long long)vNo,
                (long long)vFloor, (long long)vAbs);
    EXPECT_EQ(vFloor, vAbs);
    // 3.8x with exact Voronoi areas and the planar kernel (5.2x with the former Monte Carlo
    // areas); 2.3x with the oriented kernel (the default), whose bound allows transmission.
    EXPECT_LT(vFloor, vNo / 2);
    // The floored error stays within delta * floor per accepted node.
    for (int c = 0; c < 3; ++c)
        EXPECT_LE(std::abs(a[c] - b[c]), double(vFloor) * 0.01 * 1e-3 * 1.001 + 1e-6 * a[c]);
}

TEST(DualMatrix, StatsStagesAndRaysAddUp) {
    const SceneInput &scene = Default().scene;
    CommonOptions common = Common();
    DualMatrixOptions o;
    o.surfaceClusters = 256;
    o.cameraClusters = 256;
    o.lightClusters = 60;
    std::vector<std::string> stages;
    common.progress = [&](const char *stage, int64_t, int64_t) {
        if (stages.empty() || stages.back() != stage) stages.push_back(stage);
    };
    Result r = RenderDualMatrix(scene, common, o);
    const Stats &s = r.stats;
    EXPECT_GT(s.seconds.lsSetup, 0);
    EXPECT_GT(s.rays.lsSetup, 0);
    EXPECT_GT(s.rays.lsSampling, 0);
    EXPECT_GT(s.rays.irradiance, 0);
    EXPECT_EQ(s.rays.lsSetup + s.rays.lsSampling + s.rays.irradiance, s.counts.shadowRays);
    for (const char *st : {"sc_sampling", "ls_setup", "ls_sampling", "irradiance", "rendering"})
        EXPECT_NE(std::find(stages.begin(), stages.end(), std::string(st)), stages.end()) << st;
}

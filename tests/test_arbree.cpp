// The Arbree et al. 2008 baseline (paper Eq. 6) on the shared samples: exact
// when fully refined, converging as the relative error falls, deterministic for any thread count
// and cache size, a working form-factor cache, and - the key property - the Eq. 6 bound is an
// upper bound of every cluster pair's exact (unoccluded) contribution. Also the light tree and
// its cone/box bounds.
#include <dms/arbree.h>
#include <dms/lights/light_tree.h>
#include <dms/reference.h>
#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "dms_test_scene.h"

using namespace dms;
using namespace dms_test;

namespace {

CommonOptions Common(int threads = 2, float clamp = 0) {
    CommonOptions c;
    c.surfaceSamplesPerObject = 400;
    c.nthreads = threads;
    c.seed = 5;
    c.vplClampDistance = clamp;
    return c;
}

/// Oriented VPLs on a tilted square above the sphere and two spot lights, besides the cone
/// lights of MakeSphereScene (directional + omni).
void AddOrientedAndSpots(std::vector<Vpl> *lights, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    for (int i = 0; i < 6; ++i) {
        Vpl l;
        l.type = VplType::Oriented;
        l.p = Vec3f(1.2f * u(rng), 1.2f * u(rng), 2.2f + 0.3f * u(rng));
        l.n = Normalize(Vec3f(0.3f * u(rng), 0.3f * u(rng), -1.f));
        l.intensity = RGB(0.9f, 0.6f, 0.5f) * 0.8f;
        lights->push_back(l);
    }
    for (int i = 0; i < 2; ++i) {
        Vpl l;
        l.type = VplType::Spot;
        l.p = Vec3f(i ? -1.5f : 1.5f, 0.5f, 2.f);
        l.n = Normalize(Vec3f(0, 0, 0) - l.p);
        l.cosFalloffStart = std::cos(0.3f);
        l.cosFalloffEnd = std::cos(0.45f);
        l.intensity = RGB(2.f, 2.f, 1.5f);
        lights->push_back(l);
    }
}

struct Fixture {
    TestScene ts;
    SceneInput scene;
    SurfaceSampleSet set;
    std::vector<RGB> ref;
};

/// A tiny scene: ~400 samples, 4 directional + 4 omni + 6 oriented + 2 spot VPLs, an occluder.
const Fixture &Small() {
    static const Fixture *f = [] {
        auto *x = new Fixture;
        x->ts = MakeSphereScene(3, 0.1f, 4, 4, 0.3f, 150, Normalize(Vec3f(0.3f, 0, 1)), 0.1f, true, 3);
        AddOrientedAndSpots(&x->ts.lights, 17);
        x->scene = x->ts.Input();
        x->set = GenerateSurfaceSamples(x->scene, Common());
        x->ref = RenderReference(x->scene, Common(), x->set).radiance;
        return x;
    }();
    return *f;
}

/// More lights and samples for convergence and the cut limit: ~1500 samples, 40 directional +
/// 20 omni + 6 oriented + 2 spot VPLs, 200 camera samples.
const Fixture &Medium() {
    static const Fixture *f = [] {
        auto *x = new Fixture;
        x->ts = MakeSphereScene(3, 0.05f, 40, 20, 0.3f, 200, Normalize(Vec3f(0.3f, 0, 1)), 0.2f, true, 4);
        AddOrientedAndSpots(&x->ts.lights, 23);
        x->scene = x->ts.Input();
        CommonOptions c = Common();
        c.surfaceSamplesPerObject = 1500;
        x->set = GenerateSurfaceSamples(x->scene, c);
        x->ref = RenderReference(x->scene, c, x->set).radiance;
        return x;
    }();
    return *f;
}

ArbreeOptions Exact() {
    ArbreeOptions o;
    o.relativeError = 0;
    o.maxCut = 10'000'000;
    return o;
}

bool BitIdentical(const std::vector<RGB> &a, const std::vector<RGB> &b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (!(a[i] == b[i])) return false;
    return true;
}

}  // namespace

TEST(Arbree, OptionsValidation) {
    ArbreeOptions o;
    EXPECT_TRUE(o.IsValid(nullptr));
    std::string why;
    o.relativeError = -1;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_NE(why.find("relativeError"), std::string::npos);
    o = {};
    o.maxCut = 0;
    EXPECT_FALSE(o.IsValid(&why));
    o = {};
    o.cacheEntries = -1;
    EXPECT_FALSE(o.IsValid(&why));
    o = {};
    o.relativeError = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FALSE(o.IsValid(&why));
    const Fixture &f = Small();
    o.relativeError = -1;
    EXPECT_THROW(RenderArbree(f.scene, Common(), o, f.set), std::invalid_argument);
    SceneInput noVis = f.scene;
    noVis.visibility = nullptr;
    EXPECT_THROW(RenderArbree(noVis, Common(), ArbreeOptions{}, f.set), std::invalid_argument);
}

TEST(Arbree, FullyRefinedCutEqualsReference) {
    const Fixture &f = Small();
    ASSERT_GT(Mean(f.ref), 0);
    Result r = RenderArbree(f.scene, Common(), Exact(), f.set);
    EXPECT_LT(MaxRelDiff(r.radiance, f.ref), 1e-4);
    EXPECT_LT(MaxRelDiff(r.radiance, BruteForce(f.scene, Common(), f.set)), 1e-4);
    EXPECT_EQ(r.stats.counts.nonfinite, 0);
    EXPECT_EQ(r.stats.counts.cameraSamples, int64_t(f.scene.cameraSamples.size()));
    EXPECT_EQ(r.stats.counts.surfaceSamples, int64_t(f.set.size()));
    EXPECT_GT(r.stats.counts.shadowRays, 0);
    EXPECT_GT(r.stats.counts.irradianceFull, 0);
    EXPECT_LE(r.stats.counts.irradianceFull, int64_t(f.set.size()));
    // The same with the distance clamp on (it enters estimates and bounds identically).
    CommonOptions c = Common(2, 0.3f);
    Result rc = RenderArbree(f.scene, c, Exact(), f.set);
    std::vector<RGB> refc = RenderReference(f.scene, c, f.set).radiance;
    EXPECT_LT(MaxRelDiff(rc.radiance, refc), 1e-4);
}

// relativeError works at the default maxCut: the error falls as it goes 0.05 -> 0.02 -> 0.01 (the
// issue's settings), each cut converges below maxCut, and the error stays below relativeError.
TEST(Arbree, ErrorFallsWithRelativeError) {
    const Fixture &f = Medium();
    const double mean = Mean(f.ref);
    double prev = 1e30;
    int64_t prevTriples = 0;
    for (float e : {0.05f, 0.02f, 0.01f}) {
        ArbreeOptions o;  // the default maxCut
        o.relativeError = e;
        Result r = RenderArbree(f.scene, Common(), o, f.set);
        const double rel = Rmse(r.radiance, f.ref) / mean;
        const Stats::Counts &c = r.stats.counts;
        printf("relativeError %.3f: mean ratio %.5f rel RMSE %.5f, mean cut %.1f (largest %lld), cache hit rate %.3f, "
               "rays %lld\n",
               e, Mean(r.radiance) / mean, rel, double(c.cutSizeTotal) / double(c.cameraSamples),
               (long long)c.cutSizeMax, double(c.cacheHits) / double(std::max<int64_t>(1, c.cacheLookups)),
               (long long)c.shadowRays);
        EXPECT_LT(rel, prev) << e;
        EXPECT_GT(c.gatherNodes, prevTriples) << e;
        EXPECT_LT(c.cutSizeMax, o.maxCut);  // converged, not capped
        // The root-sum-square stop rule bounds the pixel's error (in the independent-errors
        // sense), so the image's relative error stays below relativeError.
        EXPECT_LT(rel, e) << e;
        EXPECT_NEAR(Mean(r.radiance) / mean, 1.0, e) << e;
        prev = rel;
        prevTriples = c.gatherNodes;
    }
}

TEST(Arbree, MaxCutLimitsTheCut) {
    const Fixture &f = Small();
    const int64_t nCam = int64_t(f.scene.cameraSamples.size());
    const int64_t roots = int64_t(LightTree::Build(f.scene.lights, 0).Roots().size());
    ArbreeOptions o;
    o.relativeError = 0;
    o.maxCut = 1;
    Result r = RenderArbree(f.scene, Common(), o, f.set);
    EXPECT_EQ(r.stats.counts.gatherNodes, nCam * roots);  // the roots only
    o.maxCut = 20;
    r = RenderArbree(f.scene, Common(), o, f.set);
    EXPECT_LE(r.stats.counts.gatherNodes, nCam * (roots + 2 * (20 - roots)));
    EXPECT_GT(r.stats.counts.gatherNodes, nCam * roots);
}

// When maxCut binds (most camera samples stop at the limit with bounds above the threshold) the
// image degrades gracefully: no dark bias and no speckles, within the error bound of the issue
// (RMSE/mean <= 2%, no camera sample off by more than 20% of the mean).
TEST(Arbree, CutLimitBindsWithoutBias) {
    const Fixture &f = Medium();
    // At the default (oriented) kernel.
    const CommonOptions common = Common();
    const std::vector<RGB> ref = BruteForce(f.scene, common, f.set);
    const double mean = Mean(ref);
    ArbreeOptions o;
    o.relativeError = 0.0005f;
    o.maxCut = 2000;
    Result r = RenderArbree(f.scene, common, o, f.set);
    const Stats::Counts &c = r.stats.counts;
    const double meanCut = double(c.cutSizeTotal) / double(c.cameraSamples);
    double worst = 0;
    for (size_t i = 0; i < r.radiance.size(); ++i)
        for (int k = 0; k < 3; ++k) worst = std::max(worst, double(std::abs(r.radiance[i][k] - ref[i][k])));
    const double rel = Rmse(r.radiance, ref) / mean;
    printf("maxCut %d: mean cut %.1f, largest %lld, rel RMSE %.4f, worst/mean %.4f, mean ratio %.4f\n", o.maxCut,
           meanCut, (long long)c.cutSizeMax, rel, worst / mean, Mean(r.radiance) / mean);
    EXPECT_EQ(c.cutSizeMax, o.maxCut);
    EXPECT_GT(meanCut, 0.95 * o.maxCut);  // the limit binds for (almost) every camera sample
    EXPECT_LE(rel, 0.02);
    EXPECT_LE(worst, 0.2 * mean);
    EXPECT_NEAR(Mean(r.radiance) / mean, 1.0, 0.01);  // no dark (or bright) bias
}

TEST(Arbree, DeterministicAcrossThreadsAndCacheSizes) {
    const Fixture &f = Small();
    ArbreeOptions o;
    o.relativeError = 0.05f;
    Result a = RenderArbree(f.scene, Common(1), o, f.set);
    Result b = RenderArbree(f.scene, Common(2), o, f.set);
    EXPECT_TRUE(BitIdentical(a.radiance, b.radiance));
    EXPECT_EQ(a.stats.counts.gatherNodes, b.stats.counts.gatherNodes);
    EXPECT_EQ(a.stats.counts.irradianceFull, b.stats.counts.irradianceFull);
    for (int64_t entries : {int64_t(0), int64_t(7)}) {
        o.cacheEntries = entries;
        Result c = RenderArbree(f.scene, Common(2), o, f.set);
        EXPECT_TRUE(BitIdentical(a.radiance, c.radiance)) << entries;
        if (entries == 0) {
            EXPECT_EQ(c.stats.counts.cacheLookups, 0);
            EXPECT_GE(c.stats.counts.shadowRays, a.stats.counts.shadowRays);
        }
    }
    // A different seed changes the representatives (and so, slightly, the image).
    CommonOptions other = Common(2);
    other.seed = 99;
    Result d = RenderArbree(f.scene, other, o, f.set);
    EXPECT_FALSE(BitIdentical(a.radiance, d.radiance));
}

TEST(Arbree, CacheHitsOnACoherentScene) {
    const Fixture &f = Small();
    ArbreeOptions o;
    o.relativeError = 0.2f;
    Result r = RenderArbree(f.scene, Common(), o, f.set);
    EXPECT_GT(r.stats.counts.cacheLookups, 0);
    EXPECT_GT(r.stats.counts.cacheHits, 0);
    EXPECT_LE(r.stats.counts.cacheHits, r.stats.counts.cacheLookups);
    // Neighbouring pixels share the top of their cuts: a high hit rate here.
    EXPECT_GT(double(r.stats.counts.cacheHits) / double(r.stats.counts.cacheLookups), 0.3);
    ArbreeOptions none = o;
    none.cacheEntries = 0;
    Result n = RenderArbree(f.scene, Common(), none, f.set);
    EXPECT_GT(n.stats.counts.shadowRays, r.stats.counts.shadowRays);
}

TEST(LightTree, StructureAndRepresentatives) {
    const Fixture &f = Medium();
    std::span<const Vpl> lights = f.scene.lights;
    LightTree t = LightTree::Build(lights, 3);
    EXPECT_EQ(t.Roots().size(), 4u);  // directional, oriented, omni, spot
    EXPECT_EQ(t.Order().size(), lights.size());
    std::vector<int> seen(lights.size(), 0);
    for (uint32_t k : t.Order()) ++seen[k];
    for (int s : seen) EXPECT_EQ(s, 1);
    int64_t leaves = 0;
    for (uint32_t i = 0; i < t.Nodes().size(); ++i) {
        const LightNode &n = t.Node(i);
        double sum[3] = {0, 0, 0};
        bool repInside = false;
        for (uint32_t k = n.first; k < n.first + n.count; ++k) {
            const Vpl &l = lights[t.Order()[k]];
            EXPECT_EQ(l.type, n.type);
            EXPECT_TRUE(n.bounds.Inside(l.p));
            for (int c = 0; c < 3; ++c) sum[c] += l.intensity[c];
            repInside |= t.Order()[k] == n.representative;
            if (n.type != VplType::Omni) {
                Vec3f d = n.type == VplType::Directional ? l.p : l.n;
                EXPECT_GE(Dot(d, n.cone.axis), std::cos(n.cone.halfAngle) - 1e-6f);
            }
        }
        EXPECT_TRUE(repInside) << i;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(n.intensity[c], sum[c], 1e-5 * (1 + sum[c]));
        if (n.IsLeaf()) {
            ++leaves;
            EXPECT_EQ(n.count, 1u);
        } else {
            EXPECT_EQ(t.Node(t.LeftChild(i)).count + t.Node(t.RightChild(i)).count, n.count);
        }
    }
    EXPECT_EQ(leaves, int64_t(lights.size()));
}

TEST(LightTree, ConeAndBoxCosineBounds) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.f, 1.f), u01(0.f, 1.f);
    auto randomDir = [&] {
        for (;;) {
            Vec3f d{u(rng), u(rng), u(rng)};
            float l = Length(d);
            if (l > 0.1f && l <= 1) return d / l;
        }
    };
    // A direction within angle `a` of `axis` (uniform in angle, so the rim is well covered).
    auto inCone = [&](Vec3f axis, float a) {
        Vec3f t = Normalize(Cross(std::abs(axis.x) > 0.9f ? Vec3f(0, 1, 0) : Vec3f(1, 0, 0), axis));
        Vec3f b = Cross(axis, t);
        float theta = a * std::sqrt(u01(rng)), phi = 2 * std::numbers::pi_v<float> * u01(rng);
        return axis * std::cos(theta) + (t * std::cos(phi) + b * std::sin(phi)) * std::sin(theta);
    };
    int tight = 0;
    for (int trial = 0; trial < 300; ++trial) {
        DirectionCone cone{randomDir(), u01(rng) * 1.2f};
        Vec3f c{2 * u(rng), 2 * u(rng), 2 * u(rng)};
        Vec3f h{0.5f * u01(rng), 0.5f * u01(rng), 0.5f * u01(rng)};
        Bounds3f box(c - h, c + h);
        const float bound = CosineUpperBound(cone, box);
        DirectionCone other{randomDir(), u01(rng) * 0.8f};
        const float coneBound = CosineUpperBound(cone, other);
        float maxSeen = 0, maxConeSeen = 0;
        for (int k = 0; k < 200; ++k) {
            Vec3f d = inCone(cone.axis, cone.halfAngle);
            Vec3f v{box.pMin.x + u01(rng) * (box.pMax.x - box.pMin.x),
                    box.pMin.y + u01(rng) * (box.pMax.y - box.pMin.y),
                    box.pMin.z + u01(rng) * (box.pMax.z - box.pMin.z)};
            if (LengthSquared(v) == 0) continue;
            maxSeen = std::max(maxSeen, Dot(d, Normalize(v)));
            maxConeSeen = std::max(maxConeSeen, Dot(d, inCone(other.axis, other.halfAngle)));
        }
        EXPECT_GE(bound, maxSeen - 1e-6f) << trial;
        EXPECT_GE(coneBound, maxConeSeen - 1e-6f) << trial;
        tight += bound < 0.999f;
    }
    EXPECT_GT(tight, 30);  // the bound is not trivially 1
    // A box containing the origin: any direction.
    EXPECT_EQ(CosineUpperBound(DirectionCone{Vec3f(0, 0, 1), 0}, Bounds3f(Vec3f(-1, -1, -1), Vec3f(1, 1, 1))), 1.f);
    // A box straight behind the cone: 0.
    EXPECT_EQ(CosineUpperBound(DirectionCone{Vec3f(0, 0, 1), 0.1f},
                               Bounds3f(Vec3f(-0.1f, -0.1f, -2), Vec3f(0.1f, 0.1f, -1))),
              0.f);
}

// The key correctness property of Eq. 6: for random (camera sample, surface node, light node)
// triples, the bound is >= the exact contribution of the cluster pair (every sample with every
// light, no visibility), computed by brute force, and >= the representative estimate.
TEST(Arbree, Eq6BoundIsAnUpperBoundOfEveryClusterPair) {
    const Fixture &f = Medium();
    // Both kernel geometries (the oriented bound holds over every normal) and both clamps.
    for (int run = 0; run < 4; ++run) {
        const float clamp = run % 2 ? 0.4f : 0.f;
        const KernelGeometry geo = run < 2 ? KernelGeometry::Planar : KernelGeometry::Oriented;
        const float clamp2 = clamp * clamp;
        SurfaceSampleSet set = f.set;
        SampleHierarchyOptions ho;
        ho.maxLeafSize = 1;
        SampleHierarchy h = SampleHierarchy::Build(&set, ho);
        std::vector<DirectionCone> cones = SampleNormalCones(h, set.samples);
        std::vector<float> thick = SampleNodeThickness(h, set.samples, cones);
        LightTree lt = LightTree::Build(f.scene.lights, 1);
        const DiffusionProfile prof = f.scene.media[0].WithGeometry(geo);
        std::mt19937 rng(5);
        int checked = 0, nonzero = 0, tight = 0;
        // Nodes at every depth: pick a random node, then random descendants.
        for (int trial = 0; trial < 600; ++trial) {
            const CameraSample &cs = f.scene.cameraSamples[rng() % f.scene.cameraSamples.size()];
            uint32_t s = h.Root(0);
            int depthS = int(rng() % 14);
            for (int d = 0; d < depthS && !h.Node(s).IsLeaf(); ++d) s = (rng() & 1) ? h.LeftChild(s) : h.RightChild(s);
            uint32_t l = lt.Roots()[rng() % lt.Roots().size()];
            int depthL = int(rng() % 8);
            for (int d = 0; d < depthL && !lt.Node(l).IsLeaf(); ++d) l = (rng() & 1) ? lt.LeftChild(l) : lt.RightChild(l);
            const SampleNode &sn = h.Node(s);
            const LightNode &ln = lt.Node(l);
            RGB bound = ArbreeTripleBound(prof, cs.p, cs.n, sn.bounds, cones[s], sn.area, ln, clamp2, thick[s]);
            double exact[3] = {0, 0, 0};
            for (uint32_t j = sn.first; j < sn.first + sn.count; ++j) {
                const SurfaceSample &smp = set.samples[j];
                RGB rd = prof.Kernel(cs.p - smp.p, smp.n, cs.n);
                for (uint32_t k = ln.first; k < ln.first + ln.count; ++k) {
                    const Vpl &vpl = f.scene.lights[lt.Order()[k]];
                    ShadowRay ray;
                    RGB e = VplIrradiance(vpl, smp.p, smp.n, clamp2, 1e-4f, &ray);
                    if (IsBlack(e)) continue;
                    float ft = EntryTransmittance(prof.Eta(), Dot(smp.n, ray.d));
                    for (int c = 0; c < 3; ++c) exact[c] += double(rd[c]) * smp.area * ft * e[c];
                }
            }
            for (int c = 0; c < 3; ++c) {
                EXPECT_GE(double(bound[c]), exact[c] * (1 - 1e-5)) << "trial " << trial << " channel " << c;
            }
            ++checked;
            if (exact[0] > 0) {
                ++nonzero;
                // The oriented kernel's cluster bound sees the node's normals and flatness
                // (KernelPairRangeOf): as tight as R_d's on this sphere.
                tight += double(bound[0]) < 3 * exact[0];
            }
        }
        printf("%s kernel, clamp %.1f: %d of %d nonzero triples within 3x\n",
               geo == KernelGeometry::Planar ? "planar" : "oriented", clamp, tight, nonzero);
        EXPECT_EQ(checked, 600);
        EXPECT_GT(nonzero, 100) << clamp;  // the check is not vacuous
        EXPECT_GT(tight, 10) << clamp;     // and the bound is not uselessly loose everywhere
    }
}

TEST(Arbree, GeneratesItsOwnSamples) {
    const Fixture &f = Small();
    ArbreeOptions o;
    o.relativeError = 0.2f;
    Result a = RenderArbree(f.scene, Common(), o);
    Result b = RenderArbree(f.scene, Common(), o, f.set);
    EXPECT_TRUE(BitIdentical(a.radiance, b.radiance));
    EXPECT_GT(a.stats.seconds.surfaceSamples, 0);
}

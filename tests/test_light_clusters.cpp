#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <oneapi/tbb/task_arena.h>

#include <dms/lights/irradiance.h>
#include <dms/lights/light_clusters.h>

#include "lights_test_scene.h"

using namespace dms;
using namespace lightstest;

namespace {

std::vector<uint32_t> Iota(size_t n) {
    std::vector<uint32_t> v(n);
    std::iota(v.begin(), v.end(), 0u);
    return v;
}

/// Irradiance of every receiver, each estimated as a member of its own slice.
std::vector<RGB> EstimateAll(const IrradianceEstimator &est, const Receivers &r, int64_t *rays) {
    std::vector<RGB> out(r.p.size());
    ReceiverSet set = r.Set();
    for (uint32_t s = 0; s < r.slices.size(); ++s) {
        std::vector<uint32_t> idx(r.slices[s].size());
        std::iota(idx.begin(), idx.end(), r.slices[s].begin);
        *rays += est.Estimate(set, idx, s,
                              std::span<RGB>(out.data() + r.slices[s].begin, idx.size()));
    }
    return out;
}

std::vector<RGB> Exact(const Receivers &r, std::span<const Vpl> lights, const Visibility &vis,
                       float clamp2 = 0) {
    ExactIrradianceEstimator exact({clamp2, 1e-4f});
    exact.Prepare(r.Set(), r.slices, lights, vis);
    int64_t rays = 0;
    return EstimateAll(exact, r, &rays);
}

/// sqrt(mean over receivers and channels of (a - b)^2) / mean of b.
double RelativeRmse(const std::vector<RGB> &a, const std::vector<RGB> &b) {
    double se = 0, mean = 0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            se += double(a[i][c] - b[i][c]) * (a[i][c] - b[i][c]);
            mean += b[i][c];
        }
    size_t n = 3 * a.size();
    return std::sqrt(se / n) / (mean / n);
}

}  // namespace

TEST(ExactIrradianceEstimator, MatchesDirectLoopWithFresnelAndOcclusion) {
    Receivers r = MakeFloor(4, 5, 1.3f, 1);
    std::vector<Vpl> lights = MakeLights(300, true, 2);
    SphereVisibility vis = MakeOccluder();
    const float clamp2 = 0.04f;
    std::vector<RGB> est = Exact(r, lights, vis, clamp2);
    int occludedSomewhere = 0;
    for (size_t i = 0; i < r.p.size(); ++i) {
        RGB ref = DirectIrradiance(r.p[i], r.n[i], 1.3f, lights, vis, clamp2, 1e-4f);
        RGB unshadowed = DirectIrradiance(r.p[i], r.n[i], 1.3f, lights, SphereVisibility({}),
                                          clamp2, 1e-4f);
        occludedSomewhere += Luminance(unshadowed) > 1.001f * Luminance(ref);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(est[i][c], ref[c], 5e-5 * ref[c] + 1e-9) << i;
    }
    EXPECT_GT(occludedSomewhere, 10);  // the occluder matters in this scene
}

TEST(ExactIrradianceEstimator, BitIdenticalToComputeIrradianceExact) {
    // The DMS "exactlights" switch must reproduce the reference method's irradiance exactly.
    Receivers r = MakeFloor(3, 4, 1.3f, 21);
    std::vector<Vpl> lights = MakeLights(250, true, 22);
    SphereVisibility vis = MakeOccluder();
    std::vector<SurfaceSample> samples;
    for (size_t i = 0; i < r.p.size(); ++i) samples.push_back({r.p[i], r.n[i], 1.f, 0});
    std::vector<float> eta{1.3f};
    IrradianceOptions io;
    io.vplClampDistance = 0.2f;
    std::vector<RGB> ref = ComputeIrradianceExact(samples, {}, eta, lights, vis, io);
    std::vector<RGB> est = Exact(r, lights, vis, 0.2f * 0.2f);
    ASSERT_EQ(ref.size(), est.size());
    for (size_t i = 0; i < est.size(); ++i) EXPECT_EQ(est[i], ref[i]) << i;
}

TEST(ExactIrradianceEstimator, EtaOneIsPlainIrradianceAndFresnelDims) {
    std::vector<Vpl> lights(1);
    lights[0].type = VplType::Directional;
    lights[0].p = Normalize(Vec3f(0.6f, 0, 0.8f));
    lights[0].intensity = RGB(2.f);
    SphereVisibility none({});
    ExactIrradianceEstimator est;
    Vec3f p(0, 0, 0), n(0, 0, 1);
    std::vector<Vec3f> ps{p}, ns{n};
    std::vector<Slice> slices{{0, 1}};
    est.Prepare(ReceiverSet{ps, ns, {}}, slices, lights, none);
    EXPECT_NEAR(est.EstimateIrradiance(p, n, 1.f, 0).g, 2.f * 0.8f, 1e-6f);
    float withFresnel = est.EstimateIrradiance(p, n, 1.5f, 0).g;
    EXPECT_NEAR(withFresnel, 2.f * 0.8f * FresnelEntry(1.5, 0.8), 1e-6f);
    EXPECT_LT(withFresnel, 1.6f * 0.97f);
    EXPECT_THROW(est.EstimateIrradiance(p, n, 1.f, 1), std::invalid_argument);
}

TEST(LightSlice, BudgetAtLeastLightsIsExact) {
    Receivers r = MakeFloor(4, 4, 1.3f, 3);
    std::vector<Vpl> lights = MakeLights(200, true, 4);
    SphereVisibility vis = MakeOccluder();
    LightSliceOptions o;
    o.budget = 200;
    LightSliceEstimator ls(o);
    ls.Prepare(r.Set(), r.slices, lights, vis);
    int64_t rays = 0;
    std::vector<RGB> est = EstimateAll(ls, r, &rays);
    std::vector<RGB> ref = Exact(r, lights, vis);
    for (size_t i = 0; i < est.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(est[i][c], ref[i][c], 1e-6 * ref[i][c] + 1e-9);
    EXPECT_EQ(ls.SliceLights(0).size(), lights.size());
}

TEST(LightSlice, SingletonClustersWhenRefinementCanSplitEverything) {
    // budget one below the light count: the general path (reduced matrix, clustering,
    // refinement) must still produce ~budget clusters whose estimate is close to exact.
    Receivers r = MakeFloor(4, 4, 1.3f, 5);
    std::vector<Vpl> lights = MakeLights(120, true, 6);
    SphereVisibility vis = MakeOccluder();
    LightSliceOptions o;
    o.budget = 119;
    LightSliceEstimator ls(o);
    IrradiancePrepareStats st;
    ls.Prepare(r.Set(), r.slices, lights, vis, &st);
    EXPECT_EQ(st.reducedRows, 16);
    EXPECT_GT(st.shadowRays, 0);
    EXPECT_LE(st.shadowRays, 16 * 120);
    for (uint32_t s = 0; s < r.slices.size(); ++s) {
        EXPECT_LE(ls.SliceLights(s).size(), 119u);
        EXPECT_GE(ls.SliceLights(s).size(), 100u);  // zero-cost clusters may stop early
    }
    int64_t rays = 0;
    EXPECT_LT(RelativeRmse(EstimateAll(ls, r, &rays), Exact(r, lights, vis)), 0.02);
}

// Over the random choices (rows, centres, representatives), the estimate is exactly unbiased
// with scalar weights for coloured lights and with per-channel weights for grey lights.
void CheckUnbiased(bool coloured, bool perChannel) {
    Receivers r = MakeFloor(4, 3, 1.3f, 7);
    std::vector<Vpl> lights = MakeLights(240, coloured, 8);
    SphereVisibility vis = MakeOccluder();
    std::vector<RGB> ref = Exact(r, lights, vis);
    const int seeds = 300;
    std::vector<double> sum(3 * r.p.size(), 0), sum2(3 * r.p.size(), 0);
    // Per seed, the mean over all lit entries of estimate / truth: E = 1 if unbiased.
    std::vector<double> ratio;
    for (int seed = 0; seed < seeds; ++seed) {
        LightSliceOptions o;
        o.budget = 12;
        o.perChannelWeights = perChannel;
        o.seed = uint64_t(seed);
        LightSliceEstimator ls(o);
        ls.Prepare(r.Set(), r.slices, lights, vis);
        int64_t rays = 0;
        std::vector<RGB> e = EstimateAll(ls, r, &rays);
        double rs = 0;
        int lit = 0;
        for (size_t i = 0; i < e.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                sum[3 * i + c] += e[i][c];
                sum2[3 * i + c] += double(e[i][c]) * e[i][c];
                if (ref[i][c] > 0) rs += e[i][c] / ref[i][c], ++lit;
            }
        ratio.push_back(rs / lit);
    }
    int outside3Sigma = 0;
    for (size_t k = 0; k < sum.size(); ++k) {
        double mean = sum[k] / seeds;
        double var = std::max(0.0, sum2[k] / seeds - mean * mean);
        double se = std::sqrt(var / seeds);
        double truth = ref[k / 3][int(k % 3)];
        outside3Sigma += std::abs(mean - truth) > 3 * se + 1e-6 * truth;
    }
    EXPECT_LE(outside3Sigma, int(sum.size() / 50) + 1);  // ~0.3% expected
    double m = 0, m2 = 0;
    for (double x : ratio) m += x / seeds, m2 += x * x / seeds;
    double se = std::sqrt(std::max(0.0, m2 - m * m) / seeds);
    std::printf("[ lights   ] %s lights, %s weights: mean estimate/exact %.4f +- %.4f, %d of %zu "
                "entries outside 3 sigma\n",
                coloured ? "coloured" : "grey", perChannel ? "per-channel" : "scalar", m, se,
                outside3Sigma, sum.size());
    EXPECT_LT(std::abs(m - 1), 4 * se + 1e-6) << "mean ratio " << m << " +- " << se;
    EXPECT_LT(se, 0.01);  // the test has the power to see a 4% bias
}

TEST(LightSlice, UnbiasedScalarWeightsColouredLights) { CheckUnbiased(true, false); }
TEST(LightSlice, UnbiasedPerChannelWeightsGreyLights) { CheckUnbiased(false, true); }

TEST(LightSlice, ErrorFallsWithBudget) {
    Receivers r = MakeFloor(8, 6, 1.3f, 9);  // 64 slices, 2304 receivers
    std::vector<Vpl> lights = MakeLights(400, true, 10);
    SphereVisibility vis = MakeOccluder();
    std::vector<RGB> ref = Exact(r, lights, vis);
    double previous = 1e30;
    for (int budget : {8, 32, 128}) {
        double err = 0;
        int64_t rays = 0;
        for (uint64_t seed = 0; seed < 3; ++seed) {
            LightSliceOptions o;
            o.budget = budget;
            o.seed = seed;
            LightSliceEstimator ls(o);
            ls.Prepare(r.Set(), r.slices, lights, vis);
            err += RelativeRmse(EstimateAll(ls, r, &rays), ref) / 3;
        }
        double raysPerReceiver = double(rays) / 3 / double(r.p.size());
        std::printf("[ lights   ] LightSlice budget %4d: relative RMSE %.4f, %.1f rays/receiver\n",
                    budget, err, raysPerReceiver);
        EXPECT_LE(raysPerReceiver, budget);
        EXPECT_LT(err, 0.7 * previous);
        previous = err;
    }
    EXPECT_LT(previous, 0.05);
}

TEST(LightSlice, ZeroColumnsAndLightsBehindGiveFiniteResults) {
    Receivers r = MakeFloor(3, 3, 1.3f, 11);
    // Half of the receivers face down: the lights above light only the others.
    for (size_t i = 0; i < r.n.size(); i += 2) r.n[i] = -r.n[i];
    std::vector<Vpl> lights = MakeLights(150, true, 12);
    for (size_t k = 0; k < lights.size(); k += 3)
        if (lights[k].type == VplType::Directional) lights[k].p.z = -std::abs(lights[k].p.z);
    SphereVisibility vis = MakeOccluder();
    std::vector<RGB> ref = Exact(r, lights, vis);
    for (int budget : {1, 5, 40}) {
        LightSliceOptions o;
        o.budget = budget;
        o.perChannelWeights = false;
        LightSliceEstimator ls(o);
        ls.Prepare(r.Set(), r.slices, lights, vis);
        int64_t rays = 0;
        std::vector<RGB> e = EstimateAll(ls, r, &rays);
        for (size_t i = 0; i < e.size(); ++i) {
            EXPECT_TRUE(IsFinite(e[i]));
            EXPECT_GE(MaxComponent(e[i]), 0.f);
            if (IsBlack(ref[i])) {
                EXPECT_TRUE(IsBlack(e[i]));
            }
        }
    }
}

TEST(LightSlice, LightsNoReducedRowSeesAreStratifiedNotDropped) {
    // The slices hold only receivers facing down (they see none of the lights above); the
    // estimates are made for upward-facing points with those slices' clusters. All columns are
    // zero, so the leftover budget stratifies them: unbiased, and the error falls with budget.
    Receivers down = MakeFloor(2, 3, 1.3f, 31);
    for (Vec3f &n : down.n) n = Vec3f(0, 0, -1);
    Receivers up = MakeFloor(2, 3, 1.3f, 32);
    std::vector<Vpl> lights = MakeLights(240, true, 33);
    for (Vpl &l : lights)
        if (l.type == VplType::Directional) l.p.z = std::abs(l.p.z) + 0.1f, l.p = Normalize(l.p);
    SphereVisibility vis = MakeOccluder();
    std::vector<RGB> ref = Exact(up, lights, vis);
    double previous = 1e30;
    for (int budget : {1, 16, 120}) {
        LightSliceOptions o;
        o.budget = budget;
        o.perChannelWeights = false;
        double err = 0;
        for (uint64_t seed = 0; seed < 8; ++seed) {
            o.seed = seed;
            LightSliceEstimator ls(o);
            IrradiancePrepareStats st;
            ls.Prepare(down.Set(), down.slices, lights, vis, &st);
            EXPECT_EQ(ls.SliceLights(0).size(), size_t(budget));
            int64_t rays = 0;
            err += RelativeRmse(EstimateAll(ls, up, &rays), ref) / 8;
        }
        EXPECT_LT(err, 0.75 * previous) << budget;
        previous = err;
    }
}

TEST(LightSlice, DeterministicAcrossThreadCounts) {
    Receivers r = MakeFloor(6, 5, 1.3f, 13);
    std::vector<Vpl> lights = MakeLights(500, true, 14);
    SphereVisibility vis = MakeOccluder();
    LightSliceOptions o;
    o.budget = 40;
    o.repsPerSlice = 2;
    o.seed = 99;
    auto run = [&](int threads) {
        std::vector<RGB> out;
        std::vector<WeightedLight> reps;
        tbb::task_arena arena(threads);
        arena.execute([&] {
            LightSliceEstimator ls(o);
            IrradiancePrepareStats st;
            ls.Prepare(r.Set(), r.slices, lights, vis, &st);
            EXPECT_EQ(st.reducedRows, 2 * int64_t(r.slices.size()));  // repsPerSlice = 2
            int64_t rays = 0;
            out = EstimateAll(ls, r, &rays);
            for (uint32_t s = 0; s < r.slices.size(); ++s)
                for (const WeightedLight &w : ls.SliceLights(s)) reps.push_back(w);
        });
        return std::pair(out, reps);
    };
    auto [e1, w1] = run(1);
    auto [e2, w2] = run(2);
    ASSERT_EQ(w1.size(), w2.size());
    for (size_t k = 0; k < w1.size(); ++k) {
        EXPECT_EQ(w1[k].light, w2[k].light);
        EXPECT_EQ(w1[k].weight, w2[k].weight);
    }
    for (size_t i = 0; i < e1.size(); ++i) EXPECT_EQ(e1[i], e2[i]);
    // A different seed gives a different (but valid) sampling.
    o.seed = 100;
    auto [e3, w3] = run(2);
    bool differs = w3.size() != w1.size();
    for (size_t k = 0; !differs && k < w1.size(); ++k) differs = w1[k].light != w3[k].light;
    EXPECT_TRUE(differs);
}

TEST(LightSlice, RejectsBadInput) {
    LightSliceOptions o;
    o.budget = 0;
    EXPECT_THROW(LightSliceEstimator{o}, std::invalid_argument);
    o = {};
    o.globalFraction = 0;
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_FALSE(why.empty());
    Receivers r = MakeFloor(2, 2, 1.3f, 15);
    std::vector<Vpl> lights = MakeLights(10, false, 16);
    SphereVisibility vis({});
    LightSliceEstimator ls;
    std::vector<Slice> bad{{0, 0}};
    EXPECT_THROW(ls.Prepare(r.Set(), bad, lights, vis), std::invalid_argument);
    bad = {{0, uint32_t(r.p.size() + 1)}};
    EXPECT_THROW(ls.Prepare(r.Set(), bad, lights, vis), std::invalid_argument);
    ls.Prepare(r.Set(), r.slices, lights, vis);
    std::vector<uint32_t> idx{uint32_t(r.p.size())};
    std::vector<RGB> out(1);
    EXPECT_THROW(ls.Estimate(r.Set(), idx, 0, out), std::invalid_argument);
    EXPECT_THROW(ls.Estimate(r.Set(), Iota(1), uint32_t(r.slices.size()), out),
                 std::invalid_argument);
}

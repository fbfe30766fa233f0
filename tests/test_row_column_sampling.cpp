#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <oneapi/tbb/task_arena.h>

#include <dms/lights/row_column_sampling.h>

#include "lights_test_scene.h"

using namespace dms;
using namespace lightstest;

namespace {

/// Shading points on the curved floor (image-like order: row by row), coloured albedo.
std::vector<ShadingPoint> MakePoints(int res, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<ShadingPoint> pts;
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            float fx = (x + 0.5f) / res, fy = (y + 0.5f) / res;
            float z = 0.1f * std::sin(3 * fx) * std::cos(2 * fy);
            float hx = 0.3f * std::cos(3 * fx) * std::cos(2 * fy);
            float hy = -0.2f * std::sin(3 * fx) * std::sin(2 * fy);
            pts.push_back({{fx, fy, z}, Normalize(Vec3f(-hx, -hy, 1)),
                           RGB(0.2f + 0.6f * u(rng), 0.5f, 0.8f - 0.5f * fx)});
        }
    return pts;
}

/// Oriented VPLs on a square area light above the floor: a smooth lighting case.
std::vector<Vpl> AreaLight(int n, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<Vpl> lights(n);
    for (Vpl &l : lights) {
        l.type = VplType::Oriented;
        l.p = {0.2f + 0.6f * u(rng), 0.2f + 0.6f * u(rng), 1.2f};
        l.n = {0, 0, -1};
        l.intensity = RGB(1.f, 0.9f, 0.7f) * (4.f / float(n));
    }
    return lights;
}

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

TEST(Mrcs, ExactMatchesDirectLoop) {
    std::vector<ShadingPoint> pts = MakePoints(12, 1);
    std::vector<Vpl> lights = MakeLights(200, true, 2);
    SphereVisibility vis = MakeOccluder();
    MrcsOptions o;
    o.clampDistance2 = 0.01f;
    MrcsStats st;
    std::vector<RGB> L = ShadeDiffuseExact(pts, lights, vis, o, &st);
    EXPECT_GT(st.shadowRays, 0);
    for (size_t i = 0; i < pts.size(); ++i) {
        RGB e = DirectIrradiance(pts[i].p, pts[i].n, 1.f, lights, vis, 0.01f, o.rayEpsilon);
        RGB ref = pts[i].reflectance * e * float(std::numbers::inv_pi);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[i][c], ref[c], 1e-5 * ref[c] + 1e-9);
    }
}

TEST(Mrcs, ColumnsAtLeastLightsIsExact) {
    std::vector<ShadingPoint> pts = MakePoints(16, 3);
    std::vector<Vpl> lights = MakeLights(150, true, 4);
    SphereVisibility vis = MakeOccluder();
    MrcsOptions o;
    o.columns = 150;
    std::vector<RGB> a = ShadeDiffuseMrcs(pts, lights, vis, o);
    std::vector<RGB> b = ShadeDiffuseExact(pts, lights, vis, o);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
}

TEST(Mrcs, SmoothCaseSmallError) {
    std::vector<ShadingPoint> pts = MakePoints(48, 5);  // 2304 points
    std::vector<Vpl> lights = AreaLight(3000, 6);
    SphereVisibility vis = MakeOccluder();
    MrcsOptions o;
    o.rows = 100;
    o.columns = 100;
    MrcsStats st;
    std::vector<RGB> approx = ShadeDiffuseMrcs(pts, lights, vis, o, &st);
    std::vector<RGB> ref = ShadeDiffuseExact(pts, lights, vis, o);
    double err = RelativeRmse(approx, ref);
    std::printf("[ lights   ] MRCS smooth: %lld rows, %lld clusters, relative RMSE %.4f, %.1f rays/point"
                " (exact: %zu)\n",
                (long long)st.rows, (long long)st.clusters, err,
                double(st.shadowRays) / double(pts.size()), lights.size());
    EXPECT_EQ(st.rows, 100);
    EXPECT_LE(st.clusters, 100);
    EXPECT_LT(err, 0.03);
}

TEST(Mrcs, ErrorFallsWithColumnsOnRandomVpls) {
    std::vector<ShadingPoint> pts = MakePoints(40, 7);
    std::vector<Vpl> lights = MakeLights(600, true, 8);
    SphereVisibility vis = MakeOccluder();
    std::vector<RGB> ref = ShadeDiffuseExact(pts, lights, vis, MrcsOptions{});
    double previous = 1e30;
    for (int c : {10, 40, 160}) {
        double err = 0;
        for (uint64_t seed = 0; seed < 3; ++seed) {
            MrcsOptions o;
            o.columns = c;
            o.seed = seed;
            err += RelativeRmse(ShadeDiffuseMrcs(pts, lights, vis, o), ref) / 3;
        }
        std::printf("[ lights   ] MRCS random VPLs, %3d clusters: relative RMSE %.4f\n", c, err);
        EXPECT_LT(err, 0.8 * previous);
        previous = err;
    }
}

TEST(Mrcs, UnbiasedWithScalarWeights) {
    std::vector<ShadingPoint> pts = MakePoints(6, 9);
    std::vector<Vpl> lights = MakeLights(200, true, 10);
    SphereVisibility vis = MakeOccluder();
    std::vector<RGB> ref = ShadeDiffuseExact(pts, lights, vis, MrcsOptions{});
    const int seeds = 400;
    std::vector<double> sum(3 * pts.size(), 0), sum2(3 * pts.size(), 0);
    for (int seed = 0; seed < seeds; ++seed) {
        MrcsOptions o;
        o.rows = 12;
        o.columns = 9;
        o.perChannelWeights = false;
        o.seed = uint64_t(seed);
        std::vector<RGB> L = ShadeDiffuseMrcs(pts, lights, vis, o);
        for (size_t i = 0; i < L.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                sum[3 * i + c] += L[i][c];
                sum2[3 * i + c] += double(L[i][c]) * L[i][c];
            }
    }
    int outside = 0;
    for (size_t k = 0; k < sum.size(); ++k) {
        double mean = sum[k] / seeds;
        double se = std::sqrt(std::max(0.0, sum2[k] / seeds - mean * mean) / seeds);
        double truth = ref[k / 3][int(k % 3)];
        outside += std::abs(mean - truth) > 3 * se + 1e-6 * truth;
    }
    EXPECT_LE(outside, int(sum.size() / 50) + 1);
}

TEST(Mrcs, DeterministicAcrossThreadCounts) {
    std::vector<ShadingPoint> pts = MakePoints(24, 11);
    std::vector<Vpl> lights = MakeLights(400, true, 12);
    SphereVisibility vis = MakeOccluder();
    MrcsOptions o;
    o.rows = 50;
    o.columns = 60;
    o.seed = 5;
    auto run = [&](int threads) {
        std::vector<RGB> out;
        tbb::task_arena arena(threads);
        arena.execute([&] { out = ShadeDiffuseMrcs(pts, lights, vis, o); });
        return out;
    };
    std::vector<RGB> a = run(1), b = run(2);
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i], b[i]);
        EXPECT_TRUE(IsFinite(a[i]));
    }
}

TEST(Mrcs, EdgeCasesAndBadOptions) {
    SphereVisibility vis({});
    std::vector<ShadingPoint> pts = MakePoints(4, 13);
    EXPECT_EQ(ShadeDiffuseMrcs({}, MakeLights(5, true, 1), vis, MrcsOptions{}).size(), 0u);
    std::vector<RGB> dark = ShadeDiffuseMrcs(pts, {}, vis, MrcsOptions{});
    ASSERT_EQ(dark.size(), pts.size());
    for (RGB c : dark) EXPECT_TRUE(IsBlack(c));
    // All lights below the floor: every column is zero; the result is black, not NaN.
    std::vector<Vpl> below = MakeLights(50, true, 14);
    for (Vpl &l : below) {
        l.type = VplType::Directional;
        l.p = Normalize(Vec3f(0.1f, 0.2f, -1.f));
    }
    MrcsOptions few;
    few.columns = 4;
    for (RGB c : ShadeDiffuseMrcs(pts, below, vis, few)) EXPECT_TRUE(IsBlack(c));
    MrcsOptions bad;
    bad.columns = 0;
    EXPECT_THROW(ShadeDiffuseMrcs(pts, below, vis, bad), std::invalid_argument);
    bad = {};
    bad.samplingFraction = 1.5f;
    std::string why;
    EXPECT_FALSE(bad.IsValid(&why));
}

// ---- interleaved shading (ShadingGroups) ------------------------------------------------------

namespace {

/// `spp` jittered points per pixel of a res x res grid over the curved floor, grouped by pixel
/// (as the image loop hands them over), weights 1/spp.
struct PixelPoints {
    std::vector<ShadingPoint> points;
    std::vector<uint32_t> offsets{0};
    std::vector<float> weights;
    ShadingGroups Groups() const { return {offsets, weights}; }
};

PixelPoints MakePixelPoints(int res, int spp, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    PixelPoints out;
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            for (int s = 0; s < spp; ++s) {
                float fx = (x + u(rng)) / res, fy = (y + u(rng)) / res;
                float z = 0.1f * std::sin(3 * fx) * std::cos(2 * fy);
                float hx = 0.3f * std::cos(3 * fx) * std::cos(2 * fy);
                float hy = -0.2f * std::sin(3 * fx) * std::sin(2 * fy);
                out.points.push_back({{fx, fy, z}, Normalize(Vec3f(-hx, -hy, 1)),
                                      RGB(0.3f + 0.4f * fx, 0.5f, 0.8f - 0.5f * fy)});
                out.weights.push_back(1.f / float(spp));
            }
            out.offsets.push_back(uint32_t(out.points.size()));
        }
    return out;
}

/// Weighted sum per group.
std::vector<RGB> GroupSums(const PixelPoints &pp, const std::vector<RGB> &L) {
    std::vector<RGB> out;
    for (size_t g = 0; g + 1 < pp.offsets.size(); ++g) {
        double s[3] = {0, 0, 0};
        for (uint32_t k = pp.offsets[g]; k < pp.offsets[g + 1]; ++k)
            for (int c = 0; c < 3; ++c) s[c] += double(L[k][c]) * pp.weights[k];
        out.push_back(RGB(float(s[0]), float(s[1]), float(s[2])));
    }
    return out;
}

}  // namespace

TEST(MrcsInterleaved, IdenticalPointsGiveTheMrcsValue) {
    // A group of copies of one point: its weighted sum holds every cluster once, so it equals
    // the per-point MRCS value (same rows, clusters and representatives) times the group weight.
    std::vector<ShadingPoint> base = MakePoints(10, 21);
    std::vector<Vpl> lights = MakeLights(500, true, 22);
    SphereVisibility vis = MakeOccluder();
    PixelPoints pp;
    const float w[5] = {0.1f, 0.3f, 0.05f, 0.25f, 0.3f};  // unequal, as mirror points
    for (const ShadingPoint &sp : base) {
        for (float wk : w) {
            pp.points.push_back(sp);
            pp.weights.push_back(wk);
        }
        pp.offsets.push_back(uint32_t(pp.points.size()));
    }
    MrcsOptions o;
    o.rows = 40;
    o.columns = 50;
    o.seed = 3;
    MrcsStats st;
    std::vector<RGB> inter = ShadeDiffuseMrcsInterleaved(pp.points, pp.Groups(), lights, vis, o, &st);
    std::vector<RGB> full = ShadeDiffuseMrcs(pp.points, lights, vis, o);
    std::vector<RGB> sums = GroupSums(pp, inter);
    EXPECT_EQ(st.clusters, 50);
    // Each group costs at most one ray per cluster (plus the reduced matrix).
    EXPECT_LE(st.shadowRays, int64_t(o.rows) * int64_t(lights.size()) + int64_t(base.size()) * 50);
    for (size_t g = 0; g < base.size(); ++g)
        for (int c = 0; c < 3; ++c) {
            double ref = double(full[5 * g][c]) * 1.0;  // weights sum to 1
            EXPECT_NEAR(sums[g][c], ref, 1e-5 * ref + 1e-9) << "group " << g;
        }
}

TEST(MrcsInterleaved, UnbiasedPerPointWithEveryLight) {
    // columns >= #lights: every light is a cluster; each is evaluated at one point per group,
    // chosen at random: the per-point result must average to the exact radiance.
    PixelPoints pp = MakePixelPoints(3, 4, 23);
    pp.weights = {0.1f, 0.2f, 0.3f, 0.4f, 0.25f, 0.25f, 0.25f, 0.25f, 0.7f, 0.1f, 0.1f, 0.1f,
                  0.25f, 0.25f, 0.25f, 0.25f, 0.5f, 0.5f, 0.5f, 0.5f, 0.25f, 0.25f, 0.25f, 0.25f,
                  0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f};
    std::vector<Vpl> lights = MakeLights(60, true, 24);
    SphereVisibility vis = MakeOccluder();
    std::vector<RGB> ref = ShadeDiffuseExact(pp.points, lights, vis, MrcsOptions{});
    const int seeds = 400;
    std::vector<double> sum(3 * pp.points.size(), 0), sum2(sum.size(), 0);
    for (int seed = 0; seed < seeds; ++seed) {
        MrcsOptions o;
        o.columns = 60;
        o.seed = uint64_t(seed);
        std::vector<RGB> L = ShadeDiffuseMrcsInterleaved(pp.points, pp.Groups(), lights, vis, o);
        for (size_t i = 0; i < L.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                sum[3 * i + c] += L[i][c];
                sum2[3 * i + c] += double(L[i][c]) * L[i][c];
            }
    }
    int outside = 0;
    for (size_t k = 0; k < sum.size(); ++k) {
        double mean = sum[k] / seeds;
        double se = std::sqrt(std::max(0.0, sum2[k] / seeds - mean * mean) / seeds);
        double truth = ref[k / 3][int(k % 3)];
        outside += std::abs(mean - truth) > 3 * se + 1e-6 * truth;
    }
    EXPECT_LE(outside, int(sum.size() / 50) + 1);
}

TEST(MrcsInterleaved, PixelErrorCloseToPerSampleAtAFractionOfTheRays) {
    // 16 samples per pixel: the pixel values of interleaved MRCS stay close to those of MRCS
    // evaluated at every sample, both against the exact pixel values, for ~1/16 of the rays.
    PixelPoints pp = MakePixelPoints(18, 16, 25);
    std::vector<Vpl> lights = MakeLights(800, true, 26);
    SphereVisibility vis = MakeOccluder();
    std::vector<RGB> ref = GroupSums(pp, ShadeDiffuseExact(pp.points, lights, vis, MrcsOptions{}));
    MrcsOptions o;
    o.rows = 100;
    o.columns = 100;
    o.seed = 1;
    MrcsStats si, sf;
    std::vector<RGB> inter = GroupSums(pp, ShadeDiffuseMrcsInterleaved(pp.points, pp.Groups(), lights,
                                                                       vis, o, &si));
    std::vector<RGB> full = GroupSums(pp, ShadeDiffuseMrcs(pp.points, lights, vis, o, &sf));
    double ei = RelativeRmse(inter, ref), ef = RelativeRmse(full, ref);
    auto perSample = [&](const MrcsStats &s) {
        return double(s.shadowRays - s.reducedMatrixRays) / double(pp.points.size());
    };
    std::printf("[ lights   ] MRCS per pixel (16 spp): per-sample RMSE/mean %.4f, %.1f rays/sample; "
                "interleaved %.4f, %.1f rays/sample (+ %lld for the reduced matrix)\n",
                ef, perSample(sf), ei, perSample(si), (long long)si.reducedMatrixRays);
    EXPECT_LT(ei, 1.5 * ef + 0.01);
    EXPECT_EQ(si.reducedMatrixRays, sf.reducedMatrixRays);
    EXPECT_LT((si.shadowRays - si.reducedMatrixRays) * 12, sf.shadowRays - sf.reducedMatrixRays);
}

TEST(MrcsInterleaved, DeterministicAcrossThreadCounts) {
    PixelPoints pp = MakePixelPoints(20, 5, 27);  // 400 groups: several blocks
    std::vector<Vpl> lights = MakeLights(300, true, 28);
    SphereVisibility vis = MakeOccluder();
    MrcsOptions o;
    o.rows = 30;
    o.columns = 40;
    o.seed = 9;
    auto run = [&](int threads) {
        std::vector<RGB> out;
        tbb::task_arena arena(threads);
        arena.execute([&] { out = ShadeDiffuseMrcsInterleaved(pp.points, pp.Groups(), lights, vis, o); });
        return out;
    };
    std::vector<RGB> a = run(1), b = run(2);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i], b[i]);
        EXPECT_TRUE(IsFinite(a[i]));
    }
}

TEST(MrcsInterleaved, BadGroupsAndEdgeCases) {
    PixelPoints pp = MakePixelPoints(2, 3, 29);
    std::vector<Vpl> lights = MakeLights(20, true, 30);
    SphereVisibility vis({});
    MrcsOptions o;
    std::vector<uint32_t> offsets = {0, 3, 2, 12};
    EXPECT_THROW(ShadeDiffuseMrcsInterleaved(pp.points, {offsets, {}}, lights, vis, o),
                 std::invalid_argument);
    offsets = {0, 6};
    EXPECT_THROW(ShadeDiffuseMrcsInterleaved(pp.points, {offsets, {}}, lights, vis, o),
                 std::invalid_argument);
    std::vector<float> w(pp.points.size(), 1.f);
    w[4] = 0;
    EXPECT_THROW(ShadeDiffuseMrcsInterleaved(pp.points, {pp.offsets, w}, lights, vis, o),
                 std::invalid_argument);
    // Empty groups are allowed; no weights means all 1; no lights: black.
    offsets = {0, 0, 6, 6, 12};
    std::vector<RGB> L = ShadeDiffuseMrcsInterleaved(pp.points, {offsets, {}}, lights, vis, o);
    ASSERT_EQ(L.size(), pp.points.size());
    for (RGB c : L) EXPECT_TRUE(IsFinite(c));
    for (RGB c : ShadeDiffuseMrcsInterleaved(pp.points, pp.Groups(), {}, vis, o)) EXPECT_TRUE(IsBlack(c));
    std::vector<uint32_t> none = {0};
    EXPECT_EQ(ShadeDiffuseMrcsInterleaved({}, {none, {}}, lights, vis, o).size(), 0u);
}

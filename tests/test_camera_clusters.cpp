// Camera clusters (paper Sec. 4.1: "the same method used in LightSlice"): a partition of the
// camera samples, split by object, with tight boxes and ~count clusters.
#include <dms/sampling/camera_clusters.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

using namespace dms;

namespace {

std::vector<CameraSample> RandomSamples(int n, int objects, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    std::vector<CameraSample> s(n);
    for (int i = 0; i < n; ++i) {
        Vec3f d{u(rng), u(rng), u(rng)};
        while (LengthSquared(d) < 1e-4f) d = Vec3f{u(rng), u(rng), u(rng)};
        d = Normalize(d);
        uint32_t obj = uint32_t(i % objects);
        s[i].p = d + Vec3f(3.f * obj, 0, 0);  // unit spheres side by side (overlapping boxes)
        s[i].n = d;
        s[i].wo = d;
        s[i].object = obj;
    }
    return s;
}

}  // namespace

TEST(CameraClusters, PartitionTightBoxesOneObjectEach) {
    auto samples = RandomSamples(5000, 3, 1);
    CameraClusterOptions opt;
    opt.count = 200;
    CameraClusters cc = BuildCameraClusters(samples, opt);
    ASSERT_EQ(cc.order.size(), samples.size());
    std::set<uint32_t> seen(cc.order.begin(), cc.order.end());
    EXPECT_EQ(seen.size(), samples.size());  // a permutation
    uint32_t expectBegin = 0;
    const uint32_t maxLeaf = (5000 + 199) / 200;
    for (const CameraCluster &c : cc.clusters) {
        EXPECT_EQ(c.begin, expectBegin);
        expectBegin = c.end;
        ASSERT_GT(c.size(), 0u);
        EXPECT_LE(c.size(), maxLeaf);
        Bounds3f b;
        for (uint32_t k = c.begin; k < c.end; ++k) {
            const CameraSample &s = samples[cc.order[k]];
            EXPECT_EQ(s.object, c.object);
            b.Extend(s.p);
        }
        EXPECT_EQ(b.pMin, c.bounds.pMin);
        EXPECT_EQ(b.pMax, c.bounds.pMax);
        EXPECT_EQ(c.centre, c.bounds.Centroid());
    }
    EXPECT_EQ(expectBegin, samples.size());
    // Centre splits give roughly, and at least, the requested count.
    EXPECT_GE(cc.clusters.size(), 200u);
    EXPECT_LE(cc.clusters.size(), 800u);
    // bbox of the positions: x in [-1, 7], y, z in [-1, 1].
    EXPECT_NEAR(cc.normalScale, (8.f + 2.f + 2.f) / 3.f / 8.f, 0.01f);
}

TEST(CameraClusters, NormalsSeparateCoincidentPositions) {
    // Two sheets at the same place with opposite normals (a thin wall seen from both sides)
    // must never share a cluster.
    std::vector<CameraSample> s;
    for (int i = 0; i < 400; ++i) {
        CameraSample c;
        c.p = Vec3f(float(i % 20) * 0.05f, float(i / 20) * 0.05f, 0);
        c.n = (i % 2) ? Vec3f(0, 0, 1) : Vec3f(0, 0, -1);
        s.push_back(c);
    }
    CameraClusterOptions opt;
    opt.count = 20;
    opt.normalScale = 1;  // normal extent 2 > position extent 0.95: the first split is by normal
    CameraClusters cc = BuildCameraClusters(s, opt);
    for (const CameraCluster &c : cc.clusters) {
        float nz = s[cc.order[c.begin]].n.z;
        for (uint32_t k = c.begin; k < c.end; ++k) EXPECT_EQ(s[cc.order[k]].n.z, nz);
        EXPECT_NEAR(std::abs(c.meanNormal.z), 1.f, 1e-6f);
    }
}

TEST(CameraClusters, EdgeCasesAndErrors) {
    EXPECT_TRUE(BuildCameraClusters({}, {}).clusters.empty());
    // All samples identical: one cluster even though count asks for more.
    std::vector<CameraSample> same(50);
    for (auto &c : same) c.n = Vec3f(0, 0, 1);
    CameraClusterOptions opt;
    opt.count = 10;
    EXPECT_EQ(BuildCameraClusters(same, opt).clusters.size(), 1u);
    opt.count = 0;
    EXPECT_THROW(BuildCameraClusters(same, opt), std::invalid_argument);
    opt.count = 10;
    same[3].p.x = NAN;
    EXPECT_THROW(BuildCameraClusters(same, opt), std::invalid_argument);
    std::string why;
    CameraClusterOptions bad;
    bad.normalScale = -1;
    EXPECT_FALSE(bad.IsValid(&why));
    EXPECT_FALSE(why.empty());
}

TEST(CameraClusters, DeterministicAndCountOne) {
    auto samples = RandomSamples(3000, 2, 7);
    CameraClusters a = BuildCameraClusters(samples), b = BuildCameraClusters(samples);
    EXPECT_EQ(a.order, b.order);
    CameraClusterOptions opt;
    opt.count = 1;
    // count 1 still splits by object.
    EXPECT_EQ(BuildCameraClusters(samples, opt).clusters.size(), 2u);
}

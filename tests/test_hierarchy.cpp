// Tests of the surface-sample hierarchy (dms/sampling/sample_hierarchy.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <set>

#include <tbb/task_arena.h>

#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>

#include "samples_test_meshes.h"

namespace dms {
namespace {

/// Two spheres (object 0 larger) and an empty object 2.
SurfaceSampleSet MakeSet() {
    test::OwnedMesh a = test::MakeIcosphere(4, 1.f, {0, 0, 0});
    test::OwnedMesh b = test::MakeIcosphere(3, 0.5f, {3, 0, 0});
    SurfaceSamplerOptions o;
    o.seed = 5;
    SurfaceSampleSet set;
    set.objects.resize(3);
    std::vector<SurfaceSample> sa = SampleMeshPoissonDisk(a.View(), 0.02f, 0, o);
    std::vector<SurfaceSample> sb = SampleMeshPoissonDisk(b.View(), 0.02f, 1, o);
    set.objects[0] = {0, uint32_t(sa.size()), 0.02f, 0, false};
    set.objects[1] = {uint32_t(sa.size()), uint32_t(sb.size()), 0.02f, 0, false};
    set.objects[2] = {uint32_t(sa.size() + sb.size()), 0, 0, 0, false};
    set.samples = sa;
    set.samples.insert(set.samples.end(), sb.begin(), sb.end());
    return set;
}

std::vector<RGB> RandomIrradiance(size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<RGB> e(n);
    for (RGB &x : e) x = RGB(u(rng), u(rng), 0.5f * u(rng));
    return e;
}

TEST(SampleHierarchy, StructureInvariants) {
    SurfaceSampleSet set = MakeSet();
    const std::vector<SurfaceSample> before = set.samples;
    SampleHierarchyOptions opt;
    opt.maxLeafSize = 4;
    SampleHierarchy h = SampleHierarchy::Build(&set, opt);
    ASSERT_EQ(h.Roots().size(), 3u);
    EXPECT_EQ(h.Root(2), SampleHierarchy::kNoNode);
    // Permutation: a bijection that maps the new order to the old one, within objects.
    std::vector<uint32_t> perm(h.Permutation().begin(), h.Permutation().end());
    ASSERT_EQ(perm.size(), before.size());
    for (size_t i = 0; i < perm.size(); ++i) {
        EXPECT_EQ(0, std::memcmp(&set.samples[i], &before[perm[i]], sizeof(SurfaceSample)));
        EXPECT_EQ(set.samples[i].object, before[i].object);  // object ranges unchanged
    }
    std::sort(perm.begin(), perm.end());
    for (size_t i = 0; i < perm.size(); ++i) ASSERT_EQ(perm[i], i);

    for (uint32_t k = 0; k < 2; ++k) {
        const SampleNode &root = h.Node(h.Root(k));
        EXPECT_EQ(root.first, set.objects[k].first);
        EXPECT_EQ(root.count, set.objects[k].count);
    }
    size_t leaves = 0;
    for (uint32_t i = 0; i < h.Nodes().size(); ++i) {
        const SampleNode &n = h.Node(i);
        ASSERT_GE(n.count, 1u);
        double area = 0;
        for (uint32_t j = n.first; j < n.first + n.count; ++j) {
            EXPECT_TRUE(n.bounds.Inside(set.samples[j].p));
            EXPECT_EQ(set.samples[j].object, set.samples[n.first].object);
            area += set.samples[j].area;
        }
        EXPECT_NEAR(n.area, area, 1e-5 * area);
        if (n.IsLeaf()) {
            ++leaves;
            EXPECT_LE(n.count, 4u);
            continue;
        }
        const SampleNode &l = h.Node(h.LeftChild(i)), &r = h.Node(h.RightChild(i));
        EXPECT_EQ(l.first, n.first);
        EXPECT_EQ(r.first, l.first + l.count);
        EXPECT_EQ(l.count + r.count, n.count);
        EXPECT_LE(std::max(l.count, r.count) - std::min(l.count, r.count), 1u);  // median split
        Bounds3f u = Union(l.bounds, r.bounds);
        EXPECT_EQ(u.pMin, n.bounds.pMin);
        EXPECT_EQ(u.pMax, n.bounds.pMax);
    }
    EXPECT_GE(leaves, set.size() / 4);
    EXPECT_EQ(h.Nodes().size(), 2 * leaves - 2);  // two binary trees
    EXPECT_THROW(SampleHierarchy::Build(&set, SampleHierarchyOptions{0}), std::invalid_argument);
    // No gather data before the first Refit (pass 1 holds only the 40-byte nodes).
    EXPECT_FALSE(h.IsRefit());
    EXPECT_TRUE(h.GatherNodes().empty());
}

// The layout the memory budget counts on (docs/integrator.md, "Pass-1 memory"): pass 1 holds
// 40 bytes a node, the gather's 40 more exist from Refit on; without keepPermutation nothing
// per sample is kept, and the tree is the same.
TEST(SampleHierarchy, NodeSizesAndOptionalPermutation) {
    EXPECT_EQ(sizeof(SampleNode), 40u);
    EXPECT_EQ(sizeof(GatherNode), 40u);
    SurfaceSampleSet a = MakeSet(), b = MakeSet();
    SampleHierarchyOptions noPerm;
    noPerm.keepPermutation = false;
    SampleHierarchy ha = SampleHierarchy::Build(&a), hb = SampleHierarchy::Build(&b, noPerm);
    EXPECT_EQ(ha.Permutation().size(), a.size());
    EXPECT_TRUE(hb.Permutation().empty());
    EXPECT_EQ(hb.NumSamples(), b.size());
    ASSERT_EQ(ha.Nodes().size(), hb.Nodes().size());
    EXPECT_EQ(0, std::memcmp(ha.Nodes().data(), hb.Nodes().data(), ha.Nodes().size() * sizeof(SampleNode)));
    EXPECT_EQ(0, std::memcmp(a.samples.data(), b.samples.data(), a.size() * sizeof(SurfaceSample)));
    hb.Refit(b.samples, RandomIrradiance(b.size(), 2));
    EXPECT_TRUE(hb.IsRefit());
    EXPECT_EQ(hb.GatherNodes().size(), hb.Nodes().size());
}

TEST(SampleHierarchy, MedianSplitIsAlongLongestAxis) {
    // Samples on a long thin strip: the root must split along x at the median.
    test::OwnedMesh m = test::MakeSquare(1.f, 4);
    for (Vec3f &p : m.positions) p.y *= 0.1f;
    SurfaceSampleSet set;
    set.samples = SampleMeshPoissonDisk(m.View(), 0.01f, 0, {});
    set.objects = {{0, uint32_t(set.size()), 0.01f, 0, false}};
    SampleHierarchy h = SampleHierarchy::Build(&set);
    const SampleNode &root = h.Node(0), &l = h.Node(1), &r = h.Node(root.right);
    EXPECT_LE(l.bounds.pMax.x, r.bounds.pMin.x);
    EXPECT_NEAR(l.bounds.pMax.x, 0.f, 0.02f);
}

TEST(SampleHierarchy, RefitFluxAndRepresentativePosition) {
    SurfaceSampleSet set = MakeSet();
    SampleHierarchy h = SampleHierarchy::Build(&set);
    std::vector<RGB> e = RandomIrradiance(set.size(), 1);
    h.Refit(set.samples, e);
    for (uint32_t i = 0; i < h.Nodes().size(); i += 7) {
        const SampleNode &n = h.Node(i);
        const GatherNode &g = h.Gather(i);
        double f[3] = {0, 0, 0}, w = 0, p[3] = {0, 0, 0};
        for (uint32_t j = n.first; j < n.first + n.count; ++j) {
            RGB ea = e[j] * set.samples[j].area;
            for (int c = 0; c < 3; ++c) f[c] += ea[c];
            double lw = Luminance(ea);
            w += lw;
            for (int c = 0; c < 3; ++c) p[c] += lw * set.samples[j].p[c];
        }
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(g.flux[c], f[c], 1e-5 * f[c] + 1e-12);
            EXPECT_NEAR(g.p[c], p[c] / w, 1e-5);
        }
    }
    // Root flux = sum over the object.
    double total = 0;
    for (uint32_t j = 0; j < set.objects[0].count; ++j) total += e[j].r * set.samples[j].area;
    EXPECT_NEAR(h.Gather(h.Root(0)).flux.r, total, 1e-5 * total);

    // Irradiance concentrated on one sample: P of its ancestors is that sample.
    std::vector<RGB> spot(set.size(), RGB());
    spot[123] = RGB(1.f);
    h.Refit(set.samples, spot);
    EXPECT_EQ(h.Gather(h.Root(0)).p, set.samples[123].p);

    // All dark: P is the area-weighted centroid (sphere centre, approximately), flux 0.
    std::vector<RGB> dark(set.size(), RGB());
    h.Refit(set.samples, dark);
    const GatherNode &root = h.Gather(h.Root(0));
    EXPECT_TRUE(IsBlack(root.flux));
    EXPECT_LT(Length(root.p), 0.01f);
    EXPECT_NEAR(Length(h.Gather(h.Root(1)).p - Vec3f(3, 0, 0)), 0.f, 0.01f);
    EXPECT_THROW(h.Refit(set.samples, std::span<const RGB>(dark).subspan(1)), std::invalid_argument);
}

TEST(SampleHierarchy, DeterministicAcrossThreadCounts) {
    std::vector<SampleNode> nodes[2];
    std::vector<GatherNode> gather[2];
    std::vector<SurfaceSample> samples[2];
    for (int t = 0; t < 2; ++t) {
        tbb::task_arena arena(t + 1);
        arena.execute([&] {
            SurfaceSampleSet set = MakeSet();
            SampleHierarchy h = SampleHierarchy::Build(&set);
            h.Refit(set.samples, RandomIrradiance(set.size(), 3));
            nodes[t].assign(h.Nodes().begin(), h.Nodes().end());
            gather[t].assign(h.GatherNodes().begin(), h.GatherNodes().end());
            samples[t] = set.samples;
        });
    }
    ASSERT_EQ(nodes[0].size(), nodes[1].size());
    EXPECT_EQ(0, std::memcmp(nodes[0].data(), nodes[1].data(), nodes[0].size() * sizeof(SampleNode)));
    ASSERT_EQ(gather[0].size(), nodes[0].size());
    ASSERT_EQ(gather[1].size(), nodes[1].size());
    EXPECT_EQ(0, std::memcmp(gather[0].data(), gather[1].data(), gather[0].size() * sizeof(GatherNode)));
    EXPECT_EQ(0, std::memcmp(samples[0].data(), samples[1].data(), samples[0].size() * sizeof(SurfaceSample)));
}

// Every node's normal cone (mean normal n, coneCos) holds the normal of every sample below it,
// after a dark Refit (area-weighted axes) and after one that moves the axes (the oriented
// kernel's bounds rely on it); on a sphere the cones of small nodes are narrow (the bound gains
// from them).
TEST(SampleHierarchy, NormalConesHoldEverySampleNormal) {
    SurfaceSampleSet set = MakeSet();
    SampleHierarchy h = SampleHierarchy::Build(&set);
    for (int pass = 0; pass < 2; ++pass) {
        h.Refit(set.samples, pass == 0 ? std::vector<RGB>(set.size(), RGB()) : RandomIrradiance(set.size(), 9));
        int narrow = 0, leaves = 0;
        for (uint32_t i = 0; i < h.Nodes().size(); ++i) {
            const SampleNode &nd = h.Node(i);
            const GatherNode &n = h.Gather(i);
            ASSERT_GE(n.coneCos, -1.f);
            ASSERT_LE(n.coneCos, 1.f);
            for (uint32_t j = nd.first; j < nd.first + nd.count; ++j) {
                const Vec3f &m = set.samples[j].n;
                const double d = double(n.n.x) * m.x + double(n.n.y) * m.y + double(n.n.z) * m.z;
                const double len = std::sqrt(double(m.x) * m.x + double(m.y) * m.y + double(m.z) * m.z);
                ASSERT_GE(d / len, double(n.coneCos)) << "pass " << pass;
            }
            if (nd.IsLeaf()) {
                ++leaves;
                if (n.coneCos > 0.99f) ++narrow;
            }
        }
        EXPECT_GT(narrow, leaves * 9 / 10);
        // The root of a closed sphere sees every direction.
        EXPECT_EQ(h.Gather(h.Root(0)).coneCos, -1.f);
    }
}

TEST(SampleHierarchy, SurfaceClustersAreACutOfLargestExtents) {
    SurfaceSampleSet set = MakeSet();
    SampleHierarchy h = SampleHierarchy::Build(&set);
    for (int count : {2, 3, 64, 1000, 4096}) {
        std::vector<uint32_t> cut = h.SurfaceClusters(count);
        EXPECT_EQ(cut.size(), size_t(count));
        // Partition: sorted by node, the ranges tile both objects' samples exactly.
        uint32_t next = 0;
        for (uint32_t n : cut) {
            EXPECT_EQ(h.Node(n).first, next) << "count " << count;
            next = h.Node(n).first + h.Node(n).count;
        }
        EXPECT_EQ(next, set.size());
        // Greedy by extent: every split (ancestor) node is at least as large as any internal cut node.
        std::set<uint32_t> inCut(cut.begin(), cut.end());
        float maxInternal = 0;
        for (uint32_t n : cut)
            if (!h.Node(n).IsLeaf()) maxInternal = std::max(maxInternal, h.Node(n).Extent());
        for (uint32_t n : cut) {
            // Walk down from the root of n's object to n; every node on the way was split.
            uint32_t obj = set.samples[h.Node(n).first].object;
            uint32_t cur = h.Root(obj);
            while (cur != n) {
                EXPECT_GE(h.Node(cur).Extent(), maxInternal);
                const SampleNode &c = h.Node(cur);
                cur = h.Node(cur + 1).first + h.Node(cur + 1).count > h.Node(n).first ? cur + 1 : c.right;
            }
        }
    }
    // Fewer than the number of objects: the roots.
    std::vector<uint32_t> roots = h.SurfaceClusters(1);
    EXPECT_EQ(roots, (std::vector<uint32_t>{h.Root(0), h.Root(1)}));
    // More than the leaves: every leaf.
    size_t leaves = 0;
    for (const SampleNode &n : h.Nodes()) leaves += n.IsLeaf();
    EXPECT_EQ(h.SurfaceClusters(int(set.size())).size(), leaves);
}

}  // namespace
}  // namespace dms

// Sample hierarchy: per-object median-split BVH over surface samples (dms/sampling/sample_hierarchy.h).
#include <dms/sampling/sample_hierarchy.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <queue>
#include <span>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

namespace dms {
namespace {

constexpr uint32_t kParallelThreshold = 8192;

struct Item {
    Vec3f p;
    uint32_t index;  ///< index before the build
};

Bounds3f ItemBounds(const Item *b, const Item *e) {
    Bounds3f box;
    for (const Item *i = b; i != e; ++i) box.Extend(i->p);
    return box;
}

/// Reorders items[b, e) recursively: median split along the longest axis of the range's box.
/// The resulting order is a function of the input alone (no dependence on scheduling).
void Partition(Item *b, Item *e, uint32_t leafSize) {
    size_t n = size_t(e - b);
    if (n <= leafSize) return;
    int axis = ItemBounds(b, e).MaxDimension();
    Item *mid = b + n / 2;
    std::nth_element(b, mid, e, [axis](const Item &x, const Item &y) {
        return x.p[axis] < y.p[axis] || (x.p[axis] == y.p[axis] && x.index < y.index);
    });
    if (n > kParallelThreshold)
        tbb::parallel_invoke([&] { Partition(b, mid, leafSize); }, [&] { Partition(mid, e, leafSize); });
    else {
        Partition(b, mid, leafSize);
        Partition(mid, e, leafSize);
    }
}

/// Nodes of the tree over `count` samples (same split rule as Partition and EmitNodes), so that
/// the node array is allocated once at its exact size.
size_t CountNodes(uint32_t count, uint32_t leafSize) {
    if (count <= leafSize) return 1;
    const uint32_t nl = count / 2;
    return 1 + CountNodes(nl, leafSize) + CountNodes(count - nl, leafSize);
}

/// Creates the nodes of range [first, first + count) depth first (same split rule as Partition):
/// boxes, areas, ranges. `nodes` must have the capacity for every node (no reallocation:
/// references to children stay valid).
uint32_t EmitNodes(const std::vector<SurfaceSample> &s, uint32_t first, uint32_t count,
                   uint32_t leafSize, std::vector<SampleNode> *nodes) {
    uint32_t me = uint32_t(nodes->size());
    nodes->emplace_back();
    SampleNode node;
    node.first = first;
    node.count = count;
    if (count <= leafSize) {
        double area = 0;
        for (uint32_t i = first; i < first + count; ++i) {
            node.bounds.Extend(s[i].p);
            area += s[i].area;
        }
        node.area = float(area);
    } else {
        uint32_t nl = count / 2;
        uint32_t l = EmitNodes(s, first, nl, leafSize, nodes);
        uint32_t r = EmitNodes(s, first + nl, count - nl, leafSize, nodes);
        const SampleNode &L = (*nodes)[l], &R = (*nodes)[r];
        node.bounds = Union(L.bounds, R.bounds);
        node.area = L.area + R.area;
        node.right = r;
    }
    (*nodes)[me] = node;
    return me;
}

/// Reorders samples in place so that sample i becomes the old samples[order[i]] (a permutation),
/// following its cycles: one sample of scratch and one bit per sample instead of a second array.
void ApplyOrderInPlace(std::vector<SurfaceSample> &s, std::span<const uint32_t> order) {
    std::vector<bool> done(s.size(), false);
    for (size_t i = 0; i < s.size(); ++i) {
        if (done[i] || order[i] == i) continue;
        const SurfaceSample first = s[i];
        size_t j = i;
        while (order[j] != i) {
            s[j] = s[order[j]];
            done[j] = true;
            j = order[j];
        }
        s[j] = first;
        done[j] = true;
    }
}

struct Aggregate {
    RGB flux;
    double w = 0, wx = 0, wy = 0, wz = 0;  ///< luminance weight and weighted position
    double a = 0, ax = 0, ay = 0, az = 0;  ///< area and area-weighted position
    double wn[3] = {0, 0, 0}, an[3] = {0, 0, 0};  ///< luminance- and area-weighted normal sums
    void Add(const Aggregate &o) {
        flux += o.flux;
        w += o.w; wx += o.wx; wy += o.wy; wz += o.wz;
        a += o.a; ax += o.ax; ay += o.ay; az += o.az;
        for (int k = 0; k < 3; ++k) {
            wn[k] += o.wn[k];
            an[k] += o.an[k];
        }
    }
};

/// cos of a half angle rounded up by 1e-5 rad (covers the float rounding of the normals and of
/// the cosine), -1 from pi on.
float ConeCosOfAngle(double angle) {
    angle += 1e-5;
    if (angle >= std::numbers::pi) return -1.f;
    return std::nextafter(float(std::cos(angle)), -2.f);
}

/// The unit vector along a weighted normal sum; 0 if the sum (nearly) cancels.
Vec3f MeanNormal(const double n[3]) {
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0) || !std::isfinite(len)) return Vec3f(0.f, 0.f, 0.f);
    return Vec3f(float(n[0] / len), float(n[1] / len), float(n[2] / len));
}

/// The cone of a node around its mean normal n: leaves bound the angle to each sample normal,
/// inner nodes the angle to each child's axis plus the child's half angle (conservative, one
/// pass bottom-up). Angles are rounded up by a few float ulps; cos -1 when n or a child is 0.
float LeafConeCos(const SampleNode &node, const GatherNode &g, std::span<const SurfaceSample> s) {
    if (g.n.x == 0 && g.n.y == 0 && g.n.z == 0) return -1.f;
    double mn = 1;
    for (uint32_t j = node.first; j < node.first + node.count; ++j) {
        const Vec3f &m = s[j].n;
        const double len = std::sqrt(double(m.x) * m.x + double(m.y) * m.y + double(m.z) * m.z);
        if (!(len > 0)) return -1.f;
        mn = std::min(mn, (double(g.n.x) * m.x + double(g.n.y) * m.y + double(g.n.z) * m.z) / len);
    }
    return ConeCosOfAngle(std::acos(std::clamp(mn, -1.0, 1.0)));
}
float InnerConeCos(const GatherNode &node, const GatherNode &l, const GatherNode &r) {
    if (node.n.x == 0 && node.n.y == 0 && node.n.z == 0) return -1.f;
    double angle = 0;
    for (const GatherNode *c : {&l, &r}) {
        if (!(c->coneCos > -1)) return -1.f;
        const double d = double(node.n.x) * c->n.x + double(node.n.y) * c->n.y + double(node.n.z) * c->n.z;
        angle = std::max(angle, std::acos(std::clamp(d, -1.0, 1.0)) + std::acos(double(c->coneCos)));
    }
    return ConeCosOfAngle(angle);
}

}  // namespace

bool SampleHierarchyOptions::IsValid(std::string *why) const {
    if (maxLeafSize < 1) {
        if (why) *why = "SampleHierarchyOptions::maxLeafSize must be >= 1";
        return false;
    }
    return true;
}

SampleHierarchy SampleHierarchy::Build(SurfaceSampleSet *set, const SampleHierarchyOptions &options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    const uint32_t leaf = uint32_t(options.maxLeafSize);
    std::vector<SurfaceSample> &s = set->samples;
    for (size_t k = 0; k < set->objects.size(); ++k) {
        const ObjectSampleRange &o = set->objects[k];
        if (size_t(o.first) + o.count > s.size())
            throw std::invalid_argument("SampleHierarchy::Build: object range outside the sample array");
        for (uint32_t i = o.first; i < o.first + o.count; ++i)
            if (s[i].object != k)
                throw std::invalid_argument("SampleHierarchy::Build: sample " + std::to_string(i) +
                                            " is not in the range of its object");
    }
    SampleHierarchy h;
    h.numSamples = s.size();
    {
        // The split order, on positions and old indices (16 bytes a sample, freed before the
        // nodes exist); then the samples are permuted in place.
        std::vector<Item> items(s.size());
        tbb::parallel_for(tbb::blocked_range<size_t>(0, s.size(), 65536), [&](auto r) {
            for (size_t i = r.begin(); i < r.end(); ++i) items[i] = {s[i].p, uint32_t(i)};
        });
        for (const ObjectSampleRange &o : set->objects)
            Partition(items.data() + o.first, items.data() + o.first + o.count, leaf);
        h.permutation.resize(s.size());
        tbb::parallel_for(tbb::blocked_range<size_t>(0, s.size(), 65536), [&](auto r) {
            for (size_t i = r.begin(); i < r.end(); ++i) h.permutation[i] = items[i].index;
        });
    }
    ApplyOrderInPlace(s, h.permutation);
    if (!options.keepPermutation) std::vector<uint32_t>().swap(h.permutation);
    size_t nodeCount = 0;
    for (const ObjectSampleRange &o : set->objects)
        if (o.count > 0) nodeCount += CountNodes(o.count, leaf);
    h.nodes.reserve(nodeCount);
    h.roots.assign(set->objects.size(), kNoNode);
    for (size_t k = 0; k < set->objects.size(); ++k) {
        const ObjectSampleRange &o = set->objects[k];
        if (o.count > 0) h.roots[k] = EmitNodes(s, o.first, o.count, leaf, &h.nodes);
    }
    return h;
}

void SampleHierarchy::Refit(std::span<const SurfaceSample> samples, std::span<const RGB> irradiance) {
    if (samples.size() != numSamples || irradiance.size() != samples.size())
        throw std::invalid_argument("SampleHierarchy::Refit: " + std::to_string(irradiance.size()) +
                                    " irradiance values for " + std::to_string(samples.size()) +
                                    " samples; the hierarchy has " + std::to_string(numSamples));
    if (gather.size() != nodes.size()) gather.assign(nodes.size(), GatherNode{});
    auto refit = [&](auto &&self, uint32_t ni) -> Aggregate {
        const SampleNode &node = nodes[ni];
        GatherNode &g = gather[ni];
        Aggregate agg;
        if (node.IsLeaf()) {
            for (uint32_t i = node.first; i < node.first + node.count; ++i) {
                const SurfaceSample &x = samples[i];
                RGB ea = irradiance[i] * x.area;
                double w = std::max(0.f, Luminance(ea));
                agg.flux += ea;
                agg.w += w; agg.wx += w * x.p.x; agg.wy += w * x.p.y; agg.wz += w * x.p.z;
                agg.a += x.area; agg.ax += double(x.area) * x.p.x; agg.ay += double(x.area) * x.p.y;
                agg.az += double(x.area) * x.p.z;
                const double nn[3] = {x.n.x, x.n.y, x.n.z};
                for (int k = 0; k < 3; ++k) {
                    agg.wn[k] += w * nn[k];
                    agg.an[k] += double(x.area) * nn[k];
                }
            }
        } else {
            Aggregate l, r;
            if (node.count > kParallelThreshold)
                tbb::parallel_invoke([&] { l = self(self, ni + 1); }, [&] { r = self(self, node.right); });
            else {
                l = self(self, ni + 1);
                r = self(self, node.right);
            }
            agg = l;
            agg.Add(r);
        }
        g.flux = agg.flux;
        if (agg.w > 0)
            g.p = Vec3f(float(agg.wx / agg.w), float(agg.wy / agg.w), float(agg.wz / agg.w));
        else if (agg.a > 0)
            g.p = Vec3f(float(agg.ax / agg.a), float(agg.ay / agg.a), float(agg.az / agg.a));
        else
            g.p = node.bounds.Centroid();
        g.n = MeanNormal(agg.w > 0 ? agg.wn : agg.an);
        g.coneCos = node.IsLeaf() ? LeafConeCos(node, g, samples)
                                  : InnerConeCos(g, gather[ni + 1], gather[node.right]);
        return agg;
    };
    std::vector<uint32_t> liveRoots;
    for (uint32_t r : roots)
        if (r != kNoNode) liveRoots.push_back(r);
    tbb::parallel_for(size_t(0), liveRoots.size(), [&](size_t i) { refit(refit, liveRoots[i]); });
}

std::vector<uint32_t> SampleHierarchy::SurfaceClusters(int count) const {
    struct Entry {
        float extent;
        uint32_t node;
        bool operator<(const Entry &o) const {  // max-heap on extent, then lower index first
            return extent < o.extent || (extent == o.extent && node > o.node);
        }
    };
    std::priority_queue<Entry> queue;
    std::vector<uint32_t> cut;
    for (uint32_t r : roots)
        if (r != kNoNode) queue.push({nodes[r].Extent(), r});
    while (!queue.empty() && queue.size() + cut.size() < size_t(std::max(count, 0))) {
        Entry e = queue.top();
        queue.pop();
        if (nodes[e.node].IsLeaf()) {
            cut.push_back(e.node);
            continue;
        }
        queue.push({nodes[e.node + 1].Extent(), e.node + 1});
        queue.push({nodes[nodes[e.node].right].Extent(), nodes[e.node].right});
    }
    while (!queue.empty()) {
        cut.push_back(queue.top().node);
        queue.pop();
    }
    std::sort(cut.begin(), cut.end());
    return cut;
}

}  // namespace dms

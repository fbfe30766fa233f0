// The lightcuts light tree and its bounds (dms/lights/light_tree.h).
#include <dms/lights/light_tree.h>
#include <dms/util/random.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dms {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
/// Largest set clustered exactly (O(n^2)); larger sets are first clustered in spatial blocks.
constexpr size_t kAgglomerativeBlock = 4096;

/// Orthonormal x, y completing the unit vector z.
void Frame(Vec3f z, Vec3f *x, Vec3f *y) {
    Vec3f a = std::abs(z.x) > 0.9f ? Vec3f(0, 1, 0) : Vec3f(1, 0, 0);
    *x = Normalize(Cross(a, z));
    *y = Cross(z, *x);
}

float SafeAcos(float c) { return std::acos(std::clamp(c, -1.f, 1.f)); }

/// The angle at which a spot light's falloff reaches 0 (SpotFalloff in light_samples.h).
float SpotCutoffAngle(const Vpl &l) {
    float c = l.cosFalloffStart <= l.cosFalloffEnd ? l.cosFalloffStart : l.cosFalloffEnd;
    return SafeAcos(c);
}

}  // namespace

DirectionCone ConeOfDirections(std::span<const Vec3f> directions) {
    DirectionCone cone;
    if (directions.empty()) return cone;
    double s[3] = {0, 0, 0};
    for (Vec3f d : directions) {
        s[0] += d.x;
        s[1] += d.y;
        s[2] += d.z;
    }
    double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (!(len > 1e-4 * double(directions.size()))) {
        cone.halfAngle = kPi;
        return cone;
    }
    cone.axis = Vec3f(float(s[0] / len), float(s[1] / len), float(s[2] / len));
    float minDot = 1;
    for (Vec3f d : directions) minDot = std::min(minDot, Dot(cone.axis, d));
    cone.halfAngle = std::min(kPi, SafeAcos(minDot) * 1.0001f + 1e-5f);
    return cone;
}

float MinAngle(const DirectionCone &cone, const Bounds3f &v) {
    if (v.IsEmpty()) return kPi;
    bool containsOrigin = v.pMin.x <= 0 && v.pMax.x >= 0 && v.pMin.y <= 0 && v.pMax.y >= 0 &&
                          v.pMin.z <= 0 && v.pMax.z >= 0;
    if (containsOrigin || cone.halfAngle >= kPi) return 0;
    Vec3f x, y;
    Frame(cone.axis, &x, &y);
    Bounds3f t;
    for (int i = 0; i < 8; ++i) {
        Vec3f c((i & 1) ? v.pMax.x : v.pMin.x, (i & 2) ? v.pMax.y : v.pMin.y,
                (i & 4) ? v.pMax.z : v.pMin.z);
        t.Extend(Vec3f(Dot(c, x), Dot(c, y), Dot(c, cone.axis)));
    }
    auto minSq = [](float lo, float hi) { return lo <= 0 && hi >= 0 ? 0.f : std::min(lo * lo, hi * hi); };
    auto maxSq = [](float lo, float hi) { return std::max(lo * lo, hi * hi); };
    const float zmax = t.pMax.z;
    float cosT;
    if (zmax > 0) {
        float r2 = minSq(t.pMin.x, t.pMax.x) + minSq(t.pMin.y, t.pMax.y);
        cosT = zmax / std::sqrt(r2 + zmax * zmax);
    } else {
        float r2 = maxSq(t.pMin.x, t.pMax.x) + maxSq(t.pMin.y, t.pMax.y);
        float den = std::sqrt(r2 + zmax * zmax);
        cosT = den > 0 ? zmax / den : 0.f;
    }
    // Angle of the box from the axis, rounded down, then widened by the cone.
    float theta = SafeAcos(cosT) * 0.9999f - 1e-5f;
    return std::max(0.f, theta - cone.halfAngle);
}

float CosineUpperBound(const DirectionCone &cone, const Bounds3f &vectors) {
    float a = MinAngle(cone, vectors);
    return a >= kPi / 2 ? 0.f : std::min(1.f, std::cos(a));
}

float CosineUpperBound(const DirectionCone &a, const DirectionCone &b) {
    float theta = SafeAcos(Dot(a.axis, b.axis)) * 0.9999f - 1e-5f;
    float m = theta - a.halfAngle - b.halfAngle;
    if (m <= 0) return 1.f;
    return m >= kPi / 2 ? 0.f : std::cos(m);
}

DirectionCone ConeUnion(const DirectionCone &a, const DirectionCone &b) {
    if (a.halfAngle >= kPi || b.halfAngle >= kPi) return DirectionCone{a.axis, kPi};
    const float phi = SafeAcos(Dot(a.axis, b.axis));
    if (phi + b.halfAngle <= a.halfAngle) return a;
    if (phi + a.halfAngle <= b.halfAngle) return b;
    const float theta = 0.5f * (a.halfAngle + phi + b.halfAngle);
    if (theta >= kPi) return DirectionCone{a.axis, kPi};
    // Rotate a's axis towards b's by theta - a.halfAngle (in the plane of the two axes).
    Vec3f w = b.axis - a.axis * Dot(a.axis, b.axis);
    const float wl = Length(w);
    if (!(wl > 1e-6f)) {
        Vec3f x, y;
        Frame(a.axis, &x, &y);
        w = x;
    } else {
        w = w / wl;
    }
    const float t = theta - a.halfAngle;
    const Vec3f axis = Normalize(a.axis * std::cos(t) + w * std::sin(t));
    return DirectionCone{axis, std::min(kPi, theta * 1.0001f + 1e-5f)};
}

namespace {

/// One cluster of the agglomerative build (a node of the tree under construction).
struct BuildCluster {
    Bounds3f box;         ///< positions (directional: unit directions)
    DirectionCone cone;   ///< emission axes (oriented, spot); unused otherwise
    float weight = 0;     ///< luminance (clustering metric)
    int32_t left = -1, right = -1;  ///< children (build indices), -1: leaf
    uint32_t light = 0;   ///< leaf: the VPL index
};

/// Lightcuts' dissimilarity of the cluster that merging a and b would make (Walter et al. 2005):
/// I * (alpha^2 + c^2 (1 - cos beta)^2), alpha the box diagonal, beta the cone half-angle.
float MergeCost(const BuildCluster &a, const BuildCluster &b, bool usesAxis, float c2, float weightFloor) {
    const Bounds3f u = Union(a.box, b.box);
    float size = LengthSquared(u.Diagonal());
    if (usesAxis) {
        const float beta = ConeUnion(a.cone, b.cone).halfAngle;
        const float k = 1 - std::cos(std::min(beta, kPi));
        size += c2 * k * k;
    }
    return (a.weight + b.weight + weightFloor) * size;
}

/// Agglomerates the clusters `ids` (indices into `cl`) until at most `target` remain, always
/// merging the globally cheapest pair (exact: each cluster keeps its cheapest partner; since a
/// merged cluster is never cheaper to join than its parts, only clusters whose partner was
/// merged need a new search, done lazily). New clusters are appended to `cl`; `ids` is replaced
/// by the remaining clusters in a deterministic order.
void Agglomerate(std::vector<BuildCluster> *cl, std::vector<int32_t> *ids, size_t target, bool usesAxis, float c2,
                 float weightFloor) {
    std::vector<int32_t> active = *ids;  // compact list; dead entries removed as they are merged
    std::vector<int32_t> best(active.size(), -1);
    std::vector<uint8_t> alive(active.size(), 1);
    // Slots index `active`; the cluster of slot i is active[i].
    auto findBest = [&](size_t i, float *cost) {
        float bc = std::numeric_limits<float>::infinity();
        int32_t bj = -1;
        const BuildCluster &a = (*cl)[size_t(active[i])];
        for (size_t j = 0; j < active.size(); ++j) {
            if (j == i || !alive[j]) continue;
            const float c = MergeCost(a, (*cl)[size_t(active[j])], usesAxis, c2, weightFloor);
            if (c < bc || bj < 0) {
                bc = c;
                bj = int32_t(j);
            }
        }
        *cost = bc;
        return bj;
    };
    struct Entry {
        float cost;
        int32_t slot;
        bool operator<(const Entry &o) const {  // min-heap by cost, then slot
            return cost > o.cost || (cost == o.cost && slot > o.slot);
        }
    };
    std::vector<Entry> heap;
    size_t remaining = active.size();
    if (remaining > target) {
        for (size_t i = 0; i < active.size(); ++i) {
            float c;
            best[i] = findBest(i, &c);
            heap.push_back({c, int32_t(i)});
        }
        std::make_heap(heap.begin(), heap.end());
    }
    while (remaining > target && !heap.empty()) {
        std::pop_heap(heap.begin(), heap.end());
        const Entry e = heap.back();
        heap.pop_back();
        const size_t i = size_t(e.slot);
        if (!alive[i]) continue;
        if (best[i] < 0 || !alive[size_t(best[i])]) {
            float c;
            best[i] = findBest(i, &c);
            if (best[i] >= 0) {
                heap.push_back({c, int32_t(i)});
                std::push_heap(heap.begin(), heap.end());
            }
            continue;
        }
        const size_t j = size_t(best[i]);
        // Merge slots i and j into a new cluster placed in slot i.
        const int32_t ia = active[i], ib = active[j];
        BuildCluster m;
        const BuildCluster &a = (*cl)[size_t(ia)], &b = (*cl)[size_t(ib)];
        m.box = Union(a.box, b.box);
        m.cone = usesAxis ? ConeUnion(a.cone, b.cone) : a.cone;
        m.weight = a.weight + b.weight;
        m.left = std::min(ia, ib);
        m.right = std::max(ia, ib);
        cl->push_back(m);
        active[i] = int32_t(cl->size() - 1);
        alive[j] = 0;
        --remaining;
        if (remaining > target) {
            float c;
            best[i] = findBest(i, &c);
            heap.push_back({c, int32_t(i)});
            std::push_heap(heap.begin(), heap.end());
        }
    }
    ids->clear();
    for (size_t i = 0; i < active.size(); ++i)
        if (alive[i]) ids->push_back(active[i]);
}

/// Median split of `ids` into blocks of at most `blockSize` clusters along the axis of largest
/// extent of the box centres (and scaled cone axes), depth first.
void SplitIntoBlocks(const std::vector<BuildCluster> &cl, std::vector<int32_t> ids, size_t blockSize, bool usesAxis,
                     float c, std::vector<std::vector<int32_t>> *blocks) {
    auto key = [&](int32_t id, int axis) {
        const BuildCluster &k = cl[size_t(id)];
        return axis < 3 ? 0.5f * (k.box.pMin[axis] + k.box.pMax[axis]) : k.cone.axis[axis - 3] * c;
    };
    if (ids.size() <= blockSize) {
        blocks->push_back(std::move(ids));
        return;
    }
    float lo[6], hi[6];
    for (int a = 0; a < 6; ++a) {
        lo[a] = std::numeric_limits<float>::infinity();
        hi[a] = -lo[a];
    }
    const int nAxes = usesAxis ? 6 : 3;
    for (int32_t id : ids)
        for (int a = 0; a < nAxes; ++a) {
            lo[a] = std::min(lo[a], key(id, a));
            hi[a] = std::max(hi[a], key(id, a));
        }
    int axis = 0;
    for (int a = 1; a < nAxes; ++a)
        if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    const size_t half = ids.size() / 2;
    std::nth_element(ids.begin(), ids.begin() + std::ptrdiff_t(half), ids.end(), [&](int32_t x, int32_t y) {
        const float kx = key(x, axis), ky = key(y, axis);
        return kx < ky || (kx == ky && x < y);
    });
    std::vector<int32_t> right(ids.begin() + std::ptrdiff_t(half), ids.end());
    ids.resize(half);
    SplitIntoBlocks(cl, std::move(ids), blockSize, usesAxis, c, blocks);
    SplitIntoBlocks(cl, std::move(right), blockSize, usesAxis, c, blocks);
}

/// Throws std::invalid_argument on too many lights or a non-finite position, axis or intensity.
void ValidateLights(std::span<const Vpl> lights) {
    if (lights.size() >= (size_t(1) << 31))
        throw std::invalid_argument("LightTree::Build: too many lights (" + std::to_string(lights.size()) + ")");
    for (size_t i = 0; i < lights.size(); ++i) {
        const Vpl &l = lights[i];
        if (!IsFinite(l.p) || !IsFinite(l.intensity) ||
            ((l.type == VplType::Oriented || l.type == VplType::Spot) && !IsFinite(l.n)))
            throw std::invalid_argument("LightTree::Build: light " + std::to_string(i) +
                                        " has a non-finite position, normal or intensity");
    }
}

/// One leaf cluster per member light (weight: luminance, else the channel average, else a
/// large finite value); *weightFloor receives the clustering's weight floor.
std::vector<BuildCluster> LeafClusters(std::span<const Vpl> lights, std::span<const uint32_t> members,
                                       bool usesAxis, float *weightFloor) {
    std::vector<BuildCluster> cl;
    cl.reserve(2 * members.size());
    double weightSum = 0;
    for (uint32_t li : members) {
        const Vpl &l = lights[li];
        BuildCluster b;
        b.box = Bounds3f(l.p);
        if (usesAxis) b.cone = DirectionCone{l.n, 0.f};
        b.weight = std::max(0.f, Luminance(l.intensity));
        if (!(b.weight > 0)) b.weight = std::max(0.f, Average(l.intensity));
        if (!std::isfinite(b.weight)) b.weight = std::numeric_limits<float>::max() / float(2 * members.size());
        b.light = li;
        weightSum += b.weight;
        cl.push_back(b);
    }
    *weightFloor = weightSum > 0 ? float(1e-6 * weightSum / double(members.size())) : 1.f;
    return cl;
}

/// Bottom-up agglomerative clustering of the leaves cl[0, n) (dms/lights/light_tree.h): exact
/// up to kAgglomerativeBlock clusters, in spatial blocks above. Returns the root's index in cl.
int32_t ClusterAll(std::vector<BuildCluster> *cl, size_t n, bool usesAxis, float c, float weightFloor) {
    std::vector<int32_t> ids(n);
    for (size_t k = 0; k < ids.size(); ++k) ids[k] = int32_t(k);
    while (ids.size() > 1) {
        if (ids.size() <= kAgglomerativeBlock) {
            Agglomerate(cl, &ids, 1, usesAxis, c * c, weightFloor);
            break;
        }
        std::vector<std::vector<int32_t>> blocks;
        SplitIntoBlocks(*cl, ids, kAgglomerativeBlock, usesAxis, c, &blocks);
        ids.clear();
        for (std::vector<int32_t> &b : blocks) {
            Agglomerate(cl, &b, std::max<size_t>(1, b.size() / 8), usesAxis, c * c, weightFloor);
            ids.insert(ids.end(), b.begin(), b.end());
        }
    }
    return ids[0];
}

/// Depth-first layout of the cluster tree below `root` (left child = next node) into *nodes,
/// the leaves' lights appended to *order in that order.
void LayOut(const std::vector<BuildCluster> &cl, int32_t root, VplType type,
            std::vector<LightNode> *nodes, std::vector<uint32_t> *order) {
    struct Item {
        int32_t cluster;
        uint32_t parent;  // node whose `right` to set (~0u: none)
    };
    std::vector<Item> stack{{root, ~0u}};
    while (!stack.empty()) {
        const Item it = stack.back();
        stack.pop_back();
        const uint32_t index = uint32_t(nodes->size());
        if (it.parent != ~0u) (*nodes)[it.parent].right = index;
        const BuildCluster &b = cl[size_t(it.cluster)];
        LightNode node;
        node.type = type;
        node.first = uint32_t(order->size());  // leaves: set now; inner nodes later
        nodes->push_back(node);
        if (b.left < 0) {
            order->push_back(b.light);
            nodes->back().count = 1;
            continue;
        }
        // Right pushed first so that the left subtree is laid out next.
        stack.push_back({b.right, index});
        stack.push_back({b.left, ~0u});
    }
}

/// The data of nodes [rootIndex, nodes->size()) bottom-up (children have larger indices than
/// their parent): bounds, intensity, cones, and a representative drawn by luminance.
void FillNodes(std::span<const Vpl> lights, std::span<const uint32_t> order, uint32_t rootIndex,
               uint64_t seed, std::vector<LightNode> *nodes) {
    for (uint32_t i = uint32_t(nodes->size()); i-- > rootIndex;) {
        LightNode &node = (*nodes)[i];
        const VplType type = node.type;
        const bool usesAxis = type == VplType::Oriented || type == VplType::Spot;
        if (node.IsLeaf()) {
            const uint32_t li = order[node.first];
            const Vpl &l = lights[li];
            node.bounds = Bounds3f(l.p);
            node.intensity = l.intensity;
            node.representative = li;
            if (type == VplType::Directional) node.cone = DirectionCone{l.p, 0.f};
            else if (usesAxis) node.cone = DirectionCone{l.n, 0.f};
            if (type == VplType::Spot) node.spotHalfAngle = SpotCutoffAngle(l);
            continue;
        }
        const LightNode &a = (*nodes)[i + 1], &b = (*nodes)[node.right];
        node.first = a.first;
        node.count = a.count + b.count;
        node.bounds = Union(a.bounds, b.bounds);
        node.intensity = a.intensity + b.intensity;
        node.spotHalfAngle = std::max(a.spotHalfAngle, b.spotHalfAngle);
        if (type == VplType::Directional || usesAxis) node.cone = ConeUnion(a.cone, b.cone);
        float wa = Luminance(a.intensity), wb = Luminance(b.intensity);
        if (!(wa + wb > 0)) {
            wa = std::max(0.f, Average(a.intensity));
            wb = std::max(0.f, Average(b.intensity));
        }
        const double u = double(MixSeed(seed, i) >> 11) * 0x1.0p-53;
        const bool pickA = (wa + wb > 0) ? u * (double(wa) + wb) < double(wa) : u < 0.5;
        node.representative = pickA ? a.representative : b.representative;
    }
}

}  // namespace

LightTree LightTree::Build(std::span<const Vpl> lights, uint64_t seed) {
    ValidateLights(lights);
    LightTree tree;
    tree.order.reserve(lights.size());
    tree.nodes.reserve(2 * lights.size());
    const VplType types[] = {VplType::Directional, VplType::Oriented, VplType::Omni, VplType::Spot};
    for (VplType type : types) {
        std::vector<uint32_t> members;
        for (uint32_t i = 0; i < lights.size(); ++i)
            if (lights[i].type == type) members.push_back(i);
        if (members.empty()) continue;
        const bool usesAxis = type == VplType::Oriented || type == VplType::Spot;
        Bounds3f rootBox;
        for (uint32_t li : members) rootBox.Extend(lights[li].p);
        const float c = usesAxis ? Length(rootBox.Diagonal()) : 0.f;
        const uint32_t rootIndex = uint32_t(tree.nodes.size());
        tree.roots.push_back(rootIndex);
        float weightFloor = 1;
        std::vector<BuildCluster> cl = LeafClusters(lights, members, usesAxis, &weightFloor);
        const int32_t root = ClusterAll(&cl, members.size(), usesAxis, c, weightFloor);
        LayOut(cl, root, type, &tree.nodes, &tree.order);
        FillNodes(lights, tree.order, rootIndex, seed, &tree.nodes);
    }
    return tree;
}

float IrradianceFactorUpperBound(const LightNode &node, const Bounds3f &receivers,
                                 const DirectionCone &normals, float clampDistance2) {
    if (node.type == VplType::Directional) return std::min(1.f, CosineUpperBound(normals, node.cone) * 1.0001f);
    // Receiver cosine: directions towards the light, l - p.
    const float cosS = CosineUpperBound(normals, DifferenceBox(node.bounds, receivers));
    if (cosS <= 0) return 0;
    float lobe = 1;
    if (node.type == VplType::Oriented) {
        lobe = CosineUpperBound(node.cone, DifferenceBox(receivers, node.bounds));
    } else if (node.type == VplType::Spot) {
        lobe = MinAngle(node.cone, DifferenceBox(receivers, node.bounds)) < node.spotHalfAngle * 1.0001f + 1e-5f
                   ? 1.f
                   : 0.f;
    }
    if (lobe <= 0) return 0;
    const float d2 = std::max(DistanceSquared(node.bounds, receivers), clampDistance2);
    if (!(d2 > 0)) return std::numeric_limits<float>::infinity();
    return cosS * lobe / d2 * 1.0001f;
}

}  // namespace dms

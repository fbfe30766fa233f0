// The lightcuts light tree and its bounds (dms/light_tree.h).
#include <dms/light_tree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dms {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

uint64_t Mix(uint64_t seed, uint64_t salt) {
    uint64_t z = seed + 0x9E3779B97F4A7C15ull * (salt + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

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

LightTree LightTree::Build(std::span<const Vpl> lights, uint64_t seed) {
    if (lights.size() >= (size_t(1) << 31))
        throw std::invalid_argument("LightTree::Build: too many lights (" + std::to_string(lights.size()) + ")");
    for (size_t i = 0; i < lights.size(); ++i) {
        const Vpl &l = lights[i];
        if (!IsFinite(l.p) || !IsFinite(l.intensity) ||
            ((l.type == VplType::Oriented || l.type == VplType::Spot) && !IsFinite(l.n)))
            throw std::invalid_argument("LightTree::Build: light " + std::to_string(i) +
                                        " has a non-finite position, normal or intensity");
    }
    LightTree tree;
    tree.order_.reserve(lights.size());
    tree.nodes_.reserve(2 * lights.size());
    const VplType types[] = {VplType::Directional, VplType::Oriented, VplType::Omni, VplType::Spot};
    for (VplType type : types) {
        const uint32_t begin = uint32_t(tree.order_.size());
        for (uint32_t i = 0; i < lights.size(); ++i)
            if (lights[i].type == type) tree.order_.push_back(i);
        const uint32_t end = uint32_t(tree.order_.size());
        if (begin == end) continue;
        const bool usesAxis = type == VplType::Oriented || type == VplType::Spot;
        Bounds3f rootBox;
        for (uint32_t k = begin; k < end; ++k) rootBox.Extend(lights[tree.order_[k]].p);
        const float c = usesAxis ? Length(rootBox.Diagonal()) : 0.f;

        // Top-down median splits, depth first (left child = next node).
        const uint32_t rootIndex = uint32_t(tree.nodes_.size());
        tree.roots_.push_back(rootIndex);
        struct Item {
            uint32_t first, count, parent;  // parent: node whose `right` to set (~0u: none)
        };
        std::vector<Item> stack{{begin, end - begin, ~0u}};
        while (!stack.empty()) {
            Item it = stack.back();
            stack.pop_back();
            const uint32_t index = uint32_t(tree.nodes_.size());
            if (it.parent != ~0u) tree.nodes_[it.parent].right = index;
            LightNode node;
            node.first = it.first;
            node.count = it.count;
            node.type = type;
            tree.nodes_.push_back(node);
            if (it.count == 1) continue;
            // Key extents: position axes 0..2, scaled emission axes 3..5.
            Bounds3f pb, nb;
            for (uint32_t k = it.first; k < it.first + it.count; ++k) {
                const Vpl &l = lights[tree.order_[k]];
                pb.Extend(l.p);
                if (usesAxis) nb.Extend(l.n * c);
            }
            int axis = pb.MaxDimension();
            float extent = pb.Diagonal()[axis];
            if (usesAxis) {
                int na = nb.MaxDimension();
                if (nb.Diagonal()[na] > extent) axis = 3 + na;
            }
            auto key = [&](uint32_t li) {
                const Vpl &l = lights[li];
                return axis < 3 ? l.p[axis] : l.n[axis - 3];
            };
            const uint32_t half = it.count / 2;
            auto b = tree.order_.begin() + it.first;
            std::nth_element(b, b + half, b + it.count, [&](uint32_t a, uint32_t bb) {
                float ka = key(a), kb = key(bb);
                return ka < kb || (ka == kb && a < bb);
            });
            // Right pushed first so that the left subtree is built next (depth-first layout).
            stack.push_back({it.first + half, it.count - half, index});
            stack.push_back({it.first, half, ~0u});
        }

        // Node data bottom-up (children have larger indices than their parent).
        const uint32_t last = uint32_t(tree.nodes_.size());
        std::vector<Vec3f> dirs;
        for (uint32_t i = last; i-- > rootIndex;) {
            LightNode &node = tree.nodes_[i];
            if (node.IsLeaf()) {
                const uint32_t li = tree.order_[node.first];
                const Vpl &l = lights[li];
                node.bounds = Bounds3f(l.p);
                node.intensity = l.intensity;
                node.representative = li;
                if (type == VplType::Directional) node.cone = DirectionCone{l.p, 0.f};
                else if (usesAxis) node.cone = DirectionCone{l.n, 0.f};
                if (type == VplType::Spot) node.spotHalfAngle = SpotCutoffAngle(l);
                continue;
            }
            const LightNode &a = tree.nodes_[i + 1], &b = tree.nodes_[node.right];
            node.bounds = Union(a.bounds, b.bounds);
            node.intensity = a.intensity + b.intensity;
            node.spotHalfAngle = std::max(a.spotHalfAngle, b.spotHalfAngle);
            if (type == VplType::Directional || usesAxis) {
                dirs.clear();
                for (uint32_t k = node.first; k < node.first + node.count; ++k) {
                    const Vpl &l = lights[tree.order_[k]];
                    dirs.push_back(type == VplType::Directional ? l.p : l.n);
                }
                node.cone = ConeOfDirections(dirs);
            }
            float wa = Luminance(a.intensity), wb = Luminance(b.intensity);
            if (!(wa + wb > 0)) {
                wa = std::max(0.f, Average(a.intensity));
                wb = std::max(0.f, Average(b.intensity));
            }
            const double u = double(Mix(seed, i) >> 11) * 0x1.0p-53;
            const bool pickA = (wa + wb > 0) ? u * (double(wa) + wb) < double(wa) : u < 0.5;
            node.representative = pickA ? a.representative : b.representative;
        }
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

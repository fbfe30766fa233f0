// dms/lights/light_tree.h: the lightcuts light tree (Walter et al. 2005) and its
// cone/box bounds, as used by the Arbree et al. 2008 baseline (dms/arbree.h).
//
// One binary tree per light type (directional, oriented, omni, spot), built bottom-up by
// agglomerative clustering (Walter et al. 2005, Sec. 4.1): starting from one cluster per light, the
// pair whose merged cluster has the smallest dissimilarity I * (alpha^2 + c^2 (1 - cos beta)^2) is
// merged, repeatedly, with I the merged luminance, alpha the diagonal of its box, beta the
// half-angle of its cone of emission axes and c the diagonal of the type's root box for oriented
// and spot lights (0 otherwise; directional lights are clustered in the box of their unit
// directions). Exact (each cluster keeps its cheapest partner, O(n^2)) for up to 4096 lights per
// type; a larger set is first cut by median splits into spatial blocks of at most 4096 clusters,
// each agglomerated down to an eighth of its size, and the survivors are clustered again (so the
// build stays O(n * 4096)). Nodes are stored depth first: a node's left child is the next node,
// its right child is `right`.
//
// Per node: box of positions (directional: box of the unit directions), cone of emission axes
// (oriented, spot) or of directions towards the light (directional), total intensity (RGB), and a
// representative VPL chosen bottom-up among the children's representatives with probability
// proportional to the children's luminance (average when both have zero luminance), from a hash of
// (seed, node index). The representative stands for the whole cluster: a cluster estimate is
// `node.intensity * factor(representative)`.
//
// Thread safety: const methods are safe to call concurrently. Build is sequential (see above for
// its cost), deterministic for (lights, seed).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <dms/export.h>
#include <dms/geometry.h>
#include <dms/light_samples.h>
#include <dms/spectrum.h>

namespace dms {

/// A cone of unit directions: every direction of the set is within `halfAngle` radians of the
/// unit `axis`. halfAngle >= pi means "any direction".
struct DirectionCone {
    Vec3f axis{0, 0, 1};
    float halfAngle = 0;
};

/// The cone of a set of unit directions: axis = normalised mean (any direction, halfAngle = pi,
/// if the mean nearly vanishes), halfAngle = the largest angle to the axis, rounded up slightly.
/// An empty set gives {+z, 0}.
DMS_EXPORT DirectionCone ConeOfDirections(std::span<const Vec3f> directions);

/// The smallest cone (up to rounding, halfAngle rounded up) containing both cones.
DMS_EXPORT DirectionCone ConeUnion(const DirectionCone &a, const DirectionCone &b);

/// Lower bound (radians, in [0, pi]) of the angle between any direction of `cone` and any non-zero
/// vector of the box `vectors`; 0 if the box contains the origin. Lightcuts' box-cosine trick: the
/// box is re-bounded in a frame whose z axis is the cone axis.
DMS_EXPORT float MinAngle(const DirectionCone &cone, const Bounds3f &vectors);

/// Upper bound of max(0, cos angle(d, v)) over d in `cone`, v != 0 in `vectors`.
DMS_EXPORT float CosineUpperBound(const DirectionCone &cone, const Bounds3f &vectors);

/// Upper bound of max(0, Dot(a_i, b_j)) over unit directions a_i in `a` and b_j in `b`.
DMS_EXPORT float CosineUpperBound(const DirectionCone &a, const DirectionCone &b);

/// Box of the vectors a - b for a in `a`, b in `b` (the Minkowski difference).
inline Bounds3f DifferenceBox(const Bounds3f &a, const Bounds3f &b) {
    return Bounds3f(a.pMin - b.pMax, a.pMax - b.pMin);
}

/// One node of a LightTree. All lights of a node have the same type.
struct LightNode {
    Bounds3f bounds;         ///< positions (Directional: the unit directions towards the light)
    DirectionCone cone;      ///< Oriented/Spot: emission axes n; Directional: directions p; Omni: unused
    float spotHalfAngle = 0; ///< Spot: largest cut-off angle (radians) where the falloff reaches 0
    RGB intensity;           ///< sum of the lights' intensities (units of Vpl::intensity)
    uint32_t first = 0;      ///< first index into LightTree::Order()
    uint32_t count = 0;      ///< number of lights, >= 1
    uint32_t right = 0;      ///< right child (left child is this index + 1); 0: leaf
    uint32_t representative = 0;  ///< index of the representative VPL in the input span
    VplType type = VplType::Omni;

    bool IsLeaf() const { return right == 0; }
};

class DMS_EXPORT LightTree {
  public:
    LightTree() = default;

    /// Builds the trees of every light type present. Deterministic for (lights, seed). Throws
    /// std::invalid_argument if a light has a non-finite position or intensity, or if there are
    /// 2^31 or more lights.
    static LightTree Build(std::span<const Vpl> lights, uint64_t seed);

    std::span<const LightNode> Nodes() const { return nodes; }
    const LightNode &Node(uint32_t i) const { return nodes[i]; }
    uint32_t LeftChild(uint32_t i) const { return i + 1; }
    uint32_t RightChild(uint32_t i) const { return nodes[i].right; }
    /// Roots of the non-empty per-type trees, in VplType order (empty if there are no lights).
    std::span<const uint32_t> Roots() const { return roots; }
    /// VPL indices (into the span given to Build); node i covers Order()[first, first + count).
    std::span<const uint32_t> Order() const { return order; }

  private:
    std::vector<LightNode> nodes;
    std::vector<uint32_t> roots;
    std::vector<uint32_t> order;
};

/// Upper bound, over every light l of `node` and every receiver point p in `receivers` with unit
/// normal n in `normals`, of the per-unit-intensity irradiance factor of VplIrradiance
/// (dms/light_samples.h): cos_s+ for directional lights, cos_s+ * lobe(l) / max(d^2, clamp2) for
/// point lights, lobe = cos_l+ (oriented), the spot falloff (spot, bounded by 1 inside the
/// cut-off cone and 0 outside), 1 (omni); with d bounded below by the box-to-box distance, the
/// cosines by the cone/box bounds above. The Fresnel entry factor is <= 1 and not included. No
/// visibility (Arbree et al. 2008 / lightcuts). +infinity for point lights whose box touches the
/// receiver box when clamp2 == 0. Rounded up by a relative 1e-4 against float error.
DMS_EXPORT float IrradianceFactorUpperBound(const LightNode &node, const Bounds3f &receivers,
                                            const DirectionCone &normals, float clampDistance2);

}  // namespace dms

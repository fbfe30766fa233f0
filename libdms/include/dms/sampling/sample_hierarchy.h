// dms/sampling/sample_hierarchy.h: the bounding-volume hierarchy over surface samples shared by every
// method (paper Sec. 4.1 and 4.2; Jensen & Buhler's octree plays this role in
// pbrt-v2).
//
// One binary tree per translucent object (diffusion never crosses objects). Build() reorders the
// samples of each object in place so that every node covers a contiguous index range
// [first, first + count) of SurfaceSampleSet::samples; a node is split at the median of its
// samples along the longest axis of its box, down to leaves of at most `maxLeafSize` samples.
// Nodes are stored depth first: a node's left child is the next node, its right child is
// `right`. Roots are per object.
//
// Per node (SampleNode, what pass 1 and every traversal need): box, area sum, sample range and
// right child. Per node after Refit(irradiance) (GatherNode, what the gather of pass 2 evaluates
// a node with, in a parallel array indexed like the nodes): the flux Phi = sum_j E_j A_j (RGB, the
// bracket of Eq. 4), the irradiance-weighted representative position
// P = sum lum(E_j A_j) x_j / sum lum(E_j A_j) (Jensen-Buhler; the area-weighted centroid when the
// node is dark), the mean normal n weighted alike (the oriented kernel evaluates a node's estimate
// with it) and the cone around it that holds the samples' normals (coneCos; the bounds of the
// oriented kernel use it). Before the first Refit there is no GatherNode array.
//
// Memory: 40 bytes per node, ~0.53 nodes per sample at the default leaf size 4 (524,287 nodes for
// 989,931 samples: ~21 bytes per sample), plus 40 bytes per node from the first Refit on (pass 2),
// plus 4 bytes per sample for the permutation if SampleHierarchyOptions::keepPermutation (the
// methods do not keep it). Build reorders the samples in place (one bit per sample of scratch)
// and allocates the nodes once at their exact count; its peak is its result plus 20 bytes per
// sample for the split order and the permutation, freed before the nodes are allocated.
//
// Thread safety: const methods are safe to call concurrently. Build and Refit run parallel loops
// in the caller's TBB arena; their results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <dms/export.h>
#include <dms/geometry.h>
#include <dms/sampling/surface_samples.h>
#include <dms/spectrum.h>

namespace dms {

/// One node of the sample hierarchy: topology and geometry. 40 bytes.
struct SampleNode {
    Bounds3f bounds;         ///< box of the node's sample positions
    uint32_t first = 0;      ///< index of the first sample (into SurfaceSampleSet::samples)
    uint32_t count = 0;      ///< number of samples, >= 1
    uint32_t right = 0;      ///< index of the right child (left child is this index + 1); 0: leaf
    float area = 0;          ///< sum of A_j, scene units^2

    bool IsLeaf() const { return right == 0; }
    /// Length of the box diagonal: the "extent" that SurfaceClusters splits by.
    float Extent() const { return Length(bounds.Diagonal()); }
};
static_assert(sizeof(SampleNode) == 40, "SampleNode: 40 bytes (docs/integrator.md, Pass-1 memory)");

/// What the gather evaluates a node with, from Refit's per-sample irradiance (see the header
/// comment). 40 bytes.
struct GatherNode {
    RGB flux;                ///< Phi = sum E_j A_j, W
    Vec3f p;                 ///< representative position P (see header comment)
    Vec3f n;                 ///< mean normal of the samples, weighted as P; unit, or 0 if they cancel
    /// Cosine of the half angle of a cone around n holding every sample normal of the node
    /// (rounded down; -1 when n is 0): the cone DirectionCone{n, acos(coneCos)} that pass 2's
    /// normal-cone bound passes to KernelPairRangeOf (dms/gather_kernel.h). Leaves: the smallest n.n_j; inner nodes: the
    /// children's cones widened by the angle between their axes and n.
    float coneCos = -1;
};
static_assert(sizeof(GatherNode) == 40, "GatherNode: 40 bytes");

struct DMS_EXPORT SampleHierarchyOptions {
    int maxLeafSize = 4;  ///< leaves hold 1..maxLeafSize samples (>= 1)
    /// Keep Permutation() (4 bytes a sample); the methods do not need it and pass false.
    bool keepPermutation = true;
    bool IsValid(std::string *why) const;
};

class DMS_EXPORT SampleHierarchy {
  public:
    static constexpr uint32_t kNoNode = ~0u;

    SampleHierarchy() = default;

    /// Builds the per-object trees and reorders `set->samples` within each object's range (the
    /// object ranges stay as they are). Permutation() gives the old index of every sample (empty
    /// unless options.keepPermutation).
    /// Throws std::invalid_argument on invalid options or an inconsistent set (ranges that do not
    /// match the samples' object indices).
    static SampleHierarchy Build(SurfaceSampleSet *set, const SampleHierarchyOptions &options = {});

    /// Computes the GatherNode of every node (flux, representative position, mean normal, cone)
    /// bottom-up from per-sample irradiance E_j (irradiance[i] belongs to samples[i], in the
    /// reordered order; size must equal the sample count); the first call allocates the array.
    /// `samples` must be the set the hierarchy was built on. Deterministic, parallel.
    /// Throws std::invalid_argument on a size mismatch.
    void Refit(std::span<const SurfaceSample> samples, std::span<const RGB> irradiance);

    /// A cut of the hierarchy with (up to) `count` nodes, across all objects (paper Sec. 4.1):
    /// starting from the roots, the node of largest Extent() is repeatedly replaced by its two
    /// children (ties: lower node index) until `count` nodes are in the cut; leaves are never
    /// split. Returns fewer nodes only if every node of the cut is a leaf, and more (the roots) if
    /// count < number of non-empty objects. The returned nodes partition all samples; they are
    /// sorted by node index (so by object, then by sample range).
    std::vector<uint32_t> SurfaceClusters(int count) const;

    std::span<const SampleNode> Nodes() const { return nodes; }
    const SampleNode &Node(uint32_t i) const { return nodes[i]; }
    /// One GatherNode per node (same index) after the first Refit; empty before.
    std::span<const GatherNode> GatherNodes() const { return gather; }
    const GatherNode &Gather(uint32_t i) const { return gather[i]; }
    bool IsRefit() const { return gather.size() == nodes.size(); }
    uint32_t LeftChild(uint32_t i) const { return i + 1; }
    uint32_t RightChild(uint32_t i) const { return nodes[i].right; }
    /// Root node of an object's tree, or kNoNode if the object has no samples.
    uint32_t Root(uint32_t object) const { return roots[object]; }
    std::span<const uint32_t> Roots() const { return roots; }
    /// permutation[i] = index before Build of the sample now at index i (empty unless
    /// SampleHierarchyOptions::keepPermutation).
    std::span<const uint32_t> Permutation() const { return permutation; }
    size_t NumSamples() const { return numSamples; }

  private:
    std::vector<SampleNode> nodes;
    std::vector<GatherNode> gather;
    size_t numSamples = 0;
    std::vector<uint32_t> roots;
    std::vector<uint32_t> permutation;
};

}  // namespace dms

// Internal: the adaptive diffusion gather shared by DMS pass 2 (Eq. 4) and the Jensen-Buhler
// baseline (MSA, Eq. 5). One traversal, generic over the tree accessor and the acceptance
// criterion.
//
// The cut is refined from the root with a max-heap on the criterion's error score: pop the node
// with the largest score; if it is at most the criterion's threshold (which may depend on the
// running estimate of the gather, lightcuts-style), stop - every node left in the cut is then
// accepted; else replace it by its children (a leaf: sum its samples exactly). The result is the
// sum of the exact leaf sums and the representative estimates K(x - P_C, n_C, n_x) Phi_C of the
// accepted nodes (K = DiffusionProfile::Kernel, the kernel of the object's geometry setting;
// n_C the node's mean normal, n_x the camera sample's normal; with the nodes' second moments the
// second-order estimate, NodeEstimate). With a constant threshold the heap order does not change which nodes are
// accepted, so this equals the usual depth-first recursion (up to float summation order).
//
// Tree concept (all const, by node index):
//   uint32_t Root() ; bool IsLeaf(n) ; uint32_t Child(n, 0|1) ; const Bounds3f &Bounds(n) ;
//   float Area(n) ; RGB Phi(n) ; Vec3f Rep(n) ; Vec3f RepN(n) (mean normal) ;
//   float ConeAngle(n) (half angle of the normal cone around RepN, radians; >= pi: every normal) ;
//   uint32_t Begin(n), End(n) (leaf sample range) ; Vec3f SampleP(j) ; Vec3f SampleN(j) ;
//   RGB SampleFlux(j) (= E_j A_j) ; bool HasSpread() ; const SymMat3f &Spread(n) (NodeEstimate)
// Criterion concept:
//   float Score(const Tree &, uint32_t n, Vec3f x, Vec3f nx) ; float Threshold(const RGB &estimate) ;
//   bool Tightens() ; float TightScore(tree, n, x, nx) (a tighter, costlier bound: a node whose
//   cheap score would have it refined is re-scored with it first and refined only if that still
//   exceeds the threshold) ;
//   bool DependsOnEstimate() (false: constant threshold, a plain depth-first stack is used)
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include <dms/diffusion/profile.h>
#include <dms/geometry.h>
#include <dms/methods/gather_kernel.h>
#include <dms/spectrum.h>

#include "methods/rd_bound_table.h"

namespace dms::detail {

/// Eq. 4: score = max channel of K_ub(C, x) * Phi_C. The cheap bound: the kernel's bound over
/// every normal at dist(x, box_C) (tabulated from d^2, rd_bound_table.h; for the planar kernel
/// R_d's bound). With `cone` (oriented kernel) the tight bound for nodes the cheap one would
/// refine: DiffusionProfile::KernelUpperBound(KernelPairRangeOf(x, n_x, box_C, cone_C)), the
/// node's box and normal cone (mean normal, half angle) against the camera sample's exact
/// position and normal - the same bound Arbree's Eq. 6 uses.
/// Threshold: `absolute` (in the units of the gather sum Mo, i.e. radiance / exit factor) or
/// `relative` * max channel of the running estimate.
struct Eq4Criterion {
    const DiffusionProfile *profile = nullptr;
    /// Tabulated distance-only bound of `profile` (rd_bound_table.h); null:
    /// profile->KernelUpperBound(d).
    const RdBoundTable *bound = nullptr;
    /// Oriented kernel: tighten with the node's normal cone (false: the distance-only bound).
    bool cone = false;
    bool relativeMode = true;
    float delta = 0;  ///< relative fraction, or absolute threshold already divided by the exit factor
    float floor = 0;  ///< relative mode: the estimate counts as at least this (units of Mo)
    /// The cheap bound: over every normal, at the distance (tabulated).
    template <class Tree> float Score(const Tree &t, uint32_t n, Vec3f x, Vec3f) const {
        const float d2 = DistanceSquared(x, t.Bounds(n));
        return MaxComponent((bound ? bound->AtSquared(d2) : profile->KernelUpperBound(std::sqrt(d2))) * t.Phi(n));
    }
    bool Tightens() const { return cone; }
    /// The tight bound, evaluated only for nodes the cheap one would refine.
    template <class Tree> float TightScore(const Tree &t, uint32_t n, Vec3f x, Vec3f nx) const {
        const DirectionCone normals{t.RepN(n), t.ConeAngle(n)};
        return MaxComponent(profile->KernelUpperBound(KernelPairRangeOf(x, nx, t.Bounds(n), normals)) * t.Phi(n));
    }
    /// The bound of the node's contribution per channel (the cheap bound's, or with `tight` the
    /// normal-cone bound's): the second-order estimate is capped by it, so an accepted node errs
    /// by at most its bound as the first-order estimate does (both estimate and sum lie in
    /// [0, cap]).
    template <class Tree> RGB Cap(const Tree &t, uint32_t n, Vec3f x, Vec3f nx, bool tight) const {
        if (tight) {
            const DirectionCone normals{t.RepN(n), t.ConeAngle(n)};
            return profile->KernelUpperBound(KernelPairRangeOf(x, nx, t.Bounds(n), normals)) * t.Phi(n);
        }
        const float d2 = DistanceSquared(x, t.Bounds(n));
        return (bound ? bound->AtSquared(d2) : profile->KernelUpperBound(std::sqrt(d2))) * t.Phi(n);
    }
    float Threshold(const RGB &estimate) const {
        return relativeMode ? delta * std::max(MaxComponent(estimate), floor) : delta;
    }
    bool DependsOnEstimate() const { return relativeMode && delta > 0; }
    /// Relative mode: the priority queue refines against this multiple of the threshold only
    /// (Gather's phase 1), the rest is depth-first against the threshold of that cut's estimate.
    float estimateSlack = 1;
    float EstimateSlack() const { return estimateSlack; }
};

/// Eq. 5 (Jensen & Buhler / pbrt-v2): accept when A_C / |x - P_C|^2 < maxError and x is outside
/// the node's box. Score = +inf inside the box, else the solid-angle proxy; accepted when
/// score < maxError (strict, as pbrt-v2), i.e. refined when score >= maxError.
struct MsaCriterion {
    float maxError = 0.05f;
    template <class Tree> float Score(const Tree &t, uint32_t n, Vec3f x, Vec3f) const {
        if (t.Bounds(n).Inside(x)) return std::numeric_limits<float>::infinity();
        float d2 = DistanceSquared(x, t.Rep(n));
        if (!(d2 > 0)) return std::numeric_limits<float>::infinity();
        return t.Area(n) / d2;
    }
    bool Tightens() const { return false; }
    template <class Tree> float TightScore(const Tree &t, uint32_t n, Vec3f x, Vec3f nx) const {
        return Score(t, n, x, nx);
    }
    /// No bound of the contribution: the second-order estimate is not capped.
    template <class Tree> RGB Cap(const Tree &, uint32_t, Vec3f, Vec3f, bool) const {
        return RGB(std::numeric_limits<float>::infinity());
    }
    // Refine while score >= maxError  <=>  accept while score < maxError: expressed as
    // "score <= threshold" with the next float below maxError.
    float Threshold(const RGB &) const {
        return std::nextafter(maxError, -std::numeric_limits<float>::infinity());
    }
    bool DependsOnEstimate() const { return false; }
    float EstimateSlack() const { return 1; }
};

struct GatherWork {
    struct Entry {
        float score;
        uint32_t node;
        RGB estimate;
        bool tight = false;  ///< score is the criterion's tight bound
    };
    std::vector<Entry> heap;
    std::vector<uint32_t> stack;
};

/// The estimate of node n for camera point x: K(x - P_n, n_n, nx) Phi_n, or with the tree's
/// second moments (Tree::HasSpread(), Tree::Spread(n): the flux-weighted covariance of the node's
/// sample positions about P_n) the second-order estimate KernelSpread(x - P_n, n_n, nx, Sigma_n)
/// Phi_n, which removes the underestimate of a convex kernel at the centroid, capped by the
/// criterion's bound of the node's contribution (Criterion::Cap; `tight`: the node was accepted
/// by the tight bound).
template <class Tree, class Criterion>
RGB NodeEstimate(const Tree &tree, const DiffusionProfile &profile, const Criterion &crit, uint32_t n, Vec3f x,
                 Vec3f nx, bool tight = false) {
    if (tree.HasSpread())
        return Min(profile.KernelSpread(x - tree.Rep(n), tree.RepN(n), nx, tree.Spread(n)) * tree.Phi(n),
                   crit.Cap(tree, n, x, nx, tight));
    return profile.Kernel(x - tree.Rep(n), tree.RepN(n), nx) * tree.Phi(n);
}

/// sum_j K(x - x_j, n_j, nx) E_j A_j over the samples of leaf n.
template <class Tree>
RGB LeafSum(const Tree &tree, const DiffusionProfile &profile, uint32_t n, Vec3f x, Vec3f nx) {
    RGB sum;
    for (uint32_t j = tree.Begin(n); j < tree.End(n); ++j)
        sum += profile.Kernel(x - tree.SampleP(j), tree.SampleN(j), nx) * tree.SampleFlux(j);
    return sum;
}

/// Depth-first refinement of the subtrees whose roots are on `stack` (popped from the back)
/// against the constant threshold `thr`: a node is accepted when its score (or its tight score)
/// is at most thr, and its estimate - the only kernel evaluation it costs - is added to *sum;
/// else a leaf adds its samples exactly and an inner node is replaced by its children (left
/// first). Every node popped and every sample summed counts in *count.
template <class Tree, class Criterion>
void RefineDepthFirst(const Tree &tree, const DiffusionProfile &profile, Vec3f x, Vec3f nx,
                      const Criterion &crit, float thr, std::vector<uint32_t> &stack, RGB *sum,
                      int64_t *count) {
    while (!stack.empty()) {
        const uint32_t n = stack.back();
        stack.pop_back();
        ++*count;
        if (crit.Score(tree, n, x, nx) <= thr) {
            *sum += NodeEstimate(tree, profile, crit, n, x, nx);
        } else if (crit.Tightens() && crit.TightScore(tree, n, x, nx) <= thr) {
            *sum += NodeEstimate(tree, profile, crit, n, x, nx, true);
        } else if (tree.IsLeaf(n)) {
            for (uint32_t j = tree.Begin(n); j < tree.End(n); ++j)
                *sum += profile.Kernel(x - tree.SampleP(j), tree.SampleN(j), nx) * tree.SampleFlux(j);
            *count += tree.End(n) - tree.Begin(n);
        } else {
            stack.push_back(tree.Child(n, 1));
            stack.push_back(tree.Child(n, 0));
        }
    }
}

/// Gather's phase 1: lightcuts-style refinement from the root with the max-heap (work.heap)
/// against slack * Threshold(running estimate). Leaves that were refined add their samples
/// exactly to *exact; the heap holds the cut's other nodes, each with its estimate and score.
/// Returns the estimate of that cut (recomputed from the cut: the running total drifts by the
/// subtractions).
template <class Tree, class Criterion>
RGB CoarseCut(const Tree &tree, const DiffusionProfile &profile, Vec3f x, Vec3f nx, const Criterion &crit,
              float slack, GatherWork &work, RGB *exact, int64_t *count) {
    auto &heap = work.heap;
    heap.clear();
    auto less = [](const GatherWork::Entry &a, const GatherWork::Entry &b) {
        return a.score < b.score || (a.score == b.score && a.node > b.node);
    };
    RGB total;
    auto push = [&](uint32_t n) {
        GatherWork::Entry e;
        e.node = n;
        e.score = crit.Score(tree, n, x, nx);
        e.estimate = NodeEstimate(tree, profile, crit, n, x, nx);
        total += e.estimate;
        heap.push_back(e);
        std::push_heap(heap.begin(), heap.end(), less);
        ++*count;
    };
    push(tree.Root());
    while (!heap.empty()) {
        const GatherWork::Entry &top = heap.front();
        if (top.score <= slack * crit.Threshold(total)) break;
        std::pop_heap(heap.begin(), heap.end(), less);
        GatherWork::Entry e = heap.back();
        heap.pop_back();
        if (crit.Tightens() && !e.tight) {
            // The cheap bound would refine it: tighten first, and refine only if the tight bound
            // still leads the heap. Every score in the heap stays an upper bound.
            const float tightScore = crit.TightScore(tree, e.node, x, nx);
            if (tightScore < e.score) {
                e.score = tightScore;
                e.tight = true;
                if (tree.HasSpread()) {  // the estimate's cap becomes the tight bound
                    total = total - e.estimate;
                    e.estimate = Min(e.estimate, crit.Cap(tree, e.node, x, nx, true));
                    total += e.estimate;
                }
                heap.push_back(e);
                std::push_heap(heap.begin(), heap.end(), less);
                continue;
            }
        }
        total = total - e.estimate;
        if (tree.IsLeaf(e.node)) {
            const RGB sum = LeafSum(tree, profile, e.node, x, nx);
            *count += tree.End(e.node) - tree.Begin(e.node);
            *exact += sum;
            total += sum;
        } else {
            push(tree.Child(e.node, 0));
            push(tree.Child(e.node, 1));
        }
    }
    RGB estimate = *exact;
    for (const GatherWork::Entry &e : heap) estimate += e.estimate;
    return estimate;
}

/// Gather's phase 2: every node of phase 1's cut (work.heap, in heap-array order) against the
/// frozen threshold thr - accepted with its phase-1 estimate, else a leaf summed exactly, else
/// its subtree refined depth-first (RefineDepthFirst). Returns exact + that sum.
template <class Tree, class Criterion>
RGB RefineCoarseCut(const Tree &tree, const DiffusionProfile &profile, Vec3f x, Vec3f nx, const Criterion &crit,
                    float thr, RGB exact, GatherWork &work, int64_t *count) {
    RGB result = exact;
    auto &stack = work.stack;
    for (const GatherWork::Entry &e : work.heap) {
        if (e.score <= thr) {
            result += e.estimate;
        } else if (crit.Tightens() && !e.tight && crit.TightScore(tree, e.node, x, nx) <= thr) {
            result += tree.HasSpread() ? Min(e.estimate, crit.Cap(tree, e.node, x, nx, true)) : e.estimate;
        } else if (tree.IsLeaf(e.node)) {
            result += LeafSum(tree, profile, e.node, x, nx);
            *count += tree.End(e.node) - tree.Begin(e.node);
        } else {
            stack.push_back(tree.Child(e.node, 1));
            stack.push_back(tree.Child(e.node, 0));
            RefineDepthFirst(tree, profile, x, nx, crit, thr, stack, &result, count);
        }
    }
    return result;
}

/// The gather sum Mo = sum_C (accepted) K(x - P_C, n_C, nx) Phi_C + sum_leaves sum_j K(x - x_j,
/// n_j, nx) E_j A_j for camera point x with normal nx. `visited` (optional) accumulates the
/// number of nodes visited and samples summed exactly.
///
/// Constant threshold (!crit.DependsOnEstimate()): one depth-first refinement from the root.
/// Threshold relative to the estimate: two phases, so that the priority queue - and the kernel
/// evaluation of every node it holds, refined or not - is paid only for a small cut:
///   1. lightcuts-style refinement with the max-heap against the coarse threshold
///      crit.EstimateSlack() * Threshold(running estimate), which gives the estimate Mo_est of
///      that cut (within about the slack times delta of Mo);
///   2. the threshold is frozen at thr = Threshold(Mo_est): every node of the phase-1 cut whose
///      score is at most thr is accepted with the estimate phase 1 computed, the others are
///      refined depth-first against thr (RefineDepthFirst).
/// So every node costs one bound, and only the accepted ones (and the phase-1 cut) a kernel
/// evaluation; the result is a fixed function of the tree, x and the criterion (the heap's
/// order is total: ties broken by node index), whatever the thread count.
template <class Tree, class Criterion>
RGB Gather(const Tree &tree, const DiffusionProfile &profile, Vec3f x, Vec3f nx, const Criterion &crit,
           GatherWork &work, int64_t *visited) {
    int64_t count = 0;
    RGB result;
    work.stack.clear();
    if (!crit.DependsOnEstimate()) {
        work.stack.push_back(tree.Root());
        RefineDepthFirst(tree, profile, x, nx, crit, crit.Threshold(RGB()), work.stack, &result, &count);
    } else {
        // Phase 1: the coarse cut, refined in order of decreasing score.
        const float slack = crit.EstimateSlack();
        RGB exact;
        const RGB estimate = CoarseCut(tree, profile, x, nx, crit, slack, work, &exact, &count);
        // Phase 2 (unless phase 1 already refined against the final threshold): the cut against
        // the threshold frozen at phase 1's estimate.
        result = slack <= 1 ? estimate
                            : RefineCoarseCut(tree, profile, x, nx, crit, crit.Threshold(estimate), exact, work, &count);
    }
    if (visited) *visited += count;
    return result;
}

}  // namespace dms::detail

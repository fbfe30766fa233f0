// dms/methods/sc_pass.h: Pass 2 of Dual-Matrix Sampling, the Surface-to-Camera reconstruction (paper
// Sec. 4.2): per camera sample, a cut of the sample hierarchy is refined from the object's root,
// and the representatives of the cut's nodes are summed,
//     L(x) = ExitFactor(x) * [ sum_{accepted C} R_d(|x - P_C|) Phi_C + sum_{leaves} sum_j R_d(|x - x_j|) E_j A_j ].
// The traversal is one algorithm, generic over the acceptance criterion:
//   Eq4 (DMS): the error bound  RdUpperBound(dist(x, box_C)) * Phi_C  (max channel), dist = 0
//              when x is inside the box; refine while it exceeds the threshold;
//   MaxSolidAngle (Jensen-Buhler, Eq. 5): accept when A_C / |x - P_C|^2 < threshold and x is
//              outside box_C.
// With a constant threshold (MSA, an absolute delta, or delta 0) the accepted set does not depend
// on the order: one depth-first refinement from the root. A threshold relative to the estimate of
// the gather (lightcuts-style) is evaluated in two phases: a max-heap refines a coarse cut, node
// of largest score first, until every score is within 16x the threshold of the running estimate;
// then the threshold is frozen at that of the coarse cut's estimate, and every node of the cut is
// accepted or refined depth-first against it. A node costs one bound; only the accepted ones
// (and the small coarse cut) cost a kernel evaluation. Leaves whose score exceeds the threshold
// are summed sample by sample, exactly. An accepted node's estimate is second order by default
// (GatherSettings::secondOrder): K(x - P_C) plus 1/2 tr(H_K Sigma_C), Sigma_C the flux-weighted
// covariance of the node's samples about P_C (DiffusionProfile::KernelSpread), capped by the
// node's bound.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <dms/export.h>
#include <dms/geometry.h>
#include <dms/multiple_scattering.h>
#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>
#include <dms/spectrum.h>

namespace dms {

enum class GatherCriterion {
    Eq4,           ///< DMS error bound (paper Eq. 4)
    MaxSolidAngle  ///< Jensen-Buhler solid-angle proxy (paper Eq. 5)
};

struct GatherSettings {
    GatherCriterion criterion = GatherCriterion::Eq4;
    /// Eq4: delta (relative fraction, or radiance W/(m^2 sr) if !relative). MaxSolidAngle:
    /// maxerror (sr). >= 0; 0 refines every node with a non-zero score down to its leaves.
    float threshold = 0.01f;
    /// Eq4 only: threshold relative to the running estimate of the camera sample's value.
    bool relative = true;
    /// Eq4 relative only: the running estimate never counts as less than this (units of the
    /// gather sum Mo, W/m^2), so a zero or tiny estimate cannot force refinement to the leaves:
    /// accept when bound <= threshold * max(MaxComponent(Mo_est), floor). >= 0.
    float floor = 0;
    /// Eq4 with the oriented kernel: a node the distance-only bound over every normal would refine
    /// is re-bounded with its normal cone and the camera sample's normal
    /// (DiffusionProfile::KernelUpperBound(KernelPairRangeOf(x, n, box, cone)), the bound Arbree's
    /// Eq. 6 uses) and refined only if that bound
    /// still exceeds the threshold; false: the distance-only bound. The planar kernel ignores it.
    bool normalCones = false;
    /// The second-order node estimate: an accepted node C contributes
    /// KernelSpread(x - P_C, n_C, n_x, Sigma_C) Phi_C (DiffusionProfile::KernelSpread), Sigma_C
    /// the flux-weighted covariance of its sample positions about P_C (computed per call of
    /// SurfaceToCamera / GatherIrradiance from the irradiance, a separate array of 24 bytes per
    /// node), in place of K(x - P_C, n_C, n_x) Phi_C, which underestimates the sum of a convex
    /// kernel. Both criteria. Exact leaf sums are unchanged, so threshold 0 stays exact.
    bool secondOrder = true;
};

/// The gather sum Mo(x) = sum over the final cut (see the header comment), WITHOUT the exit
/// factor, for camera point x with unit normal n (out of the medium; the oriented kernel uses it)
/// on the object whose hierarchy root is `root`. `samples` is the set
/// the hierarchy was built on (reordered by it) and `irradiance[j]` the pass-1 irradiance of
/// samples[j]; the hierarchy must have been refitted with it (node flux and representatives).
/// `exitFactor` is only used to turn an absolute Eq4 delta (radiance) into the units of Mo.
/// `visited` (optional) accumulates nodes visited plus samples summed at leaves. Thread-safe.
DMS_EXPORT RGB GatherIrradiance(const SampleHierarchy &hierarchy,
                                std::span<const SurfaceSample> samples,
                                std::span<const RGB> irradiance, uint32_t root,
                                const DiffusionProfile &profile, Vec3f x, Vec3f n, float exitFactor,
                                const GatherSettings &settings, int64_t *visited = nullptr);

/// Pass 2 over every camera sample of `scene`: radiance[i] = ExitFactor(profile, cos(n_i, wo_i),
/// norm) * GatherIrradiance(...) from the root of the sample's object (no samples on the
/// object: 0). Parallel over camera samples (TBB); bit-identical for any thread count.
/// Non-finite results are replaced by 0 and counted in *nonfinite. `progress` (optional): stage
/// "rendering", counted in camera samples. Throws
/// std::invalid_argument on a camera sample of an unknown object, mismatched sizes or an invalid
/// threshold.
DMS_EXPORT std::vector<RGB> SurfaceToCamera(const SampleHierarchy &hierarchy,
                                            std::span<const SurfaceSample> samples,
                                            std::span<const RGB> irradiance,
                                            const SceneInput &scene, ExitNormalization norm,
                                            const GatherSettings &settings,
                                            int64_t *gatherNodes = nullptr,
                                            int64_t *nonfinite = nullptr,
                                            const ProgressCallback &progress = {});

}  // namespace dms

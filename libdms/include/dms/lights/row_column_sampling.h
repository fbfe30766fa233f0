// dms/lights/row_column_sampling.h: shading non-translucent diffuse surfaces from the VPLs with matrix
// row-column sampling (Hasan, Pellacini & Bala 2007), as the paper does for the opaque parts of
// its scenes (Hasan et al. 2007).
//
// The matrix: rows = shading points, columns = VPLs, entry (i, k) = VplIrradiance(k -> i) * V.
// MRCS samples r rows, computes that reduced matrix exactly (one shadow ray per entry), clusters
// its columns into c clusters (2/3 by sampling clustering, 1/3 by top-down splitting), picks one
// representative light per cluster (probability proportional to its reduced column norm,
// weighted by sum of norms / norm of the representative) and evaluates those representatives at
// every shading point: c shadow rays per point instead of one per VPL. Columns that are zero in
// every sampled row fill the clusters left over as groups of consecutive VPL indices, each with
// a uniformly drawn representative (weight = group size), so no VPL is ever dropped.
//
// Interleaved shading (ShadeDiffuseMrcsInterleaved): when the caller only needs a weighted sum
// per group of points (the sub-pixel samples of one pixel), every representative is evaluated at
// ONE point of each group instead of at all of them, so a pixel costs c shadow rays whatever its
// number of samples (interleaved sampling, Keller & Heidrich 2001, applied to the clusters of
// MRCS). See ShadingGroups for the estimator.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <dms/export.h>
#include <dms/geometry.h>
#include <dms/light_samples.h>
#include <dms/scene_input.h>
#include <dms/spectrum.h>

namespace dms {

/// A point of a diffuse (Lambertian) surface to shade. Outgoing radiance is
/// reflectance / pi * irradiance, the same in every direction.
struct ShadingPoint {
    Vec3f p;          ///< position, scene units
    Vec3f n;          ///< unit shading normal on the side light arrives from
    RGB reflectance;  ///< diffuse albedo in [0, 1]
};

/// Options of ShadeDiffuseMrcs.
struct DMS_EXPORT MrcsOptions {
    /// Sampled rows r (stratified over the shading points' order: one per block of N/r).
    int rows = 300;
    /// Light clusters c (= shadow rays per shading point). With c >= #VPLs the result is exact.
    int columns = 300;
    /// Fraction of the clusters made by sampling clustering; the rest by top-down splitting.
    float samplingFraction = 2.f / 3.f;
    /// Per-channel representative weights (as LightSlice) or one scalar weight (unbiased).
    bool perChannelWeights = true;
    /// All randomness (row choice, centre sampling, representatives).
    uint64_t seed = 0;
    /// Squared distance clamp of the VPL 1/d^2 singularity, scene units^2 (0: none).
    float clampDistance2 = 0;
    /// Shadow-ray start/end offset, scene units.
    float rayEpsilon = 1e-4f;

    bool IsValid(std::string *why) const;
};

/// Work counters of the shading functions.
struct MrcsStats {
    int64_t shadowRays = 0;  ///< occlusion queries traced (reduced matrix + full columns)
    int64_t reducedMatrixRays = 0;  ///< the part of shadowRays spent on the reduced matrix
    int64_t rows = 0;        ///< reduced rows actually used
    int64_t clusters = 0;    ///< light clusters (representative columns)
};

/// Outgoing radiance (reflectance / pi * irradiance, RGB) of every shading point lit by
/// `lights` with visibility, by matrix row-column sampling. Deterministic for options.seed and
/// independent of the number of threads. Throws std::invalid_argument on invalid options.
/// `stats` is optional.
DMS_EXPORT std::vector<RGB> ShadeDiffuseMrcs(std::span<const ShadingPoint> points,
                                             std::span<const Vpl> lights,
                                             const Visibility &visibility,
                                             const MrcsOptions &options,
                                             MrcsStats *stats = nullptr);

/// Points whose radiance is only needed as a weighted sum per group: group g is the points
/// [offsets[g], offsets[g + 1]), its sum is S_g = sum_p weights[p] * L_p (a pixel: its diffuse
/// sub-pixel samples, direct or seen in a mirror, weighted by their share of the pixel).
///
/// Estimator: in a group of total weight W, cluster j (of c) goes to the point whose interval of
/// the cumulative weights contains W * frac(v + j / c), v uniform per group (systematic sampling:
/// cluster j lands on point p with probability weights[p] / W, and the clusters of a group are
/// stratified over its points). The result for p is (W / weights[p]) * reflectance_p / pi * (the
/// weighted representatives sent to p), so E[result_p] = the MRCS radiance of p and the weighted
/// group sum contains every cluster exactly once.
struct DMS_EXPORT ShadingGroups {
    std::span<const uint32_t> offsets;  ///< groups + 1 entries: 0, ..., points.size(), non-decreasing
    std::span<const float> weights;     ///< one per point, finite and > 0; empty: all 1
    /// Checks the spans against `numPoints`.
    bool IsValid(size_t numPoints, std::string *why) const;
};

/// Interleaved matrix row-column sampling: the reduced matrix and clusters of ShadeDiffuseMrcs
/// (the same rows, clusters and representatives for the same options), each representative
/// evaluated at one point per group (ShadingGroups). Per-point results are unbiased for the
/// per-point MRCS radiance but noisy; use them only through the groups' weighted sums. With
/// options.columns >= #VPLs every VPL is its own cluster (each evaluated at one point per group).
/// Shadow rays go to the visibility service light by light over blocks of consecutive groups
/// (coherent batches). Deterministic for options.seed and independent of the number of threads.
/// Throws std::invalid_argument on invalid options or groups.
DMS_EXPORT std::vector<RGB> ShadeDiffuseMrcsInterleaved(std::span<const ShadingPoint> points,
                                                        const ShadingGroups &groups,
                                                        std::span<const Vpl> lights,
                                                        const Visibility &visibility,
                                                        const MrcsOptions &options,
                                                        MrcsStats *stats = nullptr);

/// The same radiance with every VPL at every point (one shadow ray per lit entry): the
/// reference for ShadeDiffuseMrcs. Uses options.clampDistance2 and options.rayEpsilon only.
DMS_EXPORT std::vector<RGB> ShadeDiffuseExact(std::span<const ShadingPoint> points,
                                              std::span<const Vpl> lights,
                                              const Visibility &visibility,
                                              const MrcsOptions &options,
                                              MrcsStats *stats = nullptr);

}  // namespace dms

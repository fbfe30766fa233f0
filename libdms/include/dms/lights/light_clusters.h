// dms/lights/light_clusters.h: irradiance at receivers (surface samples) from many VPLs.
//
// The Light-to-Surface matrix of the paper (Sec. 3.1) has one row per surface sample and one
// column per VPL; entry (j, k) is the irradiance VPL k delivers to sample j through its Fresnel
// entry factor:
//     E_jk = Ft(eta_j, cos theta_jk) * VplIrradiance(k -> j) * V(k, j).
// An IrradianceEstimator approximates the row sums E_j = sum_k E_jk. The paper uses LightSlice
// (Ou & Pellacini 2011) and notes that "LightSlice can be replaced with any other light
// importance sampling algorithm" (Sec. 4.1): this header is that seam. Two implementations:
//
//   LightSliceEstimator     the paper's choice: global + per-slice light clustering
//   ExactIrradianceEstimator every light at every receiver (for exactness tests)
//
// Receivers are grouped into slices (the DMS pass uses its surface clusters); an estimate for a
// point is always made "as a member of slice s", i.e. with slice s's light clusters.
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

/// Points that receive light: positions, unit normals (pointing out of the medium, i.e. towards
/// the side light arrives from) and the relative IOR of the Fresnel entry factor. All spans have
/// the same length, except `eta`, which may be empty (eta = 1 everywhere: no Fresnel factor,
/// plain irradiance). The host owns the memory.
struct DMS_EXPORT ReceiverSet {
    std::span<const Vec3f> p;
    std::span<const Vec3f> n;
    std::span<const float> eta;  ///< empty or p.size(); eta > 0 (medium IOR / outside IOR)

    size_t size() const { return p.size(); }
    float Eta(size_t i) const { return eta.empty() ? 1.f : eta[i]; }
    /// False (with a reason) if the span lengths disagree or an eta is not positive and finite.
    bool IsValid(std::string *why) const;
};

/// A slice: the receivers with indices [begin, end) of a ReceiverSet. Slices must be non-empty
/// and should not overlap; they need not cover every receiver. (A BVH cut of surface samples
/// stored in tree order gives contiguous ranges directly; clusters given as ranges of a
/// permutation `order` become slices of a ReceiverSet gathered in that order.)
struct Slice {
    uint32_t begin = 0, end = 0;
    uint32_t size() const { return end - begin; }
};

/// One representative light of a light cluster and the RGB weight that scales its
/// contribution (the cluster estimate is weight * E_j,light).
struct WeightedLight {
    uint32_t light = 0;  ///< index into the VPL span given to Prepare
    RGB weight;
};

/// Work done by IrradianceEstimator::Prepare.
struct IrradiancePrepareStats {
    int64_t shadowRays = 0;      ///< occlusion queries traced (reduced matrix)
    int64_t reducedRows = 0;     ///< rows of the reduced matrix (representative receivers)
    int64_t globalClusters = 0;  ///< clusters of the global clustering (incl. the zero cluster)
    int64_t lightClusters = 0;   ///< light clusters summed over all slices
    /// Wall-clock seconds of the stages (LightSlice; 0 for estimators without them).
    struct Seconds {
        double reducedMatrix = 0;     ///< representative receivers x all lights (shadow rays)
        double globalClustering = 0;  ///< column norms + sampling clustering
        double refinement = 0;        ///< slice neighbours + per-slice splitting + representatives
    } seconds;
};

/// Per-scene light sampler for irradiance at receivers. Prepare once, then Estimate from any
/// number of threads (Estimate is const and thread-safe; it may itself run a parallel loop).
/// The lights span and the Visibility given to Prepare must outlive all Estimate calls.
class DMS_EXPORT IrradianceEstimator {
  public:
    virtual ~IrradianceEstimator();

    /// Builds the per-slice light sampling for `receivers` partitioned into `slices`.
    /// Throws std::invalid_argument on inconsistent input (bad spans, empty or out-of-range
    /// slices). `stats` is optional.
    virtual void Prepare(const ReceiverSet &receivers, std::span<const Slice> slices,
                         std::span<const Vpl> lights, const Visibility &visibility,
                         IrradiancePrepareStats *stats = nullptr) = 0;

    /// Irradiance (W/m^2 after the Fresnel entry factor, RGB) at points[indices[k]] estimated
    /// with slice `slice`'s lights, written to irradiance[k] (indices.size() ==
    /// irradiance.size()). `points` may be the prepared receivers or any other points (e.g. a
    /// cluster's members). Shadow rays are batched through Visibility::Occluded. Returns the
    /// number of shadow rays traced. Throws std::invalid_argument on a bad slice or index.
    virtual int64_t Estimate(const ReceiverSet &points, std::span<const uint32_t> indices,
                             uint32_t slice, std::span<RGB> irradiance) const = 0;

    /// Number of slices given to the last Prepare.
    virtual size_t NumSlices() const = 0;

    /// Convenience: one point (p, n, eta), returns its irradiance; adds its rays to *rays.
    RGB EstimateIrradiance(Vec3f p, Vec3f n, float eta, uint32_t slice,
                           int64_t *rays = nullptr) const;
};

/// Options of ExactIrradianceEstimator.
struct DMS_EXPORT ExactIrradianceOptions {
    /// Squared distance clamp of the VPL 1/d^2 singularity, scene units^2 (0: none).
    float clampDistance2 = 0;
    /// Shadow-ray start/end offset, scene units.
    float rayEpsilon = 1e-4f;
    bool IsValid(std::string *why) const;
};

/// Every light at every point with one shadow ray per visible-side light: the exact row sums of
/// the Light-to-Surface matrix (the "exactlights" switch of the DMS pass). Slices only matter
/// for validating the slice index.
class DMS_EXPORT ExactIrradianceEstimator final : public IrradianceEstimator {
  public:
    /// Throws std::invalid_argument if `options` is invalid.
    explicit ExactIrradianceEstimator(const ExactIrradianceOptions &options = {});
    void Prepare(const ReceiverSet &receivers, std::span<const Slice> slices,
                 std::span<const Vpl> lights, const Visibility &visibility,
                 IrradiancePrepareStats *stats = nullptr) override;
    int64_t Estimate(const ReceiverSet &points, std::span<const uint32_t> indices, uint32_t slice,
                     std::span<RGB> irradiance) const override;
    size_t NumSlices() const override { return numSlices; }

  private:
    ExactIrradianceOptions options;
    std::span<const Vpl> lights;
    const Visibility *visibility = nullptr;
    size_t numSlices = 0;
};

/// Options of LightSliceEstimator (defaults: the LightSlice authors' code, budget as the
/// paper's Table 2 "Num. LC" range).
struct DMS_EXPORT LightSliceOptions {
    /// Light clusters per slice (= shadow rays per estimated receiver). Table 2: 190-1200.
    /// With budget >= number of lights every light is its own cluster (exact).
    int budget = 300;
    /// Slices whose reduced rows drive a slice's refinement, including the slice itself.
    int neighbours = 8;
    /// The global clustering has round(globalFraction * budget) clusters (at least 1).
    float globalFraction = 0.3f;
    /// Representative receivers (reduced-matrix rows) per slice, drawn at random in the slice.
    int repsPerSlice = 1;
    /// Representatives are drawn with probability proportional to their scalar column norm.
    /// true (the authors' code): the weight is (sum of the cluster's column norms) / (norm of
    /// the representative) per RGB channel - low variance, but biased where a cluster mixes
    /// light colours. false: the scalar-norm ratio on all channels, exactly unbiased over the
    /// random choices (identical to true for grey lights).
    bool perChannelWeights = true;
    /// All randomness (representative receivers, global clustering, representative lights).
    uint64_t seed = 0;
    /// Squared distance clamp of the VPL 1/d^2 singularity, scene units^2 (0: none); the same
    /// clamp is used in the reduced matrix and in every estimate.
    float clampDistance2 = 0;
    /// Shadow-ray start/end offset, scene units.
    float rayEpsilon = 1e-4f;

    bool IsValid(std::string *why) const;
};

/// LightSlice (Ou & Pellacini 2011) over given slices, as the paper uses it (Sec. 4.1):
///  1. `repsPerSlice` random receivers per slice form the rows of a reduced matrix
///     (rows x lights, one shadow ray per entry, Fresnel entry factor included);
///  2. a global MRCS sampling clustering of its columns into globalFraction * budget clusters
///     (columns that are zero in every row are kept apart: after step 3 they fill the unused
///     budget as groups of consecutive light indices, at least one group);
///  3. per slice, the clusters are split (max-heap on the cost over the rows of the slice's
///     `neighbours` nearest slices; split by projection on the line through the two
///     largest-norm columns, at the midpoint of the projected range) until `budget` clusters;
///  4. per cluster one representative light, drawn with probability proportional to its global
///     column norm (uniformly in a zero group, weight = group size) and weighted as in
///     LightSliceOptions.
/// Estimate then sums weight * E(rep) with one shadow ray per cluster.
///
/// Cost: Prepare traces rows x lights shadow rays and holds the reduced matrix (16 bytes per
/// entry) until it returns; slice neighbours are found by brute force (O(slices^2)).
/// Deterministic for a seed and independent of the number of threads.
class DMS_EXPORT LightSliceEstimator final : public IrradianceEstimator {
  public:
    /// Throws std::invalid_argument if `options` is invalid.
    explicit LightSliceEstimator(const LightSliceOptions &options = {});
    void Prepare(const ReceiverSet &receivers, std::span<const Slice> slices,
                 std::span<const Vpl> lights, const Visibility &visibility,
                 IrradiancePrepareStats *stats = nullptr) override;
    int64_t Estimate(const ReceiverSet &points, std::span<const uint32_t> indices, uint32_t slice,
                     std::span<RGB> irradiance) const override;
    size_t NumSlices() const override { return sliceOffsets.empty() ? 0 : sliceOffsets.size() - 1; }

    /// The representative lights of a slice (after Prepare); their count is the slice's number
    /// of light clusters.
    std::span<const WeightedLight> SliceLights(uint32_t slice) const;

  private:
    LightSliceOptions options;
    std::span<const Vpl> lights;
    const Visibility *visibility = nullptr;
    std::vector<size_t> sliceOffsets;  ///< slice s owns sliceLights[off[s], off[s+1])
    std::vector<WeightedLight> sliceLights;
};

}  // namespace dms

// Internal building blocks shared by LightSlice (light_clusters.h) and matrix row-column
// sampling (row_column_sampling.h): the Fresnel entry factor, batched
// evaluation of light contributions, and the column clustering of a reduced matrix
// (Hasan et al. 2007; Ou & Pellacini 2011). Not installed.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <dms/lights/light_clusters.h>
#include <dms/light_samples.h>
#include <dms/scene_input.h>
#include <dms/spectrum.h>
#include <dms/util/random.h>

#include "util/shadow_ray_batch.h"

namespace dms::lightclustering {

/// Shared argument checks of the estimators' Prepare(): valid receivers, non-empty in-range
/// slices. Throws std::invalid_argument naming `who`.
inline void ValidateReceiversAndSlices(const ReceiverSet &receivers, std::span<const Slice> slices,
                                       const char *who) {
    std::string why;
    if (!receivers.IsValid(&why)) throw std::invalid_argument(why);
    for (const Slice &s : slices)
        if (s.begin >= s.end || s.end > receivers.size())
            throw std::invalid_argument(std::string(who) + ": empty or out-of-range slice");
}

// ---- physics --------------------------------------------------------------------------------

/// dms::EntryTransmittance (dms/diffusion/profile.h: 1 - unpolarized dielectric Fresnel reflectance for
/// light arriving at cosine cosThetaI from outside a medium of relative IOR eta), exactly 1 for
/// eta == 1 (no interface: plain irradiance).
float EntryFresnelTransmittance(float eta, float cosThetaI);

// ---- batched evaluation ----------------------------------------------------------------------

/// Batched shadow rays carrying RGB entries (one batch per thread / call).
using ShadowBatch = detail::ShadowRayBatch<RGB>;

/// Lighting parameters common to all evaluations.
struct EvalParams {
    std::span<const Vpl> lights;
    const Visibility *visibility = nullptr;
    float clampDistance2 = 0;
    float rayEpsilon = 1e-4f;
};

/// Unoccluded entry Ft(eta, cos) * VplIrradiance(l -> (p, n)) and its shadow ray in *ray; black
/// (no ray needed) if the light cannot reach the point or the value is not finite.
RGB UnoccludedEntry(const Vpl &l, Vec3f p, Vec3f n, float eta, const EvalParams &params,
                    ShadowRay *ray);

/// E_k = Ft(eta, cos) * VplIrradiance(k -> (p, n)) * V for every light k, into row[k]
/// (row.size() == lights.size()). Returns the number of shadow rays traced.
int64_t EvaluateRow(Vec3f p, Vec3f n, float eta, const EvalParams &params, std::span<RGB> row,
                    ShadowBatch *batch);

/// sum_k weight_k * E_{light_k} for the given weighted lights, one shadow ray per light whose
/// unoccluded contribution is not black, summed in list order. Returns the rays via *rays.
RGB SumWeightedLights(Vec3f p, Vec3f n, float eta, std::span<const WeightedLight> lights,
                      const EvalParams &params, ShadowBatch *batch, int64_t *rays);

/// Same with every light at weight 1 (the exact row sum).
RGB SumAllLights(Vec3f p, Vec3f n, float eta, const EvalParams &params, ShadowBatch *batch,
                 int64_t *rays);

// ---- column clustering (Hasan et al. 2007) ------------------------------------------------------

/// A dense matrix stored by columns: column i is data[i*dim, (i+1)*dim); inside a column,
/// entry (row j, channel c) is at j*channels + c. Channels are clustered jointly but their
/// costs are summed per channel.
struct ColumnMatrix {
    size_t numColumns = 0;
    int channels = 1;
    size_t dim = 0;  ///< rows * channels
    std::vector<float> data;
    const float *Column(size_t i) const { return data.data() + i * dim; }
};

using Cluster = std::vector<uint32_t>;

/// MRCS sampling clustering of all columns into at most `numClusters` clusters: centres drawn
/// with probability proportional to alpha_i = sum_j d(i, j), weighted 1/(numClusters p_i),
/// then every column goes to the centre minimising w_k d(k, i). Columns of zero norm are not
/// clustered but returned in *zeroColumns. Deterministic for `seed`.
std::vector<Cluster> SamplingClustering(const ColumnMatrix &m, int numClusters, uint64_t seed,
                                        Cluster *zeroColumns);

/// Per-column, per-channel norms over all rows of a row-major (numRows x m) RGB matrix.
std::vector<RGB> RowMajorColumnNorms(const std::vector<RGB> &matrix, size_t numRows, size_t m);

/// Column-major copy of the rows `rowIds` of a row-major (rows x m) RGB matrix, with channels 3
/// (RGB entries) or 1 (the RGB length of each entry, as the LightSlice authors' global step).
ColumnMatrix ToColumns(const std::vector<RGB> &matrix, size_t m, std::span<const uint32_t> rowIds,
                       int channels);

/// Per-column, per-channel norms of m (numColumns * channels values).
std::vector<float> ChannelNorms(const ColumnMatrix &m);

/// Clustering cost sum_c [ (sum_i ||rho_ic||)^2 - ||sum_i rho_ic||^2 ] of a set of columns.
double ClusterCost(const ColumnMatrix &m, std::span<const float> channelNorms,
                   std::span<const uint32_t> members);

/// Top-down refinement: repeatedly split the cluster of highest cost (by projection on the line
/// through its two largest-norm columns, cut at the midpoint of the projected range; median
/// split if that leaves a side empty) until there are `budget` clusters (counting
/// `fixedClusters` extra ones the caller keeps aside) or no cluster has positive cost.
std::vector<Cluster> RefineClusters(const ColumnMatrix &m, std::vector<Cluster> clusters,
                                    size_t budget, size_t fixedClusters);

/// Splits the zero-norm columns (no reduced row sees them) into `chunks` (>= 1) contiguous
/// groups of light indices: a representative drawn uniformly per group keeps the estimate
/// unbiased and spends otherwise unused budget on stratification. Empty input: no clusters.
std::vector<Cluster> SplitZeroColumns(const Cluster &zero, size_t chunks);

/// One representative of a cluster, drawn with probability proportional to the scalar norm
/// |globalNorms[i]| (uniformly if all are zero), weighted so that the estimate is the cluster
/// sum (per channel or scalar, see LightSliceOptions::perChannelWeights).
WeightedLight PickRepresentative(std::span<const uint32_t> members,
                                 std::span<const RGB> globalNorms, bool perChannelWeights,
                                 Rng &rng);

// ---- estimate driver -------------------------------------------------------------------------

/// Shared Estimate driver: checks arguments, then evaluates `sum(p, n, eta, batch, &rays)` for
/// every requested point in parallel (per-point work: thread-count independent). Only the
/// requested points are validated (an Estimate per cluster must not cost O(all points)).
template <typename SumFn>
int64_t EstimatePoints(const ReceiverSet &points, std::span<const uint32_t> indices,
                       uint32_t slice, size_t numSlices, std::span<RGB> irradiance, SumFn &&sum) {
    if (points.n.size() != points.p.size() ||
        (!points.eta.empty() && points.eta.size() != points.p.size()))
        throw std::invalid_argument("Estimate: ReceiverSet spans differ in size");
    if (slice >= numSlices) throw std::invalid_argument("Estimate: slice index out of range");
    if (indices.size() != irradiance.size())
        throw std::invalid_argument("Estimate: indices and irradiance differ in size");
    for (uint32_t i : indices)
        if (i >= points.size() || !(points.Eta(i) > 0) || !std::isfinite(points.Eta(i)))
            throw std::invalid_argument("Estimate: point index out of range or bad eta");
    std::atomic<int64_t> rays{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, indices.size(), 16), [&](const auto &r) {
        ShadowBatch batch;
        int64_t local = 0;
        for (size_t k = r.begin(); k != r.end(); ++k) {
            uint32_t i = indices[k];
            irradiance[k] = sum(points.p[i], points.n[i], points.Eta(i), &batch, &local);
        }
        rays += local;
    });
    return rays.load();
}

}  // namespace dms::lightclustering

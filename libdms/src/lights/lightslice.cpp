// LightSliceEstimator: LightSlice (Ou & Pellacini 2011) over given slices of receivers, as the
// paper uses it for irradiance at surface samples (Sec. 4.1).
#include <dms/lights/light_clusters.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <dms/util/timer.h>

#include "lights/light_clustering_internal.h"

namespace dms {

using namespace lightclustering;

namespace {

// RNG streams (one per purpose, each keyed by the item index).
constexpr uint64_t kStreamRows = 11, kStreamGlobal = 12, kStreamReps = 13;

/// Rows of the reduced matrix: `reps` distinct random receivers per slice (all if fewer).
/// rowBegin[s] .. rowBegin[s+1] are slice s's rows.
struct ReducedRows {
    std::vector<uint32_t> receiver;
    std::vector<uint32_t> rowBegin;
};

ReducedRows PickRepresentativeReceivers(std::span<const Slice> slices, int reps, uint64_t seed) {
    ReducedRows rows;
    rows.rowBegin.push_back(0);
    for (size_t s = 0; s < slices.size(); ++s) {
        const Slice &sl = slices[s];
        size_t first = rows.receiver.size();
        if (sl.size() <= uint32_t(reps)) {
            for (uint32_t i = sl.begin; i < sl.end; ++i) rows.receiver.push_back(i);
        } else {
            Rng rng(seed, s, kStreamRows);
            while (rows.receiver.size() - first < size_t(reps)) {
                uint32_t i = sl.begin + rng.UniformInt(sl.size());
                if (std::find(rows.receiver.begin() + first, rows.receiver.end(), i) ==
                    rows.receiver.end())
                    rows.receiver.push_back(i);
            }
        }
        rows.rowBegin.push_back(uint32_t(rows.receiver.size()));
    }
    return rows;
}

/// The reduced matrix, row-major (rows x lights), one shadow ray per non-black entry.
std::vector<RGB> ReducedMatrix(const ReceiverSet &receivers, const ReducedRows &rows,
                               const EvalParams &params, int64_t *rays) {
    size_t m = params.lights.size();
    std::vector<RGB> matrix(rows.receiver.size() * m);
    std::atomic<int64_t> count{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rows.receiver.size()), [&](const auto &r) {
        ShadowBatch batch;
        for (size_t j = r.begin(); j != r.end(); ++j) {
            uint32_t i = rows.receiver[j];
            count += EvaluateRow(receivers.p[i], receivers.n[i], receivers.Eta(i), params,
                                 std::span<RGB>(matrix.data() + j * m, m), &batch);
        }
    });
    *rays += count.load();
    return matrix;
}

/// The k nearest slices of every slice (itself first) in the authors' 6D descriptor space:
/// (position-box centre, mean normal * s), s = average side of the receivers' box / 8.
std::vector<std::vector<uint32_t>> SliceNeighbours(const ReceiverSet &receivers,
                                                   std::span<const Slice> slices, int k) {
    size_t S = slices.size();
    std::vector<Vec3f> centre(S), normal(S);
    Bounds3f all;
    for (size_t s = 0; s < S; ++s) {
        Bounds3f b;
        Vec3f nsum;
        for (uint32_t i = slices[s].begin; i < slices[s].end; ++i) {
            b.Extend(receivers.p[i]);
            nsum += receivers.n[i];
        }
        all.Extend(b);
        centre[s] = b.Centroid();
        float len = Length(nsum);
        normal[s] = len > 0 ? nsum / len : Vec3f();
    }
    Vec3f diag = all.Diagonal();
    float scale = (diag.x + diag.y + diag.z) / 3.f / 8.f;
    size_t kk = std::min(size_t(k), S);
    std::vector<std::vector<uint32_t>> out(S);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, S), [&](const auto &r) {
        std::vector<std::pair<float, uint32_t>> d(S);
        for (size_t s = r.begin(); s != r.end(); ++s) {
            for (size_t t = 0; t < S; ++t) {
                float d2 = DistanceSquared(centre[s], centre[t]) +
                           scale * scale * DistanceSquared(normal[s], normal[t]);
                d[t] = {t == s ? -1.f : d2, uint32_t(t)};  // the slice itself always first
            }
            std::partial_sort(d.begin(), d.begin() + kk, d.end());
            for (size_t q = 0; q < kk; ++q) out[s].push_back(d[q].second);
        }
    });
    return out;
}

}  // namespace

LightSliceEstimator::LightSliceEstimator(const LightSliceOptions &o) : options(o) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument("LightSliceOptions: " + why);
}

std::span<const WeightedLight> LightSliceEstimator::SliceLights(uint32_t slice) const {
    if (size_t(slice) + 1 >= sliceOffsets.size())
        throw std::invalid_argument("LightSliceEstimator::SliceLights: slice out of range");
    return std::span<const WeightedLight>(sliceLights.data() + sliceOffsets[slice],
                                          sliceOffsets[slice + 1] - sliceOffsets[slice]);
}

void LightSliceEstimator::Prepare(const ReceiverSet &receivers, std::span<const Slice> slices,
                                  std::span<const Vpl> lights_, const Visibility &vis,
                                  IrradiancePrepareStats *stats) {
    lightclustering::ValidateReceiversAndSlices(receivers, slices, "LightSliceEstimator");
    lights = lights_;
    visibility = &vis;
    size_t S = slices.size(), m = lights.size();
    IrradiancePrepareStats st;
    std::vector<std::vector<WeightedLight>> perSlice(S);

    if (m <= size_t(options.budget)) {
        // Every light is its own cluster: the estimate is exact.
        std::vector<WeightedLight> all(m);
        for (size_t i = 0; i < m; ++i) all[i] = {uint32_t(i), RGB(1.f)};
        for (auto &ps : perSlice) ps = all;
        st.globalClusters = int64_t(m);
    } else {
        // 1. Reduced matrix: representative receivers x all lights.
        Timer timer;
        ReducedRows rows = PickRepresentativeReceivers(slices, options.repsPerSlice, options.seed);
        EvalParams params{lights, visibility, options.clampDistance2, options.rayEpsilon};
        std::vector<RGB> matrix = ReducedMatrix(receivers, rows, params, &st.shadowRays);
        size_t numRows = rows.receiver.size();
        st.reducedRows = int64_t(numRows);
        st.seconds.reducedMatrix = timer.Lap();
        std::vector<RGB> globalNorms = RowMajorColumnNorms(matrix, numRows, m);

        // 2. Global clustering (RGB length per entry), zero columns kept apart.
        Cluster zero;
        std::vector<Cluster> global;
        {
            std::vector<uint32_t> allRows(numRows);
            for (size_t j = 0; j < numRows; ++j) allRows[j] = uint32_t(j);
            ColumnMatrix scalar = ToColumns(matrix, m, allRows, 1);
            int numGlobal = std::max(1, int(std::lround(options.globalFraction * options.budget)));
            global = SamplingClustering(scalar, numGlobal,
                                        MixBits(options.seed ^ (kStreamGlobal << 56)), &zero);
        }
        st.globalClusters = int64_t(global.size() + (zero.empty() ? 0 : 1));
        st.seconds.globalClustering = timer.Lap();

        // 3. + 4. Per-slice refinement over the neighbours' rows, then representatives.
        std::vector<std::vector<uint32_t>> neighbours =
            SliceNeighbours(receivers, slices, options.neighbours);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, S), [&](const auto &r) {
            for (size_t s = r.begin(); s != r.end(); ++s) {
                std::vector<uint32_t> localRows;
                for (uint32_t t : neighbours[s])
                    for (uint32_t j = rows.rowBegin[t]; j < rows.rowBegin[t + 1]; ++j)
                        localRows.push_back(j);
                ColumnMatrix local = ToColumns(matrix, m, localRows, 3);
                std::vector<Cluster> refined =
                    RefineClusters(local, global, size_t(options.budget), zero.empty() ? 0 : 1);
                size_t spare = size_t(options.budget) - std::min(size_t(options.budget), refined.size());
                for (Cluster &z : SplitZeroColumns(zero, spare)) refined.push_back(std::move(z));
                Rng rng(options.seed, s, kStreamReps);
                for (const Cluster &c : refined)
                    perSlice[s].push_back(
                        PickRepresentative(c, globalNorms, options.perChannelWeights, rng));
            }
        });
        st.seconds.refinement = timer.Seconds();
    }

    sliceOffsets.assign(1, 0);
    sliceLights.clear();
    for (const auto &ps : perSlice) {
        sliceLights.insert(sliceLights.end(), ps.begin(), ps.end());
        sliceOffsets.push_back(sliceLights.size());
    }
    st.lightClusters = int64_t(sliceLights.size());
    if (stats) *stats = st;
}

int64_t LightSliceEstimator::Estimate(const ReceiverSet &points, std::span<const uint32_t> indices,
                                      uint32_t slice, std::span<RGB> irradiance) const {
    if (size_t(slice) + 1 >= sliceOffsets.size())
        throw std::invalid_argument("LightSliceEstimator::Estimate: slice out of range");
    std::span<const WeightedLight> reps = SliceLights(slice);
    EvalParams params{lights, visibility, options.clampDistance2, options.rayEpsilon};
    return EstimatePoints(points, indices, slice, NumSlices(), irradiance,
                          [&](Vec3f p, Vec3f n, float eta, ShadowBatch *b, int64_t *rays) {
                              return SumWeightedLights(p, n, eta, reps, params, b, rays);
                          });
}

}  // namespace dms

// Matrix row-column sampling (Hasan, Pellacini & Bala 2007) for diffuse, non-translucent
// surfaces lit by VPLs (algorithms.md Sec. 3).
#include <dms/row_column_sampling.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include "light_clustering_internal.h"

namespace dms {

using namespace lightclustering;

namespace {

constexpr uint64_t kStreamRows = 21, kStreamCentres = 22, kStreamReps = 23;

bool Fail(std::string *why, const char *msg) {
    if (why) *why = msg;
    return false;
}

void Check(const MrcsOptions &o) {
    std::string why;
    if (!o.IsValid(&why)) throw std::invalid_argument("MrcsOptions: " + why);
}

/// One row per stratum [k N / r, (k+1) N / r) of the points' order, uniformly inside it.
std::vector<uint32_t> SampleRows(size_t numPoints, int rows, uint64_t seed) {
    size_t r = std::min(numPoints, size_t(rows));
    std::vector<uint32_t> out(r);
    for (size_t k = 0; k < r; ++k) {
        size_t lo = k * numPoints / r, hi = (k + 1) * numPoints / r;
        Rng rng(seed, k, kStreamRows);
        out[k] = uint32_t(lo + rng.UniformInt(uint32_t(hi - lo)));
    }
    return out;
}

/// Reduced matrix (rows x lights, row-major), one shadow ray per lit entry.
std::vector<RGB> ReducedMatrix(std::span<const ShadingPoint> points, std::span<const uint32_t> rows,
                               const EvalParams &params, int64_t *rays) {
    size_t m = params.lights.size();
    std::vector<RGB> matrix(rows.size() * m);
    std::atomic<int64_t> count{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rows.size()), [&](const auto &r) {
        ShadowBatch batch;
        for (size_t j = r.begin(); j != r.end(); ++j) {
            const ShadingPoint &sp = points[rows[j]];
            count += EvaluateRow(sp.p, sp.n, 1.f, params, std::span<RGB>(matrix.data() + j * m, m),
                                 &batch);
        }
    });
    *rays += count.load();
    return matrix;
}

/// Column clustering of the reduced matrix and one representative per cluster.
std::vector<WeightedLight> RepresentativeColumns(const std::vector<RGB> &matrix, size_t numRows,
                                                 size_t m, const MrcsOptions &o) {
    std::vector<uint32_t> allRows(numRows);
    for (size_t j = 0; j < numRows; ++j) allRows[j] = uint32_t(j);
    Cluster zero;
    std::vector<Cluster> clusters;
    {
        ColumnMatrix scalar = ToColumns(matrix, m, allRows, 1);
        int numSampled = std::max(1, int(std::lround(o.samplingFraction * o.columns)));
        clusters = SamplingClustering(scalar, numSampled, MixBits(o.seed ^ (kStreamCentres << 56)),
                                      &zero);
    }
    ColumnMatrix rgb = ToColumns(matrix, m, allRows, 3);
    clusters = RefineClusters(rgb, std::move(clusters), size_t(o.columns), zero.empty() ? 0 : 1);
    size_t spare = size_t(o.columns) - std::min(size_t(o.columns), clusters.size());
    for (Cluster &z : SplitZeroColumns(zero, spare)) clusters.push_back(std::move(z));
    std::vector<RGB> norms = RowMajorColumnNorms(matrix, numRows, m);
    Rng rng(o.seed, 0, kStreamReps);
    std::vector<WeightedLight> reps;
    for (const Cluster &c : clusters) reps.push_back(PickRepresentative(c, norms, o.perChannelWeights, rng));
    return reps;
}

/// reflectance / pi * sum over the weighted lights, at every point.
std::vector<RGB> ShadeWith(std::span<const ShadingPoint> points, std::span<const WeightedLight> reps,
                           bool allLights, const EvalParams &params, int64_t *rays) {
    std::vector<RGB> out(points.size());
    std::atomic<int64_t> count{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 16), [&](const auto &r) {
        ShadowBatch batch;
        int64_t local = 0;
        for (size_t i = r.begin(); i != r.end(); ++i) {
            const ShadingPoint &sp = points[i];
            RGB e = allLights ? SumAllLights(sp.p, sp.n, 1.f, params, &batch, &local)
                              : SumWeightedLights(sp.p, sp.n, 1.f, reps, params, &batch, &local);
            RGB L = sp.reflectance * e * float(std::numbers::inv_pi);
            out[i] = IsFinite(L) ? L : RGB();
        }
        count += local;
    });
    *rays += count.load();
    return out;
}

}  // namespace

bool MrcsOptions::IsValid(std::string *why) const {
    if (rows < 1) return Fail(why, "rows must be >= 1");
    if (columns < 1) return Fail(why, "columns must be >= 1");
    if (!(samplingFraction > 0 && samplingFraction <= 1))
        return Fail(why, "samplingFraction must be in (0, 1]");
    if (!(clampDistance2 >= 0) || !std::isfinite(clampDistance2))
        return Fail(why, "clampDistance2 must be finite and >= 0");
    if (!(rayEpsilon >= 0) || !std::isfinite(rayEpsilon))
        return Fail(why, "rayEpsilon must be finite and >= 0");
    return true;
}

std::vector<RGB> ShadeDiffuseMrcs(std::span<const ShadingPoint> points, std::span<const Vpl> lights,
                                  const Visibility &visibility, const MrcsOptions &options,
                                  MrcsStats *stats) {
    Check(options);
    MrcsStats st;
    EvalParams params{lights, &visibility, options.clampDistance2, options.rayEpsilon};
    size_t m = lights.size();
    std::vector<RGB> out;
    if (points.empty() || m == 0) {
        out.assign(points.size(), RGB());
    } else if (m <= size_t(options.columns)) {
        // Every light is its own cluster: exact.
        st.clusters = int64_t(m);
        out = ShadeWith(points, {}, true, params, &st.shadowRays);
    } else {
        std::vector<uint32_t> rows = SampleRows(points.size(), options.rows, options.seed);
        std::vector<RGB> matrix = ReducedMatrix(points, rows, params, &st.shadowRays);
        std::vector<WeightedLight> reps = RepresentativeColumns(matrix, rows.size(), m, options);
        matrix = {};
        st.rows = int64_t(rows.size());
        st.clusters = int64_t(reps.size());
        out = ShadeWith(points, reps, false, params, &st.shadowRays);
    }
    if (stats) *stats = st;
    return out;
}

std::vector<RGB> ShadeDiffuseExact(std::span<const ShadingPoint> points, std::span<const Vpl> lights,
                                   const Visibility &visibility, const MrcsOptions &options,
                                   MrcsStats *stats) {
    Check(options);
    MrcsStats st;
    st.clusters = int64_t(lights.size());
    EvalParams params{lights, &visibility, options.clampDistance2, options.rayEpsilon};
    std::vector<RGB> out = ShadeWith(points, {}, true, params, &st.shadowRays);
    if (stats) *stats = st;
    return out;
}

}  // namespace dms

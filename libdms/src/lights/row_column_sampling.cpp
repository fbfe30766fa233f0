// Matrix row-column sampling (Hasan, Pellacini & Bala 2007) for diffuse, non-translucent
// surfaces lit by VPLs (Hasan et al. 2007).
#include <dms/lights/row_column_sampling.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include "lights/light_clustering_internal.h"

namespace dms {

using namespace lightclustering;

namespace {

constexpr uint64_t kStreamRows = 21, kStreamCentres = 22, kStreamReps = 23, kStreamInterleave = 24;
/// Consecutive groups whose rays are traced together, light by light (coherent batches).
constexpr size_t kGroupsPerBlock = 32;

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

/// The representative lights of MRCS for these points (every light at weight 1 if there are no
/// more lights than clusters) and how many points of a group each one is evaluated at.
struct InterleavedLights {
    std::vector<WeightedLight> reps;
    /// Per representative: max(1, round(c * its share of the reduced matrix's energy)), the
    /// number of a group's points it goes to (capped by the group size). A light carrying k/c of
    /// the light is sampled at k points of every pixel, so one bright light (the sun, a point
    /// light) is not left to a single sub-pixel sample.
    std::vector<uint32_t> multiplicity;
};

InterleavedLights MrcsRepresentatives(std::span<const ShadingPoint> points, const EvalParams &params,
                                      const MrcsOptions &o, MrcsStats *st) {
    const size_t m = params.lights.size();
    std::vector<uint32_t> rows = SampleRows(points.size(), o.rows, o.seed);
    std::vector<RGB> matrix = ReducedMatrix(points, rows, params, &st->reducedMatrixRays);
    st->shadowRays += st->reducedMatrixRays;
    st->rows = int64_t(rows.size());
    InterleavedLights out;
    if (m <= size_t(o.columns)) {
        for (size_t k = 0; k < m; ++k) out.reps.push_back({uint32_t(k), RGB(1.f)});
    } else {
        out.reps = RepresentativeColumns(matrix, rows.size(), m, o);
    }
    st->clusters = int64_t(out.reps.size());
    // Energy of each representative's weighted column over the reduced rows (an estimate of its
    // cluster's share of the light).
    std::vector<double> energy(out.reps.size(), 0.0);
    double total = 0;
    for (size_t j = 0; j < out.reps.size(); ++j) {
        const WeightedLight &r = out.reps[j];
        for (size_t i = 0; i < rows.size(); ++i) {
            RGB e = matrix[i * m + r.light] * r.weight;
            energy[j] += double(e.r) + double(e.g) + double(e.b);
        }
        total += energy[j];
    }
    const double c = double(out.reps.size());
    for (double e : energy) {
        double k = total > 0 ? std::round(c * e / total) : 1.0;
        out.multiplicity.push_back(uint32_t(std::clamp(k, 1.0, 65536.0)));
    }
    return out;
}

/// Systematic sampling of `count` positions W * frac(v + i / count) over the cumulative weights
/// of one group: appends the index (from the group's first point) of each position's point.
void SystematicPoints(std::span<const double> cumulative, double v, uint32_t count,
                      std::vector<uint32_t> *out) {
    const double W = cumulative.back();
    for (uint32_t i = 0; i < count; ++i) {
        double t = v + double(i) / double(count);
        t = (t >= 1 ? t - 1 : t) * W;
        size_t k = size_t(std::upper_bound(cumulative.begin(), cumulative.end(), t) - cumulative.begin());
        out->push_back(uint32_t(std::min(k, cumulative.size() - 1)));
    }
}

/// Interleaved evaluation of the representatives over blocks of kGroupsPerBlock groups. Per
/// group and representative j, m = min(multiplicity_j, group size) points by systematic sampling
/// (offset frac(v_g + j / c), v_g uniform per group), each given 1/m of the representative. Rays
/// are issued representative by representative across the block's groups (rays towards one
/// light from nearby points go to the visibility service together).
std::vector<RGB> ShadeInterleaved(std::span<const ShadingPoint> points, const ShadingGroups &groups,
                                  const InterleavedLights &il, const EvalParams &params,
                                  uint64_t seed, int64_t *rays) {
    std::vector<RGB> out(points.size());
    const size_t numGroups = groups.offsets.size() - 1, c = il.reps.size();
    const size_t numBlocks = (numGroups + kGroupsPerBlock - 1) / kGroupsPerBlock;
    auto weight = [&](size_t p) { return groups.weights.empty() ? 1.f : groups.weights[p]; };
    std::atomic<int64_t> count{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, numBlocks), [&](const auto &r) {
        // assign[start[(g - g0) * c + j] ...]: absolute indices of the points of group g that
        // representative j goes to.
        std::vector<uint32_t> assign, start;
        std::vector<double> cumulative, sums;
        std::vector<ShadowRay> batchRays;
        std::vector<RGB> batchValues;
        std::vector<uint32_t> batchPoints;
        std::vector<uint8_t> occluded(ShadowBatch::kCapacity);
        int64_t local = 0;
        for (size_t b = r.begin(); b != r.end(); ++b) {
            const size_t g0 = b * kGroupsPerBlock, g1 = std::min(numGroups, g0 + kGroupsPerBlock);
            const uint32_t p0 = groups.offsets[g0], p1 = groups.offsets[g1];
            assign.clear();
            start.assign((g1 - g0) * c + 1, 0);
            for (size_t g = g0; g < g1; ++g) {
                const uint32_t lo = groups.offsets[g], hi = groups.offsets[g + 1];
                cumulative.clear();
                double W = 0;
                for (uint32_t p = lo; p < hi; ++p) cumulative.push_back(W += double(weight(p)));
                const double v = Rng(seed, g, kStreamInterleave).Uniform();
                for (size_t j = 0; j < c; ++j) {
                    size_t first = assign.size();
                    if (hi > lo) {
                        double vj = v + double(j) / double(c);
                        uint32_t mj = std::min(il.multiplicity[j], hi - lo);
                        SystematicPoints(cumulative, vj - std::floor(vj), mj, &assign);
                        for (size_t k = first; k < assign.size(); ++k) assign[k] += lo;
                    }
                    start[(g - g0) * c + j + 1] = uint32_t(assign.size());
                }
            }
            sums.assign(3 * size_t(p1 - p0), 0.0);
            auto flush = [&] {
                size_t n = batchRays.size();
                if (n == 0) return;
                params.visibility->Occluded(batchRays, std::span<uint8_t>(occluded.data(), n));
                for (size_t k = 0; k < n; ++k)
                    if (!occluded[k])
                        for (int ch = 0; ch < 3; ++ch)
                            sums[3 * (batchPoints[k] - p0) + ch] += batchValues[k][ch];
                local += int64_t(n);
                batchRays.clear();
                batchValues.clear();
                batchPoints.clear();
            };
            for (size_t j = 0; j < c; ++j) {
                const Vpl &light = params.lights[il.reps[j].light];
                for (size_t g = g0; g < g1; ++g) {
                    const uint32_t a0 = start[(g - g0) * c + j], a1 = start[(g - g0) * c + j + 1];
                    const RGB w = il.reps[j].weight / float(std::max<uint32_t>(1, a1 - a0));
                    for (uint32_t k = a0; k < a1; ++k) {
                        const uint32_t p = assign[k];
                        ShadowRay ray;
                        RGB e = UnoccludedEntry(light, points[p].p, points[p].n, 1.f, params, &ray) * w;
                        if (IsBlack(e)) continue;
                        batchRays.push_back(ray);
                        batchValues.push_back(e);
                        batchPoints.push_back(p);
                        if (batchRays.size() == ShadowBatch::kCapacity) flush();
                    }
                }
            }
            flush();
            for (size_t g = g0; g < g1; ++g) {
                double W = 0;
                for (uint32_t p = groups.offsets[g]; p < groups.offsets[g + 1]; ++p) W += weight(p);
                for (uint32_t p = groups.offsets[g]; p < groups.offsets[g + 1]; ++p) {
                    const double *sp = &sums[3 * size_t(p - p0)];
                    float scale = float(W / double(weight(p)) * std::numbers::inv_pi);
                    RGB L = points[p].reflectance * RGB(float(sp[0]), float(sp[1]), float(sp[2])) * scale;
                    out[p] = IsFinite(L) ? L : RGB();
                }
            }
        }
        count += local;
    });
    *rays += count.load();
    return out;
}

}  // namespace

bool ShadingGroups::IsValid(size_t numPoints, std::string *why) const {
    if (offsets.empty() || offsets.front() != 0 || offsets.back() != numPoints)
        return Fail(why, "ShadingGroups: offsets must run from 0 to the number of points");
    for (size_t g = 1; g < offsets.size(); ++g)
        if (offsets[g] < offsets[g - 1]) return Fail(why, "ShadingGroups: offsets must not decrease");
    if (!weights.empty() && weights.size() != numPoints)
        return Fail(why, "ShadingGroups: one weight per point (or none)");
    for (float w : weights)
        if (!(w > 0) || !std::isfinite(w)) return Fail(why, "ShadingGroups: weights must be finite and > 0");
    return true;
}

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
        st.reducedMatrixRays = st.shadowRays;
        std::vector<WeightedLight> reps = RepresentativeColumns(matrix, rows.size(), m, options);
        matrix = {};
        st.rows = int64_t(rows.size());
        st.clusters = int64_t(reps.size());
        out = ShadeWith(points, reps, false, params, &st.shadowRays);
    }
    if (stats) *stats = st;
    return out;
}

std::vector<RGB> ShadeDiffuseMrcsInterleaved(std::span<const ShadingPoint> points,
                                             const ShadingGroups &groups,
                                             std::span<const Vpl> lights,
                                             const Visibility &visibility,
                                             const MrcsOptions &options, MrcsStats *stats) {
    Check(options);
    std::string why;
    if (!groups.IsValid(points.size(), &why)) throw std::invalid_argument(why);
    MrcsStats st;
    EvalParams params{lights, &visibility, options.clampDistance2, options.rayEpsilon};
    std::vector<RGB> out;
    if (points.empty() || lights.empty()) {
        out.assign(points.size(), RGB());
    } else {
        InterleavedLights il = MrcsRepresentatives(points, params, options, &st);
        out = ShadeInterleaved(points, groups, il, params, options.seed, &st.shadowRays);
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

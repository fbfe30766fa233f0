// Batched evaluation of VPL contributions at a receiver: the entries of the Light-to-Surface
// matrix (one shadow ray each) and weighted sums of them.
#include "lights/light_clustering_internal.h"

#include <algorithm>
#include <cmath>

#include <dms/diffusion/profile.h>

namespace dms::lightclustering {

float EntryFresnelTransmittance(float eta, float cosThetaI) {
    // eta == 1: no interface (plain irradiance), skip the Fresnel arithmetic.
    return eta == 1.f ? 1.f : EntryTransmittance(eta, cosThetaI);
}

RGB UnoccludedEntry(const Vpl &l, Vec3f p, Vec3f n, float eta, const EvalParams &params,
                    ShadowRay *ray) {
    RGB e = VplIrradiance(l, p, n, params.clampDistance2, params.rayEpsilon, ray);
    if (IsBlack(e)) return e;
    e *= EntryFresnelTransmittance(eta, Dot(n, ray->d));
    return IsFinite(e) ? e : RGB();
}

namespace {

void Reserve(ShadowBatch *b) {
    b->rays.clear();
    b->values.clear();
    b->slots.clear();
    b->rays.reserve(ShadowBatch::kCapacity);
    b->values.reserve(ShadowBatch::kCapacity);
    b->slots.reserve(ShadowBatch::kCapacity);
    b->occluded.resize(ShadowBatch::kCapacity);
}

/// Traces the pending rays; calls sink(slot, value) for each unoccluded one, in order.
template <typename Sink>
int64_t Flush(ShadowBatch *b, const EvalParams &params, Sink &&sink) {
    size_t n = b->rays.size();
    if (n == 0) return 0;
    std::span<uint8_t> occ(b->occluded.data(), n);
    params.visibility->Occluded(std::span<const ShadowRay>(b->rays.data(), n), occ);
    for (size_t k = 0; k < n; ++k)
        if (!occ[k]) sink(b->slots[k], b->values[k]);
    b->rays.clear();
    b->values.clear();
    b->slots.clear();
    return int64_t(n);
}

/// Evaluates entries (light(k), weight(k)) for k < count; sink receives the visible ones.
template <typename Entry, typename Sink>
int64_t EvaluateBatched(Vec3f p, Vec3f n, float eta, size_t count, Entry &&entry,
                        const EvalParams &params, ShadowBatch *batch, Sink &&sink) {
    Reserve(batch);
    int64_t rays = 0;
    for (size_t k = 0; k < count; ++k) {
        auto [light, weight] = entry(k);
        ShadowRay ray;
        RGB e = UnoccludedEntry(params.lights[light], p, n, eta, params, &ray) * weight;
        if (IsBlack(e)) continue;
        batch->rays.push_back(ray);
        batch->values.push_back(e);
        batch->slots.push_back(uint32_t(k));
        if (batch->rays.size() == ShadowBatch::kCapacity) rays += Flush(batch, params, sink);
    }
    return rays + Flush(batch, params, sink);
}

/// Sums in double, in call order (as ComputeIrradianceExact, so exact sums agree bit for bit).
struct DoubleSum {
    double c[3] = {0, 0, 0};
    void Add(RGB v) {
        for (int i = 0; i < 3; ++i) c[i] += v[i];
    }
    RGB Value() const { return RGB(float(c[0]), float(c[1]), float(c[2])); }
};

}  // namespace

int64_t EvaluateRow(Vec3f p, Vec3f n, float eta, const EvalParams &params, std::span<RGB> row,
                    ShadowBatch *batch) {
    std::fill(row.begin(), row.end(), RGB());
    auto entry = [](size_t k) { return std::pair<uint32_t, float>(uint32_t(k), 1.f); };
    return EvaluateBatched(p, n, eta, params.lights.size(), entry, params, batch,
                           [&](uint32_t slot, RGB v) { row[slot] = v; });
}

RGB SumWeightedLights(Vec3f p, Vec3f n, float eta, std::span<const WeightedLight> lights,
                      const EvalParams &params, ShadowBatch *batch, int64_t *rays) {
    DoubleSum sum;
    auto entry = [&](size_t k) { return std::pair<uint32_t, RGB>(lights[k].light, lights[k].weight); };
    *rays += EvaluateBatched(p, n, eta, lights.size(), entry, params, batch,
                             [&](uint32_t, RGB v) { sum.Add(v); });
    return sum.Value();
}

RGB SumAllLights(Vec3f p, Vec3f n, float eta, const EvalParams &params, ShadowBatch *batch,
                 int64_t *rays) {
    DoubleSum sum;
    auto entry = [](size_t k) { return std::pair<uint32_t, float>(uint32_t(k), 1.f); };
    *rays += EvaluateBatched(p, n, eta, params.lights.size(), entry, params, batch,
                             [&](uint32_t, RGB v) { sum.Add(v); });
    return sum.Value();
}

}  // namespace dms::lightclustering

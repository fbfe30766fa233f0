// IrradianceEstimator: the common parts, option checks, and the exact estimator.
#include <dms/lights/light_clusters.h>

#include <cmath>
#include <stdexcept>

#include "lights/light_clustering_internal.h"

namespace dms {

namespace {

bool Fail(std::string *why, const char *msg) {
    if (why) *why = msg;
    return false;
}

}  // namespace

bool ReceiverSet::IsValid(std::string *why) const {
    if (n.size() != p.size()) return Fail(why, "ReceiverSet: normals and positions differ in size");
    if (!eta.empty() && eta.size() != p.size())
        return Fail(why, "ReceiverSet: eta must be empty or one per receiver");
    for (float e : eta)
        if (!(e > 0) || !std::isfinite(e)) return Fail(why, "ReceiverSet: eta must be positive");
    return true;
}

bool ExactIrradianceOptions::IsValid(std::string *why) const {
    if (!(clampDistance2 >= 0) || !std::isfinite(clampDistance2))
        return Fail(why, "clampDistance2 must be finite and >= 0");
    if (!(rayEpsilon >= 0) || !std::isfinite(rayEpsilon))
        return Fail(why, "rayEpsilon must be finite and >= 0");
    return true;
}

bool LightSliceOptions::IsValid(std::string *why) const {
    if (budget < 1) return Fail(why, "LightSlice budget must be >= 1");
    if (neighbours < 1) return Fail(why, "LightSlice neighbours must be >= 1");
    if (!(globalFraction > 0 && globalFraction <= 1))
        return Fail(why, "LightSlice globalFraction must be in (0, 1]");
    if (repsPerSlice < 1) return Fail(why, "LightSlice repsPerSlice must be >= 1");
    return ExactIrradianceOptions{clampDistance2, rayEpsilon}.IsValid(why);
}

IrradianceEstimator::~IrradianceEstimator() = default;

RGB IrradianceEstimator::EstimateIrradiance(Vec3f p, Vec3f n, float eta, uint32_t slice,
                                            int64_t *rays) const {
    float etaArr[1] = {eta};
    ReceiverSet one{std::span<const Vec3f>(&p, 1), std::span<const Vec3f>(&n, 1),
                    std::span<const float>(etaArr, 1)};
    uint32_t index = 0;
    RGB out;
    int64_t r = Estimate(one, std::span<const uint32_t>(&index, 1), slice,
                         std::span<RGB>(&out, 1));
    if (rays) *rays += r;
    return out;
}

// ---- ExactIrradianceEstimator -----------------------------------------------------------------

ExactIrradianceEstimator::ExactIrradianceEstimator(const ExactIrradianceOptions &o) : options(o) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument("ExactIrradianceOptions: " + why);
}

void ExactIrradianceEstimator::Prepare(const ReceiverSet &receivers, std::span<const Slice> slices,
                                       std::span<const Vpl> lights_, const Visibility &vis,
                                       IrradiancePrepareStats *stats) {
    lightclustering::ValidateReceiversAndSlices(receivers, slices, "ExactIrradianceEstimator");
    lights = lights_;
    visibility = &vis;
    numSlices = slices.size();
    if (stats) *stats = IrradiancePrepareStats{};
}

int64_t ExactIrradianceEstimator::Estimate(const ReceiverSet &points,
                                           std::span<const uint32_t> indices, uint32_t slice,
                                           std::span<RGB> irradiance) const {
    using namespace lightclustering;
    EvalParams params{lights, visibility, options.clampDistance2, options.rayEpsilon};
    return EstimatePoints(points, indices, slice, numSlices, irradiance,
                          [&](Vec3f p, Vec3f n, float eta, ShadowBatch *b, int64_t *rays) {
                              return SumAllLights(p, n, eta, params, b, rays);
                          });
}

}  // namespace dms

// Exact per-sample irradiance from all VPLs (dms/lights/irradiance.h).
#include <dms/lights/irradiance.h>

#include <atomic>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "lights/light_clustering_internal.h"
#include "util/progress_internal.h"

namespace dms {

bool IrradianceOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) { if (why) *why = m; return false; };
    if (!(vplClampDistance >= 0) || !std::isfinite(vplClampDistance))
        return fail("IrradianceOptions::vplClampDistance must be >= 0 and finite");
    if (!(rayEpsilon >= 0) || !std::isfinite(rayEpsilon))
        return fail("IrradianceOptions::rayEpsilon must be >= 0 and finite");
    if (raysPerBatch < 1 || raysPerBatch > (1 << 20))
        return fail("IrradianceOptions::raysPerBatch must be in [1, 2^20]");
    return true;
}

std::vector<RGB> ComputeIrradianceExact(std::span<const SurfaceSample> samples,
                                        std::span<const uint32_t> indices,
                                        std::span<const float> etaPerObject,
                                        std::span<const Vpl> lights, const Visibility &visibility,
                                        const IrradianceOptions &options, int64_t *shadowRays) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    const size_t n = indices.empty() ? samples.size() : indices.size();
    for (size_t i = 0; i < n; ++i) {
        uint32_t s = indices.empty() ? uint32_t(i) : indices[i];
        if (s >= samples.size())
            throw std::invalid_argument("ComputeIrradianceExact: sample index " + std::to_string(s) +
                                        " out of range");
        if (samples[s].object >= etaPerObject.size())
            throw std::invalid_argument("ComputeIrradianceExact: sample " + std::to_string(s) +
                                        " has object " + std::to_string(samples[s].object) +
                                        " without an eta");
    }
    // The row sums of the Light-to-Surface matrix: the same evaluation as every estimator's
    // exact sums (lightclustering::SumAllLights), so the two agree bit for bit.
    const lightclustering::EvalParams params{lights, &visibility,
                                             options.vplClampDistance * options.vplClampDistance,
                                             options.rayEpsilon};
    std::vector<RGB> result(n);
    std::atomic<int64_t> rays{0};
    detail::ProgressTicker progress(options.progress, "irradiance", int64_t(n));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t> &r) {
        lightclustering::ShadowBatch batch(size_t(options.raysPerBatch));
        int64_t traced = 0;
        for (size_t i = r.begin(); i < r.end(); ++i) {
            const SurfaceSample &s = samples[indices.empty() ? i : indices[i]];
            result[i] = lightclustering::SumAllLights(s.p, s.n, etaPerObject[s.object], params,
                                                      &batch, &traced);
        }
        rays += traced;
        progress.Add(int64_t(r.size()));
    });
    progress.Finish();
    if (shadowRays) *shadowRays = rays.load();
    return result;
}

}  // namespace dms

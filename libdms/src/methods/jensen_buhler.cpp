// The Jensen & Buhler 2002 baseline (pbrt-v2 style) on the shared samples. See dms/jensen_buhler.h.
#include <dms/jensen_buhler.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <tbb/parallel_for.h>

#include <dms/methods/sc_pass.h>

#include "util/progress_internal.h"
#include "methods/render_common_internal.h"

namespace dms {

bool JensenBuhlerOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (!(maxError >= 0) || !std::isfinite(maxError))
        return fail("JensenBuhlerOptions: maxError must be finite and >= 0");
    if (lightClusters <= 0) return fail("JensenBuhlerOptions: lightClusters must be > 0");
    if (slices < 0) return fail("JensenBuhlerOptions: slices must be >= 0");
    if (lightSliceSamples <= 0) return fail("JensenBuhlerOptions: lightSliceSamples must be > 0");
    if (lightSliceReps <= 0) return fail("JensenBuhlerOptions: lightSliceReps must be > 0");
    return true;
}

Result RenderJensenBuhler(const SceneInput &scene, const CommonOptions &common,
                        const JensenBuhlerOptions &options) {
    return detail::RenderOnOwnSamples(scene, common, options, "RenderJensenBuhler",
                                      [&](SurfaceSampleSet &&samples) {
                                          return RenderJensenBuhler(scene, common, options,
                                                                    std::move(samples));
                                      });
}

namespace {

/// Both overloads on prebuilt samples: `owned` (reordered in place) or a copy of `samples`.
Result RenderJensenBuhlerOn(const SceneInput &sceneIn, const CommonOptions &common,
                            const JensenBuhlerOptions &options, const SurfaceSampleSet &samples,
                            SurfaceSampleSet *owned) {
    return detail::RenderOnSamples(sceneIn, common, options, samples, "RenderJensenBuhler", [&](Result &res, const SceneInput &scene) {
        Stats &st = res.stats;

        Timer tHier;
        detail::SamplesAndHierarchy sh = detail::SamplesAndHierarchy::Of(samples, owned);
        const SampleHierarchy &h = sh.hierarchy;
        std::span<const SurfaceSample> ss = sh.set.samples;
        st.seconds.surfaceSamples = tHier.Seconds();
        detail::Receivers receivers(ss, scene);

        // Pass 1: LightSlice over slices = a cut of the hierarchy, irradiance at every sample
        // (view-independent, as JB02).
        Timer tLs;
        const int64_t nSlices =
            options.slices > 0 ? options.slices
                               : std::max<int64_t>(1, (int64_t(ss.size()) + options.lightSliceSamples - 1) /
                                                          options.lightSliceSamples);
        std::vector<Slice> slices;
        for (uint32_t node : h.SurfaceClusters(int(std::min<int64_t>(nSlices, 1 << 30))))
            slices.push_back({h.Node(node).first, h.Node(node).first + h.Node(node).count});
        auto estimator = detail::MakeEstimator(options.exactLights, options.lightClusters, 8, 0.3f,
                                               options.lightSliceReps,
                                               MixSeed(common.seed, 1), scene, common);
        if (!slices.empty()) {
            IrradiancePrepareStats prep;
            estimator->Prepare(receivers.set, slices, scene.lights, *scene.visibility, &prep);
            st.rays.lsSetup = prep.shadowRays;
        }
        st.seconds.lsSetup = tLs.Seconds();
        if (common.progress) common.progress("ls_setup", 1, 1);

        // Every sample, in chunks of a slice (progress per chunk).
        Timer tIrr;
        std::vector<RGB> irradiance(ss.size(), RGB());
        constexpr uint32_t kChunk = 256;
        std::vector<uint32_t> chunkSlice, chunkBegin;
        for (size_t s = 0; s < slices.size(); ++s)
            for (uint32_t b = slices[s].begin; b < slices[s].end; b += kChunk) {
                chunkSlice.push_back(uint32_t(s));
                chunkBegin.push_back(b);
            }
        std::vector<int64_t> rays(chunkSlice.size(), 0);
        detail::ProgressTicker ticker(common.progress, "irradiance", int64_t(chunkSlice.size()));
        tbb::parallel_for(tbb::blocked_range<size_t>(0, chunkSlice.size(), 1),
                          [&](const tbb::blocked_range<size_t> &br) {
            std::vector<uint32_t> idx;
            for (size_t k = br.begin(); k != br.end(); ++k) {
                const Slice &sl = slices[chunkSlice[k]];
                uint32_t b = chunkBegin[k], e = std::min(sl.end, b + kChunk);
                idx.clear();
                for (uint32_t j = b; j < e; ++j) idx.push_back(j);
                rays[k] = estimator->Estimate(receivers.set, idx, chunkSlice[k],
                                              std::span<RGB>(irradiance.data() + b, idx.size()));
            }
            ticker.Add(int64_t(br.size()));
        });
        ticker.Finish();
        for (int64_t x : rays) st.rays.irradiance += x;
        st.counts.shadowRays = st.rays.lsSetup + st.rays.irradiance;
        st.counts.irradianceFull = int64_t(ss.size());
        sh.hierarchy.Refit(ss, irradiance);
        st.seconds.irradiance = tIrr.Seconds();

        // Pass 2: the MSA gather (Eq. 5).
        Timer tRender;
        GatherSettings gs;
        gs.criterion = GatherCriterion::MaxSolidAngle;
        gs.threshold = options.maxError;
        gs.secondOrder = options.secondOrder;
        res.radiance = SurfaceToCamera(h, ss, irradiance, scene, common.exitNormalization, gs,
                                       &st.counts.gatherNodes, &st.counts.nonfinite,
                                       common.progress);
        st.seconds.rendering = tRender.Seconds();
    });
}

}  // namespace

Result RenderJensenBuhler(const SceneInput &scene, const CommonOptions &common,
                          const JensenBuhlerOptions &options, const SurfaceSampleSet &samples) {
    return RenderJensenBuhlerOn(scene, common, options, samples, nullptr);
}

Result RenderJensenBuhler(const SceneInput &scene, const CommonOptions &common,
                          const JensenBuhlerOptions &options, SurfaceSampleSet &&samples) {
    return RenderJensenBuhlerOn(scene, common, options, samples, &samples);
}

}  // namespace dms

// The Jensen & Buhler 2002 baseline (pbrt-v2 style) on the shared samples. See dms/jensen_buhler.h.
#include <dms/jensen_buhler.h>

#include <cmath>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include <dms/sc_pass.h>

#include "render_common_internal.h"

namespace dms {

bool JensenBuhlerOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (!(maxError >= 0) || !std::isfinite(maxError))
        return fail("JensenBuhlerOptions: maxError must be finite and >= 0");
    if (lightClusters <= 0) return fail("JensenBuhlerOptions: lightClusters must be > 0");
    if (slices <= 0) return fail("JensenBuhlerOptions: slices must be > 0");
    return true;
}

Result RenderJensenBuhler(const SceneInput &scene, const CommonOptions &common,
                        const JensenBuhlerOptions &options) {
    return detail::RenderOnOwnSamples(scene, common, options, "RenderJensenBuhler",
                                      [&](const SurfaceSampleSet &samples) {
                                          return RenderJensenBuhler(scene, common, options, samples);
                                      });
}

Result RenderJensenBuhler(const SceneInput &sceneIn, const CommonOptions &common,
                          const JensenBuhlerOptions &options, const SurfaceSampleSet &samples) {
    return detail::RenderOnSamples(sceneIn, common, options, samples, "RenderJensenBuhler", [&](Result &res, const SceneInput &scene) {
        Stats &st = res.stats;

        detail::StageTimer tHier;
        detail::SamplesAndHierarchy sh(samples);
        const SampleHierarchy &h = sh.hierarchy;
        std::span<const SurfaceSample> ss = sh.set.samples;
        st.seconds.surfaceSamples = tHier.Seconds();
        detail::Receivers receivers(ss, scene);

        // Pass 1: LightSlice over slices = a cut of the hierarchy, irradiance at every sample
        // (view-independent, as JB02).
        detail::StageTimer tLs;
        std::vector<Slice> slices;
        for (uint32_t node : h.SurfaceClusters(options.slices))
            slices.push_back({h.Node(node).first, h.Node(node).first + h.Node(node).count});
        auto estimator = detail::MakeEstimator(options.exactLights, options.lightClusters, 8, 0.3f,
                                               detail::MixSeed(common.seed, 1), scene, common);
        if (!slices.empty()) {
            IrradiancePrepareStats prep;
            estimator->Prepare(receivers.set, slices, scene.lights, *scene.visibility, &prep);
            st.counts.shadowRays += prep.shadowRays;
        }
        st.seconds.lsSampling = tLs.Seconds();

        detail::StageTimer tIrr;
        std::vector<RGB> irradiance(ss.size(), RGB());
        std::vector<int64_t> rays(slices.size(), 0);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, slices.size(), 4),
                          [&](const tbb::blocked_range<size_t> &br) {
            std::vector<uint32_t> idx;
            for (size_t s = br.begin(); s != br.end(); ++s) {
                idx.clear();
                for (uint32_t j = slices[s].begin; j < slices[s].end; ++j) idx.push_back(j);
                rays[s] = estimator->Estimate(
                    receivers.set, idx, uint32_t(s),
                    std::span<RGB>(irradiance.data() + slices[s].begin, idx.size()));
            }
        });
        for (int64_t x : rays) st.counts.shadowRays += x;
        st.counts.irradianceFull = int64_t(ss.size());
        sh.hierarchy.Refit(ss, irradiance);
        st.seconds.irradiance = tIrr.Seconds();

        // Pass 2: the MSA gather (Eq. 5).
        detail::StageTimer tRender;
        GatherSettings gs;
        gs.criterion = GatherCriterion::MaxSolidAngle;
        gs.threshold = options.maxError;
        res.radiance = SurfaceToCamera(h, ss, irradiance, scene, common.exitNormalization, gs,
                                       &st.counts.gatherNodes, &st.counts.nonfinite);
        st.seconds.rendering = tRender.Seconds();
    });
}

}  // namespace dms

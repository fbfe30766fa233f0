// Dual-Matrix Sampling end to end (paper Sec. 3.2 / Fig. 3): pass 1 (dms/methods/ls_pass.h), pass 2
// (dms/methods/sc_pass.h). See dms/dual_matrix.h.
#include <dms/dual_matrix.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <dms/methods/ls_pass.h>
#include <dms/methods/sc_pass.h>

#include "methods/render_common_internal.h"

namespace dms {

bool DualMatrixOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (surfaceClusters <= 0) return fail("DualMatrixOptions: surfaceClusters must be > 0");
    if (surfaceClusterSamples <= 0)
        return fail("DualMatrixOptions: surfaceClusterSamples must be > 0");
    if (cameraClusters <= 0) return fail("DualMatrixOptions: cameraClusters must be > 0");
    if (sparseSamples <= 0) return fail("DualMatrixOptions: sparseSamples must be > 0");
    if (knn <= 0) return fail("DualMatrixOptions: knn must be > 0");
    if (lightClusters <= 0) return fail("DualMatrixOptions: lightClusters must be > 0");
    if (!(epsilon >= 0) || !std::isfinite(epsilon))
        return fail("DualMatrixOptions: epsilon must be finite and >= 0");
    if (!(delta >= 0) || !std::isfinite(delta))
        return fail("DualMatrixOptions: delta must be finite and >= 0");
    if (lightSliceNeighbours <= 0) return fail("DualMatrixOptions: lightSliceNeighbours must be > 0");
    if (!(sparseDensity > 0 && sparseDensity <= 1))
        return fail("DualMatrixOptions: sparseDensity must be in (0, 1]");
    if (!(cullFraction >= 0) || !std::isfinite(cullFraction))
        return fail("DualMatrixOptions: cullFraction must be finite and >= 0");
    if (lightSliceSamples <= 0) return fail("DualMatrixOptions: lightSliceSamples must be > 0");
    if (lightSliceReps <= 0) return fail("DualMatrixOptions: lightSliceReps must be > 0");
    if (lightSliceMinSlices <= 0) return fail("DualMatrixOptions: lightSliceMinSlices must be > 0");
    if (!(thresholdFloor >= 0) || !std::isfinite(thresholdFloor))
        return fail("DualMatrixOptions: thresholdFloor must be finite and >= 0");
    if (!(lightSliceGlobalFraction > 0 && lightSliceGlobalFraction <= 1))
        return fail("DualMatrixOptions: lightSliceGlobalFraction must be in (0, 1]");
    return true;
}

Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                        const DualMatrixOptions &options) {
    return detail::RenderOnOwnSamples(scene, common, options, "RenderDualMatrix",
                                      [&](SurfaceSampleSet &&samples) {
                                          return RenderDualMatrix(scene, common, options,
                                                                  std::move(samples));
                                      });
}

namespace {

/// Both overloads on prebuilt samples: `owned` (the caller's set, reordered in place) or a copy
/// of `samples`.
Result RenderDualMatrixOn(const SceneInput &sceneIn, const CommonOptions &common,
                          const DualMatrixOptions &options, const SurfaceSampleSet &samples,
                          SurfaceSampleSet *owned) {
    return detail::RenderOnSamples(sceneIn, common, options, samples, "RenderDualMatrix",
                                   [&](Result &res, const SceneInput &scene) {
        Stats &st = res.stats;
        // The hierarchy, shared by both passes, over the reordered samples.
        Timer tHier;
        detail::SamplesAndHierarchy sh = detail::SamplesAndHierarchy::Of(samples, owned);
        st.seconds.surfaceSamples = tHier.Seconds();

        // Pass 1, Light-to-Surface (Sec. 4.1), then the hierarchy's flux from its irradiance.
        LightToSurfaceResult ls = LightToSurface(sh.hierarchy, sh.set, scene, common, options, &st);
        Timer tRefit;
        sh.hierarchy.Refit(sh.set.samples, ls.irradiance);
        st.seconds.irradiance += tRefit.Seconds();

        // Pass 2, Surface-to-Camera (Sec. 4.2) with the Eq. 4 bound.
        Timer tRender;
        GatherSettings gs;
        gs.criterion = GatherCriterion::Eq4;
        gs.threshold = options.delta;
        gs.relative = options.relativeThresholds;
        gs.floor = ls.gatherFloor;
        gs.normalCones = options.normalCones;
        gs.secondOrder = options.secondOrder;
        res.radiance = SurfaceToCamera(sh.hierarchy, sh.set.samples, ls.irradiance, scene,
                                       common.exitNormalization, gs, &st.counts.gatherNodes,
                                       &st.counts.nonfinite, common.progress);
        st.seconds.rendering = tRender.Seconds();
        if (common.progress) common.progress("rendering", 1, 1);
    });
}

}  // namespace

Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                        const DualMatrixOptions &options, const SurfaceSampleSet &samples) {
    return RenderDualMatrixOn(scene, common, options, samples, nullptr);
}

Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                        const DualMatrixOptions &options, SurfaceSampleSet &&samples) {
    return RenderDualMatrixOn(scene, common, options, samples, &samples);
}

}  // namespace dms

// Dual-Matrix Sampling end to end (paper Sec. 3.2 / Fig. 3): pass 1 (dms/ls_pass.h), pass 2
// (dms/sc_pass.h). See dms/dual_matrix.h.
#include <dms/dual_matrix.h>

#include <cmath>
#include <stdexcept>

#include <dms/camera_clusters.h>
#include <dms/ls_pass.h>
#include <dms/sc_pass.h>

#include "render_common_internal.h"

namespace dms {

bool DualMatrixOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (surfaceClusters <= 0) return fail("DualMatrixOptions: surfaceClusters must be > 0");
    if (cameraClusters <= 0) return fail("DualMatrixOptions: cameraClusters must be > 0");
    if (sparseSamples <= 0) return fail("DualMatrixOptions: sparseSamples must be > 0");
    if (knn <= 0) return fail("DualMatrixOptions: knn must be > 0");
    if (lightClusters <= 0) return fail("DualMatrixOptions: lightClusters must be > 0");
    if (!(epsilon >= 0) || !std::isfinite(epsilon))
        return fail("DualMatrixOptions: epsilon must be finite and >= 0");
    if (!(delta >= 0) || !std::isfinite(delta))
        return fail("DualMatrixOptions: delta must be finite and >= 0");
    if (lightSliceNeighbours <= 0) return fail("DualMatrixOptions: lightSliceNeighbours must be > 0");
    if (!(lightSliceGlobalFraction > 0 && lightSliceGlobalFraction <= 1))
        return fail("DualMatrixOptions: lightSliceGlobalFraction must be in (0, 1]");
    return true;
}

Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                        const DualMatrixOptions &options) {
    return detail::RenderOnOwnSamples(scene, common, options, "RenderDualMatrix",
                                      [&](const SurfaceSampleSet &samples) {
                                          return RenderDualMatrix(scene, common, options, samples);
                                      });
}

Result RenderDualMatrix(const SceneInput &sceneIn, const CommonOptions &common,
                        const DualMatrixOptions &options, const SurfaceSampleSet &samples) {
    return detail::RenderOnSamples(sceneIn, common, options, samples, "RenderDualMatrix", [&](Result &res, const SceneInput &scene) {
        Stats &st = res.stats;
        auto progress = [&](const char *stage) {
            if (common.progress) common.progress(stage, 1, 1);
        };

        // Hierarchy (shared structure of both passes).
        detail::StageTimer tHier;
        detail::SamplesAndHierarchy sh(samples);
        const SampleHierarchy &h = sh.hierarchy;
        std::span<const SurfaceSample> ss = sh.set.samples;
        st.seconds.surfaceSamples = tHier.Seconds();
        detail::Receivers receivers(ss, scene);

        // ---- Pass 1, camera-independent part: surface clusters, LightSlice, sparse samples.
        detail::StageTimer tLs;
        std::vector<uint8_t> objectSeen(scene.objects.size(), 0);
        for (const CameraSample &c : scene.cameraSamples) objectSeen[c.object] = 1;
        for (uint32_t o = 0; o < scene.objects.size(); ++o)
            if (!objectSeen[o] && o < sh.set.objects.size() && sh.set.objects[o].count > 0)
                ++st.counts.skippedObjects;
        // Surface clusters of objects without camera samples can reach no camera sample
        // (MaxBssrdf 0): they are dropped before anything is computed for them.
        std::vector<Slice> range;
        std::vector<Bounds3f> cbounds;
        std::vector<uint32_t> cobject;
        std::vector<float> carea;
        for (uint32_t node : h.SurfaceClusters(options.surfaceClusters)) {
            const SampleNode &nd = h.Node(node);
            uint32_t obj = ss[nd.first].object;
            if (obj >= objectSeen.size() || !objectSeen[obj]) continue;
            range.push_back({nd.first, nd.first + nd.count});
            cbounds.push_back(nd.bounds);
            cobject.push_back(obj);
            carea.push_back(nd.area);
        }
        SurfaceClusterView clusters{range, cbounds, cobject, carea};
        std::vector<RGB> irradiance(ss.size(), RGB());
        auto estimator = detail::MakeEstimator(options.exactLights, options.lightClusters,
                                               options.lightSliceNeighbours,
                                               options.lightSliceGlobalFraction,
                                               detail::MixSeed(common.seed, 1), scene, common);
        SparseLsResult sparse;
        if (clusters.size() > 0) {
            IrradiancePrepareStats prep;
            estimator->Prepare(receivers.set, range, scene.lights, *scene.visibility, &prep);
            st.counts.shadowRays += prep.shadowRays;
            sparse = SparseLsSampling(*estimator, receivers.set, clusters, {},
                                      options.sparseSamples, detail::MixSeed(common.seed, 2));
            st.counts.shadowRays += sparse.shadowRays;
        }
        st.seconds.lsSampling = tLs.Seconds();
        progress("ls_sampling");

        // ---- Pass 1, camera part: camera clusters and the maximal BSSRDF vector.
        detail::StageTimer tSc;
        std::vector<RGB> maxB;
        if (clusters.size() > 0) {
            CameraClusterOptions cco;
            cco.count = options.cameraClusters;
            CameraClusters cc = BuildCameraClusters(scene.cameraSamples, cco);
            maxB = MaxBssrdf(clusters, cc, scene, options.knn);
        }
        st.seconds.scSampling = tSc.Seconds();
        progress("sc_sampling");

        // ---- Pass 1: importance and selective reconstruction, then the hierarchy refit.
        detail::StageTimer tIrr;
        if (clusters.size() > 0) {
            ClusterImportance imp =
                ComputeClusterImportance(clusters, maxB, sparse, scene, common.exitNormalization);
            std::vector<float> threshold(clusters.size());
            for (size_t c = 0; c < clusters.size(); ++c)
                threshold[c] = options.relativeThresholds ? options.epsilon * imp.scale[c]
                                                          : options.epsilon;
            SelectiveReconstructionStats sel = SelectiveReconstruction(
                *estimator, receivers.set, clusters, {}, sparse, imp.importance, threshold,
                options.selective, irradiance);
            st.counts.irradianceFull = sel.irradianceFull;
            st.counts.shadowRays += sel.shadowRays;
        }
        sh.hierarchy.Refit(ss, irradiance);
        st.seconds.irradiance = tIrr.Seconds();
        progress("irradiance");

        // ---- Pass 2: Surface-to-Camera reconstruction with the Eq. 4 bound.
        detail::StageTimer tRender;
        GatherSettings gs;
        gs.criterion = GatherCriterion::Eq4;
        gs.threshold = options.delta;
        gs.relative = options.relativeThresholds;
        res.radiance = SurfaceToCamera(h, ss, irradiance, scene, common.exitNormalization, gs,
                                       &st.counts.gatherNodes, &st.counts.nonfinite);
        st.seconds.rendering = tRender.Seconds();
        progress("rendering");
    });
}

}  // namespace dms

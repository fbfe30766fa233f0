// Dual-Matrix Sampling end to end (paper Sec. 3.2 / Fig. 3): pass 1 (dms/methods/ls_pass.h), pass 2
// (dms/methods/sc_pass.h). See dms/dual_matrix.h.
#include <dms/dual_matrix.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <dms/sampling/camera_clusters.h>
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
                                      [&](const SurfaceSampleSet &samples) {
                                          return RenderDualMatrix(scene, common, options, samples);
                                      });
}

Result RenderDualMatrix(const SceneInput &sceneIn, const CommonOptions &common,
                        const DualMatrixOptions &options, const SurfaceSampleSet &samples) {
    return detail::RenderOnSamples(sceneIn, common, options, samples, "RenderDualMatrix", [&](Result &res, const SceneInput &scene) {
        Stats &st = res.stats;
        auto tick = [&](const char *stage) {
            if (common.progress) common.progress(stage, 1, 1);
        };

        // Hierarchy (shared structure of both passes).
        detail::StageTimer tHier;
        detail::SamplesAndHierarchy sh(samples);
        const SampleHierarchy &h = sh.hierarchy;
        std::span<const SurfaceSample> ss = sh.set.samples;
        st.seconds.surfaceSamples = tHier.Seconds();
        std::vector<RGB> irradiance(ss.size(), RGB());

        // ---- Pass 1, camera first: surface clusters, camera clusters, maximal BSSRDF, culling.
        detail::StageTimer tSc;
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
        // S = max(surfaceClusters, ceil(N / surfaceClusterSamples)) over the seen objects' samples.
        int64_t seenSamples = 0;
        for (uint32_t o = 0; o < scene.objects.size() && o < sh.set.objects.size(); ++o)
            if (objectSeen[o]) seenSamples += sh.set.objects[o].count;
        const int64_t bySize = (seenSamples + options.surfaceClusterSamples - 1) / options.surfaceClusterSamples;
        const int clusterCount = int(std::min<int64_t>(std::max<int64_t>(options.surfaceClusters, bySize),
                                                       std::numeric_limits<int>::max()));
        for (uint32_t node : h.SurfaceClusters(clusterCount)) {
            const SampleNode &nd = h.Node(node);
            uint32_t obj = ss[nd.first].object;
            if (obj >= objectSeen.size() || !objectSeen[obj]) continue;
            range.push_back({nd.first, nd.first + nd.count});
            cbounds.push_back(nd.bounds);
            cobject.push_back(obj);
            carea.push_back(nd.area);
        }
        std::vector<RGB> maxB;
        std::vector<uint8_t> keep;
        if (!range.empty()) {
            CameraClusterOptions cco;
            cco.count = options.cameraClusters;
            CameraClusters cc = BuildCameraClusters(scene.cameraSamples, cco);
            SurfaceClusterView all{range, cbounds, cobject, carea};
            maxB = MaxBssrdf(all, cc, scene, options.knn);
            // Without selective reconstruction every sample is accurate: nothing is culled.
            keep = RelevantClusters(all, maxB, scene, common.exitNormalization,
                                    options.relativeThresholds,
                                    options.selective ? options.cullFraction * options.epsilon : 0.f,
                                    common.vplClampDistance * common.vplClampDistance);
        }
        // The clusters that get light work, their samples packed into the receivers.
        std::vector<Slice> krange;
        std::vector<Bounds3f> kbounds;
        std::vector<uint32_t> kobject;
        std::vector<float> karea;
        std::vector<RGB> kmaxB;
        for (size_t c = 0; c < range.size(); ++c) {
            if (!keep[c]) continue;
            krange.push_back(range[c]);
            kbounds.push_back(cbounds[c]);
            kobject.push_back(cobject[c]);
            karea.push_back(carea[c]);
            kmaxB.push_back(maxB[c]);
        }
        std::vector<RGB>().swap(maxB);
        detail::PackedReceivers receivers(ss, scene, krange);
        std::vector<uint32_t> sliceOf;
        std::vector<Slice> slices = detail::GroupIntoSlices(
            receivers.packed, kobject,
            detail::SliceTarget(receivers.set.size(), options.lightSliceSamples,
                                options.lightSliceMinSlices),
            &sliceOf);
        SurfaceClusterView clusters{receivers.packed, kbounds, kobject, karea, sliceOf};
        st.seconds.scSampling = tSc.Seconds();
        tick("sc_sampling");

        // ---- Pass 1: LightSlice on the remaining samples.
        detail::StageTimer tSetup;
        auto estimator = detail::MakeEstimator(
            options.exactLights, options.lightClusters, options.lightSliceNeighbours,
            options.lightSliceGlobalFraction, options.lightSliceReps,
            detail::MixSeed(common.seed, 1), scene, common);
        if (clusters.size() > 0) {
            IrradiancePrepareStats prep;
            estimator->Prepare(receivers.set, slices, scene.lights, *scene.visibility, &prep);
            st.rays.lsSetup = prep.shadowRays;
        }
        st.seconds.lsSetup = tSetup.Seconds();
        tick("ls_setup");

        // ---- Pass 1: sparse samples (count scaled with the cluster size).
        detail::StageTimer tLs;
        SparseLsResult sparse;
        if (clusters.size() > 0) {
            std::vector<uint32_t> counts(clusters.size());
            for (size_t c = 0; c < clusters.size(); ++c)
                counts[c] = SparseSampleCount(clusters.range[c].size(), options.sparseSamples,
                                              options.sparseDensity);
            sparse = SparseLsSampling(*estimator, receivers.set, clusters, counts,
                                      detail::MixSeed(common.seed, 2), common.progress);
            st.rays.lsSampling = sparse.shadowRays;
        }
        st.seconds.lsSampling = tLs.Seconds();

        // ---- Pass 1: importance and selective reconstruction, then the hierarchy refit.
        detail::StageTimer tIrr;
        float moFloor = 0;  // pass-2 floor, units of the gather sum
        if (clusters.size() > 0) {
            ClusterImportance imp =
                ComputeClusterImportance(clusters, kmaxB, sparse, scene, common.exitNormalization);
            float lMax = 0;
            for (size_t c = 0; c < clusters.size(); ++c) {
                lMax = std::max(lMax, imp.scale[c]);
                float k = ExitFactor(scene.media[scene.objects[kobject[c]].medium], 1.f,
                                     common.exitNormalization);
                if (k > 0) moFloor = std::max(moFloor, imp.scale[c] / k);
            }
            moFloor *= options.thresholdFloor;
            std::vector<float> threshold(clusters.size());
            const float minThr = options.epsilon > 0 ? std::numeric_limits<float>::min() : 0.f;
            for (size_t c = 0; c < clusters.size(); ++c)
                threshold[c] = options.relativeThresholds
                                   ? std::max(options.epsilon *
                                                  std::max(imp.scale[c], options.thresholdFloor * lMax),
                                              minThr)
                                   : options.epsilon;
            std::vector<RGB> packedIrr(receivers.set.size());
            SelectiveReconstructionStats sel = SelectiveReconstruction(
                *estimator, receivers.set, clusters, {}, sparse, imp.importance, threshold,
                options.selective, packedIrr, nullptr, common.progress);
            st.counts.irradianceFull = sel.irradianceFull;
            st.rays.irradiance = sel.shadowRays;
            for (size_t c = 0; c < clusters.size(); ++c)
                std::copy(packedIrr.begin() + clusters.range[c].begin,
                          packedIrr.begin() + clusters.range[c].end,
                          irradiance.begin() + krange[c].begin);
        }
        st.counts.shadowRays = st.rays.lsSetup + st.rays.lsSampling + st.rays.irradiance;
        sh.hierarchy.Refit(ss, irradiance);
        st.seconds.irradiance = tIrr.Seconds();

        // ---- Pass 2: Surface-to-Camera reconstruction with the Eq. 4 bound.
        detail::StageTimer tRender;
        GatherSettings gs;
        gs.criterion = GatherCriterion::Eq4;
        gs.threshold = options.delta;
        gs.relative = options.relativeThresholds;
        gs.floor = moFloor;
        gs.normalCones = options.normalCones;
        res.radiance = SurfaceToCamera(h, ss, irradiance, scene, common.exitNormalization, gs,
                                       &st.counts.gatherNodes, &st.counts.nonfinite,
                                       common.progress);
        st.seconds.rendering = tRender.Seconds();
        tick("rendering");
    });
}

}  // namespace dms

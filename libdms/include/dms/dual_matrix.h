// dms/dual_matrix.h: Dual-Matrix Sampling (Wu, Li, Lin, Chuang, TVCG 2015), end to end.
//
//   Pass 1, Light-to-Surface reconstruction (paper Sec. 4.1; dms/methods/ls_pass.h), camera first:
//     1. surface clusters = a cut of the sample hierarchy, S = max(surfaceClusters,
//        ceil(N / surfaceClusterSamples)) of them (N: samples of the objects with camera
//        samples), so their size in samples stays the same as the sampling gets finer; camera
//        clusters + MaxBssrdf -> the maximal BSSRDF vector, before any light work;
//     2. culling (RelevantClusters): a cluster whose maximal BSSRDF shows that it cannot matter
//        to any camera sample gets no light work at all (irradiance 0, no sparse samples):
//          relative:  MaxComponent(MaxBssrdf_C * A_C / TotalReflectance) < cullFraction * epsilon
//          absolute:  its radiance bound under the unoccluded irradiance bound of its object
//                     < cullFraction * epsilon;
//        so pass 1 costs in proportion to the samples that are visible or near, not the object;
//     3. LightSlice prepared on the remaining samples only (packed), with slices decoupled from
//        the surface clusters and sized by that work: consecutive clusters are grouped into
//        slices of >= lightSliceSamples samples (a few hundred slices per million samples, as
//        the LightSlice authors used per million pixels);
//     4. SparseLsSampling -> maximal and mean irradiance per remaining cluster, with
//          k(n) = clamp(ceil(sparseDensity * n), min(2, n), sparseSamples)
//        samples in a cluster of n samples (SparseSampleCount): the same fraction of the
//        samples whatever the cluster size, at least 2 for a maximum, at most the paper's 8;
//     5. SelectiveReconstruction against epsilon -> the surface irradiance vector.
//   Pass 2, Surface-to-Camera reconstruction (Sec. 4.2; dms/methods/sc_pass.h): per camera sample a cut
//     of the hierarchy refined with the Eq. 4 bound against delta.
//
// Thresholds (the paper gives no numbers for epsilon and delta, nor their units). With
// relativeThresholds (default):
//   delta:   a node C is accepted for camera sample x when
//              MaxComponent(RdUpperBound(dist(x, box_C)) * Phi_C) <= delta * MaxComponent(Mo_est)
//            with Mo_est the estimate of the gather at x (lightcuts-style: the estimate of a
//            coarse cut refined with a priority queue, dms/methods/sc_pass.h). Relative to the pixel's own value
//            because one setting then serves every scene and every exposure (the error a viewer
//            sees is relative, Weber's law; lightcuts uses 2%), while an absolute delta must be
//            retuned whenever lights, units or materials change. The accepted node's estimate
//            is second order (secondOrder, sc_pass.h): K(x - P_C) Phi_C plus the Hessian term of
//            the node's flux-weighted spread, capped by the bound. So delta keeps its meaning (the
//            bound of an accepted node's contribution relative to the estimate; the bound of its
//            error too), but a node's actual error is now a small fraction of its bound: the
//            first-order estimate's systematic underestimate is gone, and the default is 10x the
//            first-order one's.
//   epsilon: cluster C is averaged when M_C < epsilon * L_scale(object), with M_C and L_scale as
//            in ComputeClusterImportance (dms/methods/ls_pass.h): M_C is the Eq. 4 bound of the whole
//            cluster towards its nearest camera clusters, L_scale the object's typical pixel
//            value. Pass 1 has no pixel values yet, so the object's scale stands in for them.
//   Floors: neither relative threshold can run away to 0. With L_max the largest L_scale of the
//   scene's objects (and Mo_max = the same in the units of the gather sum):
//     pass 1: threshold_C = epsilon * max(L_scale(o), thresholdFloor * L_max), and at least
//             FLT_MIN when epsilon > 0 (so an object whose sparse samples are all black, L_scale
//             0, averages its clusters - to 0 - instead of refining all of them);
//     pass 2: accept when bound <= delta * max(MaxComponent(Mo_est), thresholdFloor * Mo_max)
//             (a zero or tiny running estimate does not force refinement to the leaves).
//   epsilon 0 / delta 0 still turn the approximations off.
// With relativeThresholds false both are absolute radiance (W/(m^2 sr)): delta bounds
// ExitFactor(x) * Eq. 4 per node, epsilon bounds M_C.
// epsilon 0 and delta 0 turn both approximations off (every cluster accurate, every node refined
// to the leaves); with exactLights as well the result equals the reference method up to float
// summation order.
#pragma once

#include <string>

#include <dms/export.h>
#include <dms/multiple_scattering.h>
#include <dms/sampling/surface_samples.h>

namespace dms {

struct DMS_EXPORT DualMatrixOptions {
    /// Fewest surface clusters of pass 1 (cut of the sample hierarchy). Paper: 4,096 ("makes only
    /// slight difference"). > 0. The count used is
    ///   S = max(surfaceClusters, ceil(N / surfaceClusterSamples)),
    /// N the samples of the objects that have camera samples: the clusters keep their size in
    /// samples as the sampling gets finer (fewer accurate samples at 400k: 31.7k instead of
    /// 49.9k). Its effect on the error is not systematic: on bench_closeup (bunny) the error
    /// moves by up to 2x with any change of the partition (surfaceclustersamples 20 / 24 / 32 /
    /// 48 at 400k: 0.46 / 0.38 / 0.37 / 0.64%), because it is dominated by LightSlice's
    /// slice-correlated, low-frequency error (exactlights: 0.13% at 400k, 0.09% at 100k;
    /// lightclusters 600: 0.24% / 0.25%), which follows the slices the partition makes.
    int surfaceClusters = 4096;
    /// Samples per surface cluster that sets S on finely sampled objects (above). > 0. Default
    /// 24: the close-up's cluster size at 100k samples and 4,096 clusters.
    int surfaceClusterSamples = 24;
    /// Camera clusters (6D kd split of the camera samples). Paper: 4,096. > 0.
    int cameraClusters = 4096;
    /// Most random samples per surface cluster for the maximal irradiance. Paper: 8. > 0.
    int sparseSamples = 8;
    /// Sparse samples per sample of a cluster (rule in the header comment, step 4). In (0, 1].
    /// Default 1/16: 8 samples (the paper's number) from clusters of 128 samples up.
    float sparseDensity = 1.f / 16.f;
    /// Camera-first culling (step 2) as a fraction of epsilon. >= 0; 0 keeps every cluster that
    /// can reach a camera sample at all. Default 0.01: a culled cluster could add at most 1% of
    /// epsilon to a camera sample lit like its own surroundings, so it may be up to 100 times
    /// brighter than them before it matters at the epsilon level.
    float cullFraction = 0.01f;
    /// LightSlice slice size (step 3), samples per slice. > 0. Default 2,048 (about 490 slices
    /// per million samples).
    int lightSliceSamples = 2048;
    /// Fewest LightSlice slices (smaller slices on small problems, so the reduced matrix keeps
    /// enough rows; at most one per surface cluster). > 0.
    int lightSliceMinSlices = 128;
    /// LightSlice representative receivers (reduced-matrix rows) per slice. > 0.
    int lightSliceReps = 4;
    /// Floor of both relative thresholds as a fraction of the scene's largest object scale
    /// (header comment). >= 0.
    float thresholdFloor = 0.01f;
    /// Nearest camera clusters per surface cluster for the maximal BSSRDF. Paper: K = 10. > 0.
    int knn = 10;
    /// LightSlice light clusters per slice (= shadow rays per accurate sample), Table 2's
    /// "Num. LC" (190-1200). Default 300: inside the paper's range, near its lower end that
    /// the paper used for its simplest scenes (Sculpture 200, Cathedral 190), and the LightSlice
    /// module's own default. > 0.
    int lightClusters = 300;
    /// Pass-1 threshold (see the header comment for the exact form). >= 0. Default 0.005 (the
    /// paper gives no value; bench_closeup: about the error of Jensen-Buhler at maxerror 0.05).
    float epsilon = 0.005f;
    /// Pass-2 threshold (see the header comment). >= 0. Default 0.1 with the second-order node
    /// estimate (secondOrder): on bench_closeup (bunny, 100k samples) pass 2 visits 0.26x the
    /// nodes of 0.01 at about the same RMSE/mean (0.544% vs 0.528%; LightSlice's error
    /// dominates: with exact lights and epsilon 0.01 pass 2's own error is 0.15% at 0.1, where the
    /// first-order estimate had 0.65% at 0.05); at 0.2 the error doubles (docs/integrator.md).
    /// First order (secondOrder false) the default was 0.01.
    float delta = 0.1f;
    /// Pass 2 with the oriented kernel: a node the distance-only bound (over every normal) would
    /// refine is first re-bounded with its normal cone and the camera sample's normal
    /// (GatherSettings::normalCones). Off by default: on the bunny close-up at 100k samples it
    /// visits 0.46x the nodes but its bound (KernelUpperBound(KernelPairRange), in double)
    /// costs several kernel evaluations, so pass 2 took 2.5x longer (docs/integrator.md).
    bool normalCones = false;
    /// Pass 2's second-order node estimate (GatherSettings::secondOrder).
    bool secondOrder = true;
    /// true: epsilon and delta relative (default); false: absolute radiance.
    bool relativeThresholds = true;
    /// false: every sample gets accurate irradiance (Table 2's "w/o selective").
    bool selective = true;
    /// true: LightSlice replaced by every light, exactly (ExactIrradianceEstimator).
    bool exactLights = false;
    /// LightSlice: neighbouring slices per refinement and global clustering fraction
    /// (the paper authors' 8 and 0.3).
    int lightSliceNeighbours = 8;
    float lightSliceGlobalFraction = 0.3f;

    bool IsValid(std::string *why) const;
};

/// Renders the multiple-scattering radiance of every camera sample with Dual-Matrix Sampling.
/// Generates the surface samples (GenerateSurfaceSamples with `common`) and calls the overload
/// below. Result::radiance[i] belongs to scene.cameraSamples[i], in W/(m^2 sr) (VPL units).
/// Stats: seconds.surfaceSamples (sampling + hierarchy), scSampling (surface and camera
/// clusters, MaxBssrdf, culling), lsSetup (LightSlice preparation on the remaining samples),
/// lsSampling (sparse sampling), irradiance (selective reconstruction + refit), rendering (pass
/// 2); rays per stage in stats.rays;
/// counts: surfaceSamples, culledObjects, skippedObjects (objects with samples but no camera
/// sample: nothing is computed for them), irradianceFull (samples with accurate irradiance),
/// cameraSamples, shadowRays, gatherNodes (nodes visited plus samples summed in pass 2),
/// nonfinite. Throws std::invalid_argument on invalid options or input (missing visibility,
/// camera sample on an unknown object, ...).
DMS_EXPORT Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                                   const DualMatrixOptions &options);

/// The same on prebuilt surface samples (shared with the other methods for comparisons).
/// Stats::seconds.surfaceSamples then only counts the hierarchy build. The hierarchy reorders a
/// private copy of the samples.
DMS_EXPORT Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                                   const DualMatrixOptions &options,
                                   const SurfaceSampleSet &samples);

/// The same, taking the samples over: the hierarchy reorders them in place, so no second copy
/// of the sample set exists (the overload without prebuilt samples uses it). Identical results.
DMS_EXPORT Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                                   const DualMatrixOptions &options, SurfaceSampleSet &&samples);

}  // namespace dms

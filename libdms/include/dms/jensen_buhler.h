// dms/jensen_buhler.h: the baseline of the paper's comparisons, Jensen & Buhler 2002's two-pass
// hierarchical method as pbrt-v2 implements it, on the library's shared
// surface samples and hierarchy:
//   pass 1: irradiance at EVERY surface sample through an IrradianceEstimator (LightSlice with
//           `lightClusters` clusters per slice, slices = a cut of `slices` surface clusters, as
//           the paper's experiments did - "matrix sampling approaches [8], [9] were employed" -
//           or every light exactly);
//   pass 2: per camera sample the hierarchy is refined with the maximum-solid-angle criterion
//           (paper Eq. 5): a node is used as one source when A_C / |x - P_C|^2 < maxError and x
//           lies outside its box; leaves are summed exactly.
// Differences from pbrt-v2, deliberately shared with the other methods: a BVH instead of an
// octree, flux Phi = sum E_j A_j per node (pbrt-v2's unweighted mean of child irradiance is
// wrong), Fresnel at entry per light (Eq. 3), one hierarchy per object.
#pragma once

#include <string>

#include <dms/export.h>
#include <dms/multiple_scattering.h>
#include <dms/sampling/surface_samples.h>

namespace dms {

struct DMS_EXPORT JensenBuhlerOptions {
    /// MSA threshold of Eq. 5 (pbrt-v2 `maxerror`; the paper's JB runs use 0.05). >= 0; 0
    /// refines every node to its leaves (exact gather).
    float maxError = 0.05f;
    /// LightSlice light clusters per slice (the paper's JB runs: 50-400). > 0.
    int lightClusters = 300;
    /// LightSlice slices: a cut of this many surface clusters of the hierarchy. > 0; 0 (default):
    /// sized by the work, ceil(samples / lightSliceSamples) - the same machinery as DMS's.
    int slices = 0;
    /// Samples per LightSlice slice when `slices` is 0. > 0. Smaller than DMS's 2,048 because JB
    /// estimates every sample with its slice's lights, so its error follows the slice size
    /// (bench_closeup, bunny at 100k samples: 0.63% RMSE/mean at 256 samples per slice, 0.52% at
    /// 100, against 1.1% at 2,048); 128 keeps the baseline near its best for ~10% of its time.
    int lightSliceSamples = 128;
    /// LightSlice representative receivers per slice. > 0 (one per slice, as the authors').
    int lightSliceReps = 1;
    /// true: every light at every sample exactly instead of LightSlice.
    bool exactLights = false;
    /// The gather's second-order node estimate (GatherSettings::secondOrder), the same as DMS's.
    bool secondOrder = true;
    bool IsValid(std::string *why) const;
};

/// Renders with the JB baseline. Stats: seconds.surfaceSamples (sampling + hierarchy), lsSetup
/// (LightSlice preparation), irradiance (every sample), rendering (pass 2), rays per stage;
/// counts.irradianceFull = number of surface samples (all are computed), gatherNodes, shadowRays.
/// Throws std::invalid_argument on invalid options or input.
DMS_EXPORT Result RenderJensenBuhler(const SceneInput &scene, const CommonOptions &common,
                                     const JensenBuhlerOptions &options);
/// The same on prebuilt surface samples (the hierarchy reorders a private copy of them).
DMS_EXPORT Result RenderJensenBuhler(const SceneInput &scene, const CommonOptions &common,
                                     const JensenBuhlerOptions &options,
                                     const SurfaceSampleSet &samples);
/// The same, taking the samples over (reordered in place, no second copy; the overload without
/// prebuilt samples uses it). Identical results.
DMS_EXPORT Result RenderJensenBuhler(const SceneInput &scene, const CommonOptions &common,
                                     const JensenBuhlerOptions &options, SurfaceSampleSet &&samples);

}  // namespace dms

// dms/dual_matrix.h: Dual-Matrix Sampling (Wu, Li, Lin, Chuang, TVCG 2015), end to end.
//
//   Pass 1, Light-to-Surface reconstruction (paper Sec. 4.1; dms/ls_pass.h):
//     surface clusters = a cut of the sample hierarchy; LightSlice prepared with slices = surface
//     clusters; SparseLsSampling -> maximal irradiance; camera clusters + MaxBssrdf -> maximal
//     BSSRDF; SelectiveReconstruction against epsilon -> the surface irradiance vector.
//   Pass 2, Surface-to-Camera reconstruction (Sec. 4.2; dms/sc_pass.h): per camera sample a cut
//     of the hierarchy refined with the Eq. 4 bound against delta.
//
// Thresholds (the paper gives no numbers for epsilon and delta, nor their units). With
// relativeThresholds (default):
//   delta:   a node C is accepted for camera sample x when
//              MaxComponent(RdUpperBound(dist(x, box_C)) * Phi_C) <= delta * MaxComponent(Mo_est)
//            with Mo_est the running estimate of the gather at x (lightcuts-style; refined in
//            order of decreasing bound with a priority queue). Relative to the pixel's own value
//            because one setting then serves every scene and every exposure (the error a viewer
//            sees is relative, Weber's law; lightcuts uses 2%), while an absolute delta must be
//            retuned whenever lights, units or materials change.
//   epsilon: cluster C is averaged when M_C < epsilon * L_scale(object), with M_C and L_scale as
//            in ComputeClusterImportance (dms/ls_pass.h): M_C is the Eq. 4 bound of the whole
//            cluster towards its nearest camera clusters, L_scale the object's typical pixel
//            value. Pass 1 has no pixel values yet, so the object's scale stands in for them.
// With relativeThresholds false both are absolute radiance (W/(m^2 sr)): delta bounds
// ExitFactor(x) * Eq. 4 per node, epsilon bounds M_C.
// epsilon 0 and delta 0 turn both approximations off (every cluster accurate, every node refined
// to the leaves); with exactLights as well the result equals the reference method up to float
// summation order.
#pragma once

#include <string>

#include <dms/multiple_scattering.h>
#include <dms/surface_samples.h>

namespace dms {

struct DualMatrixOptions {
    /// Surface clusters of pass 1 (cut of the sample hierarchy; also LightSlice's slices).
    /// Paper: 4,096 ("makes only slight difference"). > 0.
    int surfaceClusters = 4096;
    /// Camera clusters (6D kd split of the camera samples). Paper: 4,096. > 0.
    int cameraClusters = 4096;
    /// Random samples per surface cluster for the maximal irradiance. Paper: 8. > 0.
    int sparseSamples = 8;
    /// Nearest camera clusters per surface cluster for the maximal BSSRDF. Paper: K = 10. > 0.
    int knn = 10;
    /// LightSlice light clusters per slice (= shadow rays per accurate sample), Table 2's
    /// "Num. LC" (190-1200). Default 300: inside the paper's range, near its lower end that
    /// the paper used for its simplest scenes (Sculpture 200, Cathedral 190), and the LightSlice
    /// module's own default. > 0.
    int lightClusters = 300;
    /// Pass-1 threshold (see the header comment for the exact form). >= 0. Default 0.01.
    float epsilon = 0.01f;
    /// Pass-2 threshold (see the header comment). >= 0. Default 0.01.
    float delta = 0.01f;
    /// true: epsilon and delta relative (default); false: absolute radiance.
    bool relativeThresholds = true;
    /// false: every sample gets accurate irradiance (Table 2's "w/o selective").
    bool selective = true;
    /// true: LightSlice replaced by every light, exactly (ExactIrradianceEstimator).
    bool exactLights = false;
    /// LightSlice: neighbouring slices per refinement and global clustering fraction
    /// (algorithms.md 4: the authors' 8 and 0.3).
    int lightSliceNeighbours = 8;
    float lightSliceGlobalFraction = 0.3f;

    bool IsValid(std::string *why) const;
};

/// Renders the multiple-scattering radiance of every camera sample with Dual-Matrix Sampling.
/// Generates the surface samples (GenerateSurfaceSamples with `common`) and calls the overload
/// below. Result::radiance[i] belongs to scene.cameraSamples[i], in W/(m^2 sr) (VPL units).
/// Stats: seconds.surfaceSamples (sampling + hierarchy), lsSampling (camera-independent part of
/// pass 1: surface clusters, LightSlice preparation, sparse sampling), scSampling (camera
/// clusters + MaxBssrdf), irradiance (selective reconstruction + refit), rendering (pass 2);
/// counts: surfaceSamples, culledObjects, skippedObjects (objects with samples but no camera
/// sample: nothing is computed for them), irradianceFull (samples with accurate irradiance),
/// cameraSamples, shadowRays, gatherNodes (nodes visited plus samples summed in pass 2),
/// nonfinite. Throws std::invalid_argument on invalid options or input (missing visibility,
/// camera sample on an unknown object, ...).
Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                        const DualMatrixOptions &options);

/// The same on prebuilt surface samples (shared with the other methods for comparisons).
/// Stats::seconds.surfaceSamples then only counts the hierarchy build.
Result RenderDualMatrix(const SceneInput &scene, const CommonOptions &common,
                        const DualMatrixOptions &options, const SurfaceSampleSet &samples);

}  // namespace dms

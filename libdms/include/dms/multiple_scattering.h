// dms/multiple_scattering.h: the library's front door. A host fills a SceneInput (translucent
// meshes, their media, light samples, camera samples, a visibility service) and gets back the
// multiple-scattering radiance of every camera sample, computed by one of four methods on the
// same surface samples and light samples:
//
//   Method::DualMatrix   Wu et al. 2015 (the paper): selective LS reconstruction + Eq. 4 gather
//   Method::JensenBuhler Jensen & Buhler 2002 two-pass, MSA criterion (Eq. 5), as pbrt-v2
//   Method::Arbree       Arbree et al. 2008 single-pass subsurface lightcuts (Eq. 6)
//   Method::Reference    exact: every VPL at every surface sample, every surface sample per
//                        camera sample (the discretised problem with no further approximation)
//
// Radiance convention (paper Eq. 3, discretised):
//   L(x_o, w_o) = ExitFactor(w_o) * sum_j R_d(|x_o - x_j|) E_j A_j,
//   E_j = sum_k Ft(eta, w_k) * VplIrradiance(k -> j) * V(k, j)
// with ExitFactor = (1/pi) Ft(eta, w_o) (or pbrt's normalised variant, CommonOptions).
// Unless CommonOptions::singleScattering is false, the single-scattering radiance of every
// camera sample (dms/methods/single_scattering.h) is added to it, the same way for every method.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <dms/diffusion/profile.h>
#include <dms/export.h>
#include <dms/light_samples.h>
#include <dms/sampling/surface_samples.h>
#include <dms/scene_input.h>
#include <dms/spectrum.h>

namespace dms {

/// Everything the host provides. All spans must stay valid during the call.
struct SceneInput {
    std::span<const TranslucentObject> objects;
    std::span<const DiffusionProfile> media;    ///< TranslucentObject::medium indexes this
    std::span<const Vpl> lights;                ///< the VPLs (same set for every method)
    std::span<const CameraSample> cameraSamples;
    const Visibility *visibility = nullptr;     ///< required
    const ViewFrustum *frustum = nullptr;       ///< optional: cull objects outside it
    float sceneRadius = 1;                      ///< bounding-sphere radius of the whole scene
                                                ///< (single scattering: distances >= 1e-3 of it)
    float rayEpsilon = 1e-4f;                   ///< shadow-ray offset, scene units
};

/// The medium index of camera sample c (CameraSample::medium, or its object's medium). No
/// range checks: the methods validate the scene first.
inline uint32_t MediumOf(const SceneInput &scene, const CameraSample &c) {
    return c.medium != kObjectMedium ? c.medium : scene.objects[c.object].medium;
}
/// The profile of camera sample c (scene.media[MediumOf(scene, c)]).
inline const DiffusionProfile &CameraProfile(const SceneInput &scene, const CameraSample &c) {
    return scene.media[MediumOf(scene, c)];
}

enum class Method { DualMatrix, JensenBuhler, Arbree, Reference };

/// Parses "dms", "jb", "arbree", "reference"; returns false on anything else.
DMS_EXPORT bool ParseMethod(std::string_view name, Method *method);
DMS_EXPORT const char *MethodName(Method m);

/// Reports progress of long stages: `stage` is a short name ("irradiance", "rendering"),
/// `done`/`total` count work items. Called from one thread at a time; must be cheap.
using ProgressCallback = std::function<void(const char *stage, int64_t done, int64_t total)>;

/// Per-stage wall-clock seconds and work counters; field names match dms_render's stats JSON.
/// The stages are disjoint and run in sequence, so their seconds add up to the method's time:
///   surfaceSamples  sampling + hierarchy
///   lsSetup         IrradianceEstimator::Prepare (LightSlice's reduced matrix and clustering)
///   lsSampling      DMS: sparse samples (paper Fig. 3's sampled LS matrix); others 0
///   scSampling      DMS: camera clusters, maximal BSSRDF and the camera-first culling
///   irradiance      irradiance of the samples that need it (+ hierarchy refit)
///   rendering       pass 2 (the gathers)
struct Stats {
    struct Seconds {
        double surfaceSamples = 0, lsSetup = 0, lsSampling = 0, scSampling = 0, irradiance = 0,
               rendering = 0;
        double singleScattering = 0;  ///< the single-scattering stage (dms/methods/single_scattering.h)
    } seconds;
    /// Shadow rays per stage (Counts::shadowRays is their sum).
    struct Rays {
        int64_t lsSetup = 0, lsSampling = 0, irradiance = 0;
    } rays;
    struct Counts {
        int64_t surfaceSamples = 0;   ///< surface samples generated (after culling)
        int64_t culledObjects = 0;    ///< translucent objects outside the view frustum
        int64_t irradianceFull = 0;   ///< samples whose irradiance was computed accurately
        int64_t cameraSamples = 0;
        int64_t shadowRays = 0;       ///< occlusion queries issued by libdms
        int64_t gatherNodes = 0;      ///< hierarchy nodes (or triples) visited in the gathers
        int64_t nonfinite = 0;        ///< NaN/Inf results replaced by 0 (should be 0)
        int64_t skippedObjects = 0;   ///< objects with samples but no camera sample (not evaluated)
        int64_t cacheLookups = 0;     ///< form-factor cache lookups (Method::Arbree only)
        int64_t cacheHits = 0;        ///< of which found the entry (Method::Arbree only)
        /// Exit queries of the single-scattering stage (Visibility::Exit); each traces a ray to
        /// the boundary and, for light connections, an occlusion ray beyond it.
        int64_t singleScatteringQueries = 0;
        /// Camera samples whose single scattering was skipped: no exit queries from the host, a
        /// medium without ScatteringCoefficients (fitted profiles), or an eye ray under total
        /// internal reflection. 0 when singleScattering is off.
        int64_t singleScatteringSkipped = 0;
        int64_t cutSizeTotal = 0;     ///< sum over camera samples of the final cut size (Arbree only)
        int64_t cutSizeMax = 0;       ///< largest final cut of one camera sample (Arbree only)
    } counts;
};

/// Options shared by every method, so that all of them run on identical surface samples, VPLs,
/// clamping and Fresnel conventions (otherwise comparisons mean nothing).
struct DMS_EXPORT CommonOptions {
    /// Poisson-disk radius of the surface samples, scene units. 0: derived per object from its
    /// medium, radiusPerMfp * (smallest mean free path 1/sigma_t' over channels).
    float sampleRadius = 0;
    /// If > 0, a target number of surface samples per object (overrides sampleRadius).
    int64_t surfaceSamplesPerObject = 0;
    /// Default spacing relative to the mean free path (used when sampleRadius == 0).
    float radiusPerMfp = 0.5f;
    /// Upper limit on the total number of surface samples; exceeding it is an error, not a
    /// silent truncation (protects against unit mistakes that would need billions).
    int64_t maxSurfaceSamples = 50'000'000;
    /// Distance clamp of the VPL 1/d^2 singularity, scene units (0: off).
    float vplClampDistance = 0;
    /// Directional exit factor of Eq. 3 (Jensen's as written, or pbrt's normalised).
    ExitNormalization exitNormalization = ExitNormalization::Jensen;
    /// The geometry the kernel of every method sees (DiffusionProfile::Kernel): Oriented
    /// (default; the dipole along the incident sample's normal, flux along the exit normal, which
    /// carries a convex body's size and transmission) or Planar (the paper's R_d(|x_o - x_i|)).
    /// Fitted profiles are always planar.
    KernelGeometry kernelGeometry = KernelGeometry::Oriented;
    /// Add the single-scattering term (Jensen et al. 2001, Sec. 4.1; dms/methods/single_scattering.h)
    /// to every camera sample's radiance, identically for every method. false: the seed paper's
    /// model alone (multiple scattering only), bit-identical to the results without the stage.
    bool singleScattering = true;
    /// Light connections per camera sample of the single-scattering estimate (>= 1).
    int singleScatteringSamples = 16;
    /// The gather kernel of every method: true (default) integrates R_d over each sample's
    /// footprint, a disk of the object's mean sample area (DiffusionProfile::WithFootprint), up
    /// to the switch distance and evaluates R_d at the sample beyond; false evaluates R_d at the
    /// sample everywhere (the point kernel of the paper's Eq. 3, grainy at the default spacing).
    bool footprintKernel = true;
    /// How the surface samples' areas A_j are computed (SurfaceSamplerOptions::areas).
    SampleAreas sampleAreas = SampleAreas::Voronoi;
    /// Largest fraction of the plane integral of R_d the switch to the point kernel may lose,
    /// per channel (sets the switch distance; in (0, 1)).
    float footprintSwitchTolerance = 1e-3f;
    uint64_t seed = 0;       ///< all randomness derives from this
    int nthreads = 0;        ///< 0: all hardware threads
    ProgressCallback progress;  ///< optional

    bool IsValid(std::string *why) const;
};

struct Result {
    std::vector<RGB> radiance;  ///< one per SceneInput::cameraSamples entry
    Stats stats;
};

}  // namespace dms

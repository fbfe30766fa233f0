// dms_pbrt/integrator.h: the integrator adapter, shaped like a pbrt-v4 Integrator: created from
// the scene's `Integrator "dms" | "jb" | "arbree" | "reference"` entity in a static Create()
// that turns its parameters into libdms's typed options, then renders a HostScene with libdms
// plugged into the image loop.
//
// Parameters (all optional; defaults in docs/scene-format.md):
//   shared by every method (so comparisons run on identical samples and lights):
//     integer envvpls, areavpls, indirectvpls, vpldepth; string envsampling; float vplclamp;
//     bool translucentlight
//     float sampleradius; integer surfacesamples; float radiuspermfp;
//     string exitnormalization ("jensen" | "normalized"); string diffuseshading ("mrcs" |
//     "exact"); integer mrcsrows, mrcsclusters; bool singlescattering (true), integer
//     singlescatteringsamples (16); bool transmission (true: unscattered light through
//     translucent objects, render.h)
//   dms:       integer surfaceclusters, cameraclusters, sparsesamples, knn, lightclusters;
//              float epsilon, delta; bool relativethresholds, selective, exactlights
//   jb:        float maxerror; integer lightclusters, slices; bool exactlights
//   arbree:    float relerror; integer maxcut, cachesize
// Parameters of another method are accepted (and ignored), so `--method` can switch the method
// of a scene file; a name no method knows is an error (a warning with --permissive).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <dms/arbree.h>
#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/multiple_scattering.h>
#include <dms/lights/row_column_sampling.h>
#include <dms_pbrt/caustics.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/render.h>
#include <dms_pbrt/scene_description.h>
#include <dms_pbrt/vpls.h>

namespace dms::pbrt {

/// pbrt-v4's integrator names and the parameters each reads. A scene naming one of them renders
/// with the default method ("dms", or --method) with one note that names the integrator and its
/// parameters as not used; a name neither pbrt-v4 nor libdms knows is an error.
const std::map<std::string, std::vector<std::string>> &PbrtV4IntegratorParameters();

/// Every integrator parameter, typed.
struct IntegratorSettings {
    Method method = Method::DualMatrix;
    CommonOptions common;
    DualMatrixOptions dualMatrix;
    JensenBuhlerOptions jensenBuhler;
    ArbreeOptions arbree;
    VplOptions vpl;
    CausticOptions caustics;  ///< the caustic photon map (caustics.h)
    bool mrcsDiffuse = true;  ///< shade non-translucent surfaces with MRCS (else every VPL)
    bool mrcsInterleaved = true;  ///< MRCS clusters shared by a pixel's samples (else per sample)
    bool transmission = true;  ///< "transmission": RenderSettings::transmission
    MrcsOptions mrcs;
};

/// What a render produced besides the image.
struct IntegratorStats {
    Stats libdms;            ///< from the multiple-scattering call (zeros if none was made)
    VplSet::Counts vplCounts;
    int64_t vpls = 0;
    double vplSeconds = 0;
    int64_t causticPhotons = 0;  ///< photons stored in the caustic map
    int64_t causticPaths = 0;    ///< caustic photon paths traced
    double causticSeconds = 0;
    float clampDistance = 0;  ///< absolute VPL distance clamp used, scene units
    RenderOutput render;     ///< image, counters and seconds of the image loop
    int64_t shadowRays = 0;  ///< all occlusion queries (libdms + diffuse shading)
};

class SubsurfaceIntegrator {
  public:
    /// The names every method knows (for `--set` validation and docs).
    static const std::vector<std::string> &ParameterNames();
    /// The pbrt type of a known parameter ("integer", "float", "bool", "string"), or "".
    static std::string ParameterType(const std::string &name);

    /// Reads the entity's parameters (the entity name picks the method unless `methodOverride`
    /// is non-empty). Throws SceneError at the parameter's location for bad values, unknown
    /// methods and (unless permissive) unknown parameters; warnings go to `warnings`.
    static std::unique_ptr<SubsurfaceIntegrator> Create(const SceneEntity &entity,
                                                        const std::string &methodOverride,
                                                        bool permissive,
                                                        std::vector<std::string> *warnings);

    explicit SubsurfaceIntegrator(IntegratorSettings settings) : settings_(std::move(settings)) {}

    const IntegratorSettings &Settings() const { return settings_; }
    IntegratorSettings &MutableSettings() { return settings_; }

    /// Generates the VPLs, renders the image with libdms for the translucent surfaces.
    IntegratorStats Render(HostScene &scene, const RenderSettings &render) const;

  private:
    Result RunMultipleScattering(const SceneInput &in) const;
    IntegratorSettings settings_;
};

}  // namespace dms::pbrt

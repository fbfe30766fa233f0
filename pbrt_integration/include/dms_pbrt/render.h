// dms_pbrt/render.h: the image loop. Per pixel, `spp` stratified eye rays placed around the pixel
// centre by the scene's pixel filter (HostScene::Filter(), filter importance sampling):
//  - escaped rays see the environment (LightSet::EscapedRadiance);
//  - area-light surfaces add their emitted radiance;
//  - diffuse surfaces are shaded from the VPLs (reflectance/pi * irradiance) through a
//    DiffuseShadingFn, called once per band of image rows with every shading point of the band,
//    grouped by pixel (dms::ShadingGroups: a pixel's diffuse points, direct or seen in a mirror,
//    are consecutive, weighted by their share of the pixel; only the weighted sum per pixel
//    reaches the image) (default: ExactDiffuseShading, every VPL with a shadow ray; plug
//    MrcsDiffuseShading or your own);
//  - eye rays (a pixel's spp) and mirror rays go to the geometry in batches (Embree packets);
//  - translucent surfaces get the Fresnel-weighted mirror reflection of their smooth boundary,
//    F_r(eta, cos) * (radiance along the mirror direction: environment, emitter, or a diffuse
//    surface shaded from the VPLs; a translucent surface met by a mirror or transmitted ray
//    continues the chain with its own mirror and transmission rays, up to 4 specular events
//    from the eye, but its multiple scattering is not evaluated),
//    plus (RenderSettings::transmission, integrator "bool transmission", default true) the
//    unscattered light through the object: the eye ray refracted in, attenuated by
//    exp(-sigma_t T) (unreduced sigma_t of DiffusionProfile::Scattering(); media without it
//    transmit nothing) over the distance T to the same object's far side, refracted out with
//    F_t there, then shaded like a mirror ray (total internal reflection at the exit is not
//    followed; transmittances below 1% continue by Russian roulette). Visible where parts are
//    thin against the mean free path (ears, fingers, thin shells),
//    plus the multiple-scattering term, evaluated ONCE per pixel per translucent object hit (paper
//    Sec. 5.1): the first sub-pixel sample hitting object k gives the pixel's CameraSample for k,
//    weighted by k's coverage (the fraction of the pixel's samples that hit k). All camera samples
//    of the image go to ONE call of the MultipleScatteringFn (libdms), whose radiance times the
//    weight is added to the pixel.
// Deterministic for a seed and independent of the number of threads: each pixel's random numbers
// derive from (seed, full-raster pixel index), reductions run in a fixed order. Non-finite pixel
// values are replaced by 0 and counted.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <dms/light_samples.h>
#include <dms/multiple_scattering.h>
#include <dms/lights/row_column_sampling.h>
#include <dms/scene_input.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/vpls.h>

namespace dms::pbrt {

class CausticMap;

/// Multiple-scattering radiance of each camera sample (W/m^2/sr, RGB), one result per input.
using MultipleScatteringFn = std::function<std::vector<RGB>(std::span<const CameraSample>)>;
/// Outgoing radiance of each diffuse shading point (reflectance/pi * irradiance), one per input;
/// the groups are the pixels (an estimator may share work within a group as long as each
/// group's weighted sum stays an estimate of its pixel, see dms::ShadingGroups).
using DiffuseShadingFn =
    std::function<std::vector<RGB>(std::span<const ShadingPoint>, const ShadingGroups &)>;

/// Every VPL at every point, one shadow ray each (dms::ShadeDiffuseExact), with the scene's
/// visibility, ray epsilon and the given absolute distance clamp. `vpls` must outlive the result.
DiffuseShadingFn ExactDiffuseShading(const HostScene &scene, std::span<const Vpl> vpls,
                                     float clampDistance);
/// Matrix row-column sampling with `options` (clampDistance2 and rayEpsilon are overwritten from
/// the scene and clampDistance; the seed is mixed per call). `interleaved`: the clusters of a
/// pixel's samples are shared across them (dms::ShadeDiffuseMrcsInterleaved, about
/// options.columns shadow rays per pixel); else every sample pays every cluster
/// (dms::ShadeDiffuseMrcs, options.columns per sample).
DiffuseShadingFn MrcsDiffuseShading(const HostScene &scene, std::span<const Vpl> vpls,
                                    float clampDistance, const MrcsOptions &options,
                                    bool interleaved = true);

struct RenderSettings {
    int spp = 0;        ///< sub-pixel samples; 0: the scene's "pixelsamples"
    uint64_t seed = 0;  ///< all randomness of the image loop
    int nthreads = 0;   ///< 0: all hardware threads (a TBB arena of this size runs everything,
                        ///< the callbacks included)
    int bandRows = 16;  ///< image rows per diffuse-shading call (bounds memory)
    bool transmission = true;  ///< unscattered light through translucent objects (see above)
    /// Optional caustic photon map (caustics.h): its estimate rho / pi E is added at every
    /// diffuse hit of the eye rays and of their specular chain. Not owned; null: none.
    const CausticMap *caustics = nullptr;
    ProgressCallback progress;  ///< optional: ("rendering", rows done, rows)
    bool IsValid(std::string *why) const;
};

struct RenderCounters {
    int64_t pixels = 0;
    int64_t eyeRays = 0;
    int64_t mirrorRays = 0;        ///< Fresnel reflection rays from translucent surfaces
    int64_t transmissionRays = 0;  ///< refracted eye rays inside translucent objects + their exits
    int64_t diffusePoints = 0;     ///< shading points handed to the DiffuseShadingFn
    int64_t cameraSamples = 0;     ///< handed to the MultipleScatteringFn
    int64_t diffuseShadowRays = 0; ///< traced by the visibility service during diffuse shading
    int64_t nonfinite = 0;         ///< pixels with NaN/Inf replaced by 0
};

struct RenderSeconds {
    double tracing = 0;              ///< eye and mirror rays, classification
    double diffuse = 0;              ///< DiffuseShadingFn calls
    double multipleScattering = 0;   ///< the MultipleScatteringFn call
    double total = 0;
};

struct RenderOutput {
    Image image;  ///< the film's crop (GetFilm().Width() x Height()), linear RGB
    RenderCounters counts;
    RenderSeconds seconds;
};

/// Renders the scene. `ms` may be empty (translucent surfaces then show only their specular
/// reflection); `diffuse` empty means ExactDiffuseShading(scene, vpls, clampDistance).
/// Throws std::invalid_argument for invalid settings and std::runtime_error if a callback
/// returns the wrong number of results.
RenderOutput RenderImage(const HostScene &scene, std::span<const Vpl> vpls, float clampDistance,
                         const RenderSettings &settings, const MultipleScatteringFn &ms,
                         const DiffuseShadingFn &diffuse = {});
/// The same with a VplSet (its VPLs and clamp distance).
inline RenderOutput RenderImage(const HostScene &scene, const VplSet &vpls,
                                const RenderSettings &settings, const MultipleScatteringFn &ms,
                                const DiffuseShadingFn &diffuse = {}) {
    return RenderImage(scene, vpls.vpls, vpls.clampDistance, settings, ms, diffuse);
}

}  // namespace dms::pbrt

// dms_pbrt/vpls.h: the light samples (VPLs) shared by every method (paper Sec. 3;
// algorithms.md 1.3). The same scene, options and seed give the same VPLs, bit for bit, for any
// number of threads.
//
// Direct VPLs:
//  - environment ("envvpls" per infinite light): directional VPLs, intensity (irradiance at
//    normal incidence) Le(w_k) * 4 pi / N for stratified uniform directions (the paper's choice:
//    a Cranley-Patterson-rotated Hammersley set on the sphere), or Le / (pdf N) when importance
//    sampled by the map's luminance ("envsampling" "importance").
//  - distant light: one directional VPL, intensity E.  point: one Omni VPL, intensity I.
//    spot: one VplType::Spot VPL (axis and pbrt-v4 falloff cosines).
//  - area lights ("areavpls" in total, split over the area lights in proportion to their power,
//    at least one each): oriented VPLs at stratified uniform points (rotated Hammersley mapped
//    through the triangle-area CDF), intensity Le * Area / N along the emitting normal; a
//    two-sided light gets N/2 points with two opposite VPLs each.
// Indirect VPLs ("indirectvpls", the target count): instant radiosity as pbrt-v2's IGI. Photon
// paths start at a light chosen by power (pbrt-v4's Phi; distant/infinite through the scene's
// bounding disk) with flux weight alpha = Le cos / (pdf_pos pdf_dir p_light); at every diffuse
// hit an Oriented VPL with intensity alpha * rho / pi / N_paths is stored on the side the photon
// arrived from; the path continues by cosine sampling (alpha *= rho) with Russian roulette
// (continue with probability min(1, luminance(rho))) up to "vpldepth" bounces. Translucent
// surfaces store none and end the path (their diffuse response is the dipole). Paths are traced
// in a fixed order until the target is reached; N_paths counts every path traced.
// Clamp: "vplclamp" is the distance clamp of the 1/d^2 singularity relative to the scene's
// bounding radius (VplSet::clampDistance is the absolute value handed to libdms).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <dms/light_samples.h>
#include <dms_pbrt/paramdict.h>

namespace dms::pbrt {

class HostScene;

struct VplOptions {
    int envVpls = 1024;        ///< "envvpls": directional VPLs per infinite light (>= 0)
    bool envImportance = false;  ///< "envsampling": "uniform" (false, default) or "importance"
    int areaVpls = 256;        ///< "areavpls": oriented VPLs over all area lights (>= 0)
    int indirectVpls = 1024;   ///< "indirectvpls": target number of indirect VPLs (>= 0)
    int maxDepth = 5;          ///< "vpldepth": diffuse bounces of a photon path (>= 1)
    float vplClamp = 0.01f;    ///< "vplclamp": distance clamp / scene radius, in [0, 1]
    uint64_t seed = 0;         ///< all randomness (dms_render --seed)
    bool IsValid(std::string *why) const;
};

/// Reads envvpls, envsampling, areavpls, indirectvpls, vpldepth, vplclamp from the integrator's
/// parameters (defaults above; marks them used). Throws SceneError for invalid values.
VplOptions VplOptionsFromParameters(const ParameterDictionary &integrator);

struct VplSet {
    std::vector<Vpl> vpls;  ///< order: environment, distant, point, spot, area, indirect
    float clampDistance = 0;  ///< absolute distance clamp, scene units (vplClamp * radius)
    struct Counts {
        int64_t environment = 0, distant = 0, point = 0, spot = 0, area = 0, indirect = 0;
        int64_t photonPaths = 0;  ///< paths traced for the indirect VPLs (N_paths)
    } counts;
};

/// Generates the VPLs of a scene. Throws std::invalid_argument for invalid options.
VplSet GenerateVpls(const HostScene &scene, const VplOptions &options);

/// Total emitted power of a VPL, W: Omni 4 pi I, Oriented pi I (cosine lobe), Spot pbrt-v4's
/// cone power; Directional VPLs return their irradiance (W/m^2) since they carry no area.
RGB VplPower(const Vpl &v);

}  // namespace dms::pbrt

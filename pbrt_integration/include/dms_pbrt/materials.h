// dms_pbrt/materials.h: the materials the host renders, created from Material /
// MakeNamedMaterial entities with pbrt-v4's parameter names and defaults.
//
//   "diffuse"     reflectance (0.5): Lambertian, shaded from the VPLs.
//   "subsurface"  a smooth dielectric boundary over a diffusion medium (libdms's multiple
//                 scattering + one Fresnel-weighted mirror bounce). The medium, in pbrt-v4's
//                 order of precedence:
//                   string name            a measured medium (dms::FindMeasuredMedium), mm^-1
//                   rgb reflectance + float mfp (1)   diffuse albedo and transport mean free
//                                          path (1/sigma_t', scene units), inverted for the
//                                          chosen profile model (dms::CoefficientsFromDiffuse)
//                   rgb sigma_a, sigma_s + float g (0)  coefficients (pbrt-v4 defaults
//                                          sigma_a = (.0011, .0024, .014), sigma_s = (2.55,
//                                          3.21, 3.77), mm^-1)
//                 float scale (1) multiplies the coefficients of "name" and sigma_a/sigma_s
//                 (1/scene-unit = value * scale; not the reflectance/mfp form, whose mfp is
//                 already in scene units, as pbrt-v4); float eta (1.33) (also for "name", as
//                 pbrt-v4); float roughness/uroughness/vroughness must be 0 (smooth);
//                 string profile ("better-dipole") "dipole" or the path of a fitted profile file
//                 (`dms_fit` output; used as fitted: its own eta and length units).
//                 Single scattering (dms/single_scattering.h) uses sigma_a, sigma_s and g as
//                 given in the coefficient form; "name" and reflectance/mfp media give reduced
//                 coefficients only and use them with g = 0; fitted profiles get none (their
//                 camera samples count as single_scattering_skipped).
//   "interface"   invisible (the shape is left out of the ray-tracing scene).
// Anything else ("dielectric", "conductor", "coateddiffuse", ...) is refused with a SceneError
// naming the material. Shapes without a material get pbrt-v4's default, diffuse 0.5.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <dms/profile.h>
#include <dms/spectrum.h>
#include <dms_pbrt/scene_description.h>

namespace dms::pbrt {

enum class MaterialKind { Diffuse, Subsurface, Interface };

/// How a subsurface material's medium was specified (kept for the stats and messages).
struct SubsurfaceParameters {
    std::string mediumName;           ///< "name", or empty
    bool fromReflectance = false;     ///< the reflectance/mfp form was used
    RGB sigma_a, sigma_s_prime;       ///< resolved, 1/scene-unit (empty for fitted files)
    float eta = 1.33f;
    float scale = 1;
    ProfileModel model = ProfileModel::BetterDipole;
    std::string profileFile;          ///< fitted profile path, or empty
};

struct Material {
    MaterialKind kind = MaterialKind::Diffuse;
    RGB reflectance{0.5f};  ///< Diffuse only
    int medium = -1;        ///< Subsurface: index into MaterialSet::media
    std::string type;       ///< "diffuse", "subsurface", "interface"
    FileLoc loc;
};

/// All materials of a scene, plus the diffusion profiles of the subsurface ones.
struct MaterialSet {
    std::vector<Material> materials;          ///< indexed like SceneDescription::materials, then
                                              ///< the named materials, then the default
    std::map<std::string, int> named;         ///< NamedMaterial name -> index into materials
    int defaultMaterial = -1;                 ///< diffuse 0.5 (pbrt-v4's default)
    std::vector<DiffusionProfile> media;      ///< TranslucentObject::medium indexes this
    std::vector<SubsurfaceParameters> mediumParameters;  ///< parallel to media

    /// The material index of a shape (its Material, its NamedMaterial, or the default).
    /// Throws SceneError at the shape for an unknown named material.
    int Resolve(const ShapeSceneEntity &shape) const;
};

/// Creates one material from an entity whose `name` is the material type (for named materials
/// pass the type from its "type" parameter). Subsurface media are appended to set->media.
/// Relative profile paths are resolved against baseDirectory. Throws SceneError (parameter or
/// entity location) for unsupported types or invalid parameters. ReportUnused is the caller's.
Material CreateMaterial(const std::string &type, const SceneEntity &entity,
                        const std::string &baseDirectory, MaterialSet *set);

/// Creates every material of the scene (Material and MakeNamedMaterial entities) and the
/// default, calling ReportUnused(permissive, ...) on each; warnings (permissive) are appended.
MaterialSet CreateMaterials(const SceneDescription &scene, bool permissive,
                            std::vector<std::string> *warnings);

/// A fitted profile whose lengths are in the file's unit, expressed in scene units for a
/// material "scale" (scene units per file unit^-1, as for measured coefficients): length
/// scales divide by `scale` (Gaussian variances by scale^2); weights (energies) are unchanged.
FittedProfileParams ScaleFittedLengths(FittedProfileParams p, double scale);

}  // namespace dms::pbrt

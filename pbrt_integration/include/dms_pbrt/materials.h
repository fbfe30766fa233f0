// dms_pbrt/materials.h: the materials the host renders, created from Material /
// MakeNamedMaterial entities with pbrt-v4's parameter names and defaults.
//
//   "diffuse"     reflectance (0.5; "rgb", "spectrum", "blackbody" or "texture", see textures.h):
//                 Lambertian, shaded from the VPLs. A textured reflectance is evaluated at each
//                 shading point (Material::Reflectance) and clamped to [0, 1], as pbrt-v4.
//   "subsurface"  a smooth dielectric boundary over a diffusion medium (libdms's multiple
//                 scattering + one Fresnel-weighted mirror bounce). The medium, in pbrt-v4's
//                 order of precedence:
//                   string name            a measured medium (dms::FindMeasuredMedium), mm^-1
//                                          ("g" is ignored with a note, as pbrt-v4 warns)
//                   rgb sigma_a, sigma_s + float g (0)  coefficients (pbrt-v4 defaults
//                                          sigma_a = (.0011, .0024, .014), sigma_s = (2.55,
//                                          3.21, 3.77), mm^-1); sigma_s' = sigma_s (1 - g)
//                   reflectance + mfp (1)  pbrt-v4's inversion (beam_diffusion.h) per channel
//                                          with g and eta: mfp = 1/sigma_t in scene units
//                                          ("float" or "rgb"/"spectrum"). A textured
//                                          reflectance gives a spatially varying medium
//                                          (MediumFromAlbedo at each camera sample,
//                                          HostScene::CameraMedium); the object's own medium is
//                                          the mean albedo's over uv [0,1]^2. A textured mfp
//                                          (and a textured reflectance with a fitted profile) is
//                                          replaced by its mean, with a note.
//                 float scale (1) multiplies sigma_a/sigma_s and the named coefficients and, as
//                 in pbrt-v4, the mfp; float eta (1.33) (also for "name", as pbrt-v4);
//                 roughness/uroughness/vroughness/remaproughness are accepted and NOT used (the
//                 boundary stays smooth; a note names them when a roughness is non-zero);
//                 string profile ("better-dipole") "dipole" or the path of a fitted profile file
//                 (`dms_fit` output; used as fitted: its own eta and length units).
//                 Single scattering (dms/methods/single_scattering.h) uses sigma_a, sigma_s and g as
//                 given in the coefficient form (reflectance/mfp: as inverted, with g); "name"
//                 media are reduced coefficients and use them with g = 0; fitted profiles get
//                 none (their camera samples count as single_scattering_skipped).
//   "interface"   invisible (the shape is left out of the ray-tracing scene).
// Anything else ("dielectric", "conductor", "coateddiffuse", ...) is refused with a SceneError
// naming the material. Shapes without a material get pbrt-v4's default, diffuse 0.5.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <dms/diffusion/profile.h>
#include <dms/spectrum.h>
#include <dms_pbrt/scene_description.h>
#include <dms_pbrt/textures.h>

namespace dms::pbrt {

enum class MaterialKind { Diffuse, Subsurface, Interface };

/// How a subsurface material's medium was specified (kept for the stats and messages).
struct SubsurfaceParameters {
    std::string mediumName;           ///< "name", or empty
    bool fromReflectance = false;     ///< the reflectance/mfp form was used
    bool texturedReflectance = false; ///< ... with a texture (the medium varies over the surface)
    RGB reflectance{0.f}, mfp{0.f};   ///< reflectance/mfp form: the values inverted (scaled mfp)
    float g = 0;
    RGB sigma_a, sigma_s_prime;       ///< resolved, 1/scene-unit (empty for fitted files)
    float eta = 1.33f;
    float scale = 1;
    ProfileModel model = ProfileModel::BetterDipole;
    std::string profileFile;          ///< fitted profile path, or empty
};

struct Material {
    MaterialKind kind = MaterialKind::Diffuse;
    /// Diffuse: the constant reflectance, or the mean over uv of reflectanceTexture.
    /// Subsurface: the mean reflectance of a textured reflectance/mfp medium, else 0.
    RGB reflectance{0.5f};
    /// Diffuse and subsurface "texture reflectance": the texture, else null.
    TexturePtr reflectanceTexture;
    int medium = -1;        ///< Subsurface: index into MaterialSet::media
    std::string type;       ///< "diffuse", "subsurface", "interface"
    FileLoc loc;

    /// Diffuse reflectance at a surface point: the texture evaluated and clamped to [0, 1], or
    /// the constant. (Subsurface: the albedo map at the point, for a spatially varying medium.)
    RGB Reflectance(const TextureEvalContext &ctx) const {
        if (!reflectanceTexture) return reflectance;
        RGB r = reflectanceTexture->Evaluate(ctx);
        for (int k = 0; k < 3; ++k) r[k] = r[k] < 0 ? 0.f : (r[k] > 1 ? 1.f : r[k]);
        return r;
    }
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
/// Relative profile paths are resolved against baseDirectory; "texture" parameters are looked
/// up in `textures`. Notes (parameters accepted but not used, approximations) are appended to
/// `notes`. Throws SceneError (parameter or entity location) for unsupported types or invalid
/// parameters. ReportUnused is the caller's.
Material CreateMaterial(const std::string &type, const SceneEntity &entity,
                        const std::string &baseDirectory, MaterialSet *set,
                        const TextureSet &textures = {}, std::vector<std::string> *notes = nullptr,
                        const std::string &context = "");

/// Creates every material of the scene (Material and MakeNamedMaterial entities) and the
/// default, calling ReportUnused(permissive, ...) on each; warnings (permissive) and notes are
/// appended to `warnings`.
MaterialSet CreateMaterials(const SceneDescription &scene, bool permissive,
                            std::vector<std::string> *warnings, const TextureSet &textures = {});

/// Spatially varying media of a textured subsurface "reflectance" (pbrt-v4-scenes' head): the
/// medium at a point is pbrt-v4's inversion (beam_diffusion.h) of the albedo there, per channel,
/// with the material's mfp, g and eta. Albedos are quantised per channel on a grid of 1/64
/// octave (a relative step of 1.09%, so at most 0.55% from the texture's value; below 2^-11
/// the albedo counts as 0), so that one table of media per object serves every point and the
/// methods' bounds range over few media. The reflectance of a diffusion medium is close to
/// proportional to its albedo, so the quantisation changes the radiance by ~0.5% at most, below
/// the 8-bit precision of an sRGB albedo map.
struct QuantizedAlbedo {
    uint32_t key = 0;  ///< 10 bits per channel: 0 (albedo 0) or 641 + round(64 log2 albedo)
    RGB albedo;        ///< the grid value the key stands for
};
QuantizedAlbedo QuantizeAlbedo(RGB albedo);

/// True if `sp` is a textured-reflectance medium that MediumFromAlbedo can vary (the
/// reflectance/mfp form with a dipole profile; fitted profile files do not vary).
bool HasSpatiallyVaryingMedium(const SubsurfaceParameters &sp);
/// The medium of a reflectance/mfp subsurface material for `albedo` (clamped to [0, 1]): the
/// inversion exactly as for a constant reflectance (same mfp, g, eta, scale and profile model),
/// with its single-scattering coefficients. Throws std::invalid_argument like
/// DiffusionProfile::Create.
DiffusionProfile MediumFromAlbedo(const SubsurfaceParameters &sp, RGB albedo);

/// A fitted profile whose lengths are in the file's unit, expressed in scene units for a
/// material "scale" (scene units per file unit^-1, as for measured coefficients): length
/// scales divide by `scale` (Gaussian variances by scale^2); weights (energies) are unchanged.
FittedProfileParams ScaleFittedLengths(FittedProfileParams p, double scale);

}  // namespace dms::pbrt

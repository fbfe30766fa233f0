// dms_pbrt/textures.h: pbrt-v4's textures for material parameters (`Texture` directives and
// "texture name" parameters), evaluated at a surface point with uv.
//
// Supported classes (pbrt-v4 names, parameters and defaults; "float" and "spectrum" textures
// live in separate namespaces as in pbrt-v4):
//   "constant"      value (1)
//   "checkerboard"  tex1 (1), tex2 (0), dimension (2; 3 is refused), uv mapping
//   "scale"         tex (1), scale (1, a float texture): tex * scale
//   "mix"           tex1 (0), tex2 (1), amount (0.5, a float texture): (1-amount) tex1 + amount tex2
//   "imagemap"      filename (PNG, EXR, HDR, PFM, relative to the scene's directory),
//                   filter ("bilinear"; "point"; "trilinear" and "ewa" are evaluated as
//                   "bilinear" on the full-resolution image because the host traces no ray
//                   differentials: a note says so), wrap ("repeat", "black", "clamp"),
//                   encoding (PNG: "sRGB" default, "linear", "gamma g"; float images are
//                   linear), scale (1), invert (false: v -> max(0, 1 - v) after scale),
//                   maxanisotropy (8; accepted, not used: a note), uv mapping.
// uv mapping parameters (every 2D texture): mapping ("uv"; "spherical", "cylindrical" and
// "planar" are refused), uscale (1), vscale (1), udelta (0), vdelta (0):
// (s, t) = (uscale u + udelta, vscale v + vdelta). Image textures look up (s, 1 - t), as pbrt-v4.
// Checkerboard: point-sampled (the host has no ray differentials to box-filter it with):
// tex1 where floor(s) + floor(t) is even, tex2 where it is odd.
// Parameters of a texture may themselves be textures ("texture tex1" "other"); a texture must be
// defined before it is used. Unknown classes, unknown parameters (errors; warnings with
// --permissive), undefined texture names and bad values are SceneErrors at their file:line:col.
//
// Evaluation is thread-safe (textures are immutable after creation). The values are RGB in
// linear sRGB; float textures return the same value in the three channels.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <dms/geometry.h>
#include <dms/spectrum.h>
#include <dms_pbrt/scene_description.h>

namespace dms::pbrt {

/// Where a texture is evaluated: the world-space point, its shading normal and the surface's
/// (u, v) (the mesh's per-vertex uv interpolated, or pbrt-v4's default triangle
/// parameterisation (0,0), (1,0), (1,1) when the mesh has none).
struct TextureEvalContext {
    Vec3f p;
    Vec3f n;
    std::array<float, 2> uv{0, 0};
};

class Texture {
  public:
    virtual ~Texture() = default;
    /// The value at `ctx` (RGB; float textures: three equal channels).
    virtual RGB Evaluate(const TextureEvalContext &ctx) const = 0;
    /// A short description for messages, e.g. `checkerboard "checks"`.
    virtual std::string Describe() const = 0;
};
using TexturePtr = std::shared_ptr<const Texture>;

/// A colour or float material parameter: a constant or a texture.
struct TexturedValue {
    RGB value{0.f};      ///< the constant (when texture is null)
    TexturePtr texture;  ///< or the texture
    bool IsTextured() const { return texture != nullptr; }
    RGB Evaluate(const TextureEvalContext &ctx) const {
        return texture ? texture->Evaluate(ctx) : value;
    }
};

/// Mean of a value over uv in [0, 1]^2 (at p = 0, n = +z), on a 256 x 256 grid of cell centres;
/// exact for constants. Used where a spatially varying value must be summarised by one.
RGB MeanOverUv(const TexturedValue &v);

/// The named textures of a scene.
struct TextureSet {
    std::map<std::string, TexturePtr> floatTextures, spectrumTextures;
};

/// Creates every Texture directive of the scene in order. Image paths are relative to
/// `scene.baseDirectory`. Unknown parameters are errors (warnings appended to `diagnostics` when
/// permissive); parameters that pbrt-v4 knows but that are not used are reported in one note
/// per texture (appended to `diagnostics`). Throws SceneError.
TextureSet CreateTextures(const SceneDescription &scene, bool permissive,
                          std::vector<std::string> *diagnostics);

/// A material's colour parameter `name`: "rgb", "spectrum", "blackbody" (converted as `type`)
/// or "texture" (a spectrum texture of `textures`); `def` when absent. Throws SceneError at the
/// parameter for an undefined texture or a wrong type.
TexturedValue GetSpectrumTextureParam(const ParameterDictionary &pd, const std::string &name,
                                      RGB def, SpectrumType type, const TextureSet &textures);
/// A float parameter `name`: "float" or "texture" (a float texture); `def` when absent.
TexturedValue GetFloatTextureParam(const ParameterDictionary &pd, const std::string &name,
                                   float def, const TextureSet &textures);

}  // namespace dms::pbrt

// dms_pbrt/envmap.h: environment maps (radiance at infinity by direction) and their importance
// sampling, for LightSource "infinite" "filename".
//
// Everything here is in *light space*: the caller applies the light's transform (world-from-
// light) to directions. Directions point away from the scene towards the environment (the
// direction a ray travels to hit it). Radiance is linear RGB in the image's units (W/m^2/sr).
//
// Two parameterisations of the unit sphere by (u, v) in [0,1]^2, u to the right and v down the
// image (pixel (x, y) covers [x, x+1) / width by [y, y+1) / height):
// - EqualAreaOctahedral (pbrt-v4's ImageInfiniteLight; Clarberg, "Fast equal-area mapping of the
//   (hemi)sphere using SIMD", JGT 2008): square images. The square's centre is +z, its four
//   corners are -z, +x is towards u = 1 and +y towards v = 1 (at v = 0.5, u = 0.5). Equal-area:
//   d(omega) = 4 pi du dv. Bilinear lookups wrap across the square's edges by its folding.
// - Equirectangular (pbrt-v3's InfiniteAreaLight latitude-longitude map): 2:1 images.
//   theta = v pi is the angle from +z (top row = +z, bottom row = -z), phi = u 2 pi with
//   phi = atan2(y, x) in [0, 2 pi): d = (sin theta cos phi, sin theta sin phi, cos theta).
//   d(omega) = 2 pi^2 sin(theta) du dv. Bilinear lookups wrap in u and clamp in v.
#pragma once

#include <dms/geometry.h>
#include <dms/spectrum.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/sampling.h>

#include <array>
#include <cstdint>
#include <string>

namespace dms::pbrt {

/// pbrt-v4's equal-area octahedral map, [0,1]^2 -> unit sphere (see the file comment).
Vec3f EqualAreaSquareToSphere(float u, float v);
/// Its inverse: unit vector d (need not be exactly normalised) -> [0,1]^2.
std::array<float, 2> EqualAreaSphereToSquare(Vec3f d);
/// Folds a point outside [0,1]^2 (by less than one square) back to the point of the square that
/// EqualAreaSquareToSphere continues to across the edge (for bilinear lookups, as pbrt-v4).
std::array<float, 2> WrapEqualAreaSquare(std::array<float, 2> p);

/// Latitude-longitude map (see the file comment): (u, v) in [0,1]^2 -> unit vector.
Vec3f EquirectToDirection(float u, float v);
/// Its inverse: u = phi / (2 pi) with phi = atan2(y, x) in [0, 2 pi), v = theta / pi.
std::array<float, 2> DirectionToEquirect(Vec3f d);

enum class EnvMapping { EqualAreaOctahedral, Equirectangular };
/// "equal-area octahedral" / "equirectangular".
const char *ToString(EnvMapping m);

/// An immutable environment map: all methods are const and safe to call from many threads.
class EnvironmentMap {
  public:
    /// Takes the image (linear RGB radiance). Throws ImageError(name, ...) if it is empty, if
    /// `mapping` is EqualAreaOctahedral and the image is not square, or if any pixel is NaN or
    /// infinite. Negative channels are clamped to 0 (counted in ClampedNegative()).
    /// `name` (e.g. the file name) only labels errors.
    EnvironmentMap(Image img, EnvMapping mapping, const std::string &name = "environment map");
    /// As above with DetectMapping(img, name).
    explicit EnvironmentMap(Image img, const std::string &name = "environment map");

    /// Square -> EqualAreaOctahedral, width == 2 height -> Equirectangular; otherwise throws
    /// ImageError(name, "WxH environment map must be square (equal-area) or 2:1
    /// (equirectangular)").
    static EnvMapping DetectMapping(const Image &img, const std::string &name = "environment map");

    /// Radiance arriving from direction wLight (light space; normalised inside; the zero vector
    /// gives black). Bilinear between pixel centres with the mapping's wrapping.
    RGB Lookup(Vec3f wLight) const;

    /// Importance sampling: density proportional to the luminance of Lookup averaged over each
    /// pixel (exactly, for the bilinear reconstruction), times the mapping's Jacobian (sin theta
    /// for equirectangular), so every direction with Lookup > 0 has pdf > 0. An all-black map is
    /// sampled uniformly in (u, v). Returns a unit direction and *pdf per steradian (> 0, except
    /// 0 exactly at an equirectangular pole, where the direction must then be discarded).
    Vec3f Sample(float u0, float u1, float *pdf) const;
    /// The solid-angle density of Sample at wLight (normalised inside).
    float Pdf(Vec3f wLight) const;

    /// (1 / 4 pi) * integral of Lookup over the sphere: the mean radiance (exact for the bilinear
    /// reconstruction, with the equirectangular rows' exact solid angles).
    RGB AverageRadiance() const { return average_; }
    /// Integral of Lookup over the sphere, 4 pi * AverageRadiance() (W/m^2). The power of the
    /// infinite light around a scene of bounding radius r is (as pbrt-v4's
    /// ImageInfiniteLight::Phi) pi r^2 * IntegralOverSphere() (times the light's scale).
    RGB IntegralOverSphere() const { return average_ * 12.5663706143591730f; }

    EnvMapping Mapping() const { return mapping_; }
    const Image &GetImage() const { return image_; }
    int Width() const { return image_.width; }
    int Height() const { return image_.height; }
    int64_t ClampedNegative() const { return clampedNegative_; }
    /// The mapping's (u, v) of a direction, and back.
    std::array<float, 2> DirectionToUV(Vec3f wLight) const;
    Vec3f UVToDirection(float u, float v) const;

  private:
    void Init(const std::string &name);  ///< validation, clamping, distribution, average
    RGB Texel(int x, int y) const;      ///< with the mapping's wrapping of out-of-range indices
    RGB CellAverage(int x, int y) const;  ///< mean of the bilinear reconstruction over pixel (x,y)
    /// dOmega / (du dv) at v (4 pi, or 2 pi^2 sin(pi v)).
    float Jacobian(float v) const;

    Image image_;
    EnvMapping mapping_;
    PiecewiseConstant2D distribution_;
    RGB average_;
    int64_t clampedNegative_ = 0;
};

}  // namespace dms::pbrt

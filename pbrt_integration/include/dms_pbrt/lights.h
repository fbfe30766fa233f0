// dms_pbrt/lights.h: the scene's emitters with pbrt-v4's meanings and defaults.
//
//   LightSource "point"    I (1), scale (1), from (0 0 0)             radiant intensity W/sr
//   LightSource "spot"     I, scale, from (0 0 0), to (0 0 1), coneangle (30), conedelta (5)
//                          falloff: smoothstep(cos theta; cos(coneangle), cos(coneangle-conedelta))
//   LightSource "distant"  L (1), scale, from (0 0 0), to (0 0 1)    irradiance at normal incidence
//                          W/m^2, light arriving from direction from - to
//   LightSource "infinite" L (constant radiance), or filename (an image: square = pbrt-v4's
//                          equal-area octahedral map, 2:1 = equirectangular), scale
//   AreaLightSource "diffuse"  L (1), scale, twosided (false): radiance leaving the side the
//                          shape's normal points to (both sides if twosided)
// Refused with a SceneError naming the parameter: "power" (pbrt-v4's photometric normalisation;
// give L/I and scale instead), "illuminance" (distant/infinite), "portal" (infinite), "filename"
// (area lights), L and filename together (infinite).
// All quantities are linear RGB, world space. Colours given as spectra are converted by the
// parser's GetOneRGB(..., SpectrumType::Illuminant) (normalised to luminance 1, as pbrt-v4).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <dms/geometry.h>
#include <dms/spectrum.h>
#include <dms_pbrt/envmap.h>
#include <dms_pbrt/scene_description.h>
#include <dms_pbrt/transform.h>

namespace dms::pbrt {

struct PointLight {
    Vec3f p;
    RGB I;  ///< radiant intensity, W/sr (scale applied)
    RGB Power() const;  ///< 4 pi I
};

struct SpotLight {
    Vec3f p;
    Vec3f axis;  ///< unit world direction of the cone's axis (from -> to)
    RGB I;       ///< radiant intensity on the axis, W/sr (scale applied)
    float cosFalloffStart = 1, cosFalloffEnd = 1;  ///< cos(coneangle - conedelta), cos(coneangle)
    /// Radiant intensity towards unit world direction w (leaving the light).
    RGB Intensity(Vec3f w) const;
    /// pbrt-v4's closed form: I 2 pi ((1 - cosStart) + (cosStart - cosEnd) / 2).
    RGB Power() const;
};

struct DistantLight {
    Vec3f w;  ///< unit world direction *towards* the light
    RGB E;    ///< irradiance on a surface facing the light, W/m^2 (scale applied)
    /// Power through the scene's bounding disk: pi r^2 E.
    RGB Power(float sceneRadius) const;
};

/// An environment: constant radiance, or an image map (shared, immutable).
class InfiniteLight {
  public:
    /// Constant radiance L (scale applied).
    explicit InfiniteLight(RGB L);
    /// Image map times `scale`; renderFromLight orients it (pbrt-v4: the CTM at LightSource).
    InfiniteLight(std::shared_ptr<const EnvironmentMap> map, RGB scale, const Transform &renderFromLight);

    /// Radiance arriving from unit world direction w (the direction an escaping ray travels).
    RGB Le(Vec3f w) const;
    /// Importance-samples a world direction by the map's luminance (uniform sphere for a constant
    /// environment); *pdf per steradian (may be 0 at an equirectangular pole: discard).
    Vec3f Sample(float u0, float u1, float *pdf) const;
    float Pdf(Vec3f w) const;
    /// Integral of Le over the sphere (W/m^2): 4 pi times the mean radiance.
    RGB IntegralOverSphere() const;
    /// Power through the scene's bounding disk, pbrt-v4's pi r^2 * IntegralOverSphere().
    RGB Power(float sceneRadius) const;
    bool IsConstant() const { return !map_; }
    const EnvironmentMap *Map() const { return map_.get(); }

  private:
    RGB L_;  ///< constant radiance, or the scale of the map
    std::shared_ptr<const EnvironmentMap> map_;
    Transform lightFromRender_, renderFromLight_;
};

/// One world-space triangle of an area light; `n` is the unit emitting normal (pbrt-v4's
/// interaction normal: geometric, ReverseOrientation applied, turned towards the shading normals
/// when the mesh has them).
struct EmitterTriangle {
    Vec3f p0, p1, p2;
    Vec3f n;
    float area = 0;
};

/// World-space emitting triangles of a shape (object-space mesh, its transform and orientation).
/// Degenerate (zero-area) triangles are dropped.
std::vector<EmitterTriangle> MakeEmitterTriangles(const TriangleMesh &mesh,
                                                  const Transform &renderFromObject,
                                                  bool reverseOrientation);

struct DiffuseAreaLight {
    RGB L;                 ///< emitted radiance, W/m^2/sr (scale applied)
    bool twoSided = false;
    std::vector<EmitterTriangle> triangles;
    float area = 0;        ///< total area of the triangles
    std::vector<float> triangleCdf;  ///< cumulative area fractions (size = triangles + 1)

    /// Builds area and cdf; throws std::invalid_argument if the total area is not > 0.
    DiffuseAreaLight(RGB L, bool twoSided, std::vector<EmitterTriangle> triangles);
    /// Radiance leaving a point with emitting normal n towards unit direction w.
    RGB Le(Vec3f n, Vec3f w) const {
        return (twoSided || Dot(n, w) > 0) ? L : RGB();
    }
    /// Radiant power: pi L area (one side), doubled if twoSided.
    RGB Power() const;
    /// Picks a triangle with probability proportional to its area (u in [0,1)).
    int SampleTriangle(float u) const;
};

/// Every emitter of a scene.
struct LightSet {
    std::vector<PointLight> points;
    std::vector<SpotLight> spots;
    std::vector<DistantLight> distant;
    std::vector<InfiniteLight> infinite;
    std::vector<DiffuseAreaLight> areas;  ///< indexed by SurfaceHit::areaLight

    /// Radiance an escaping ray travelling along unit w sees (sum of the infinite lights).
    RGB EscapedRadiance(Vec3f w) const;
    /// Sum of every light's Power (sceneRadius for the distant and infinite ones).
    RGB TotalPower(float sceneRadius) const;
    size_t Count() const {
        return points.size() + spots.size() + distant.size() + infinite.size() + areas.size();
    }
};

/// Creates a point/spot/distant/infinite light from a LightSource entity and adds it to *lights.
/// Image file names are resolved against `baseDirectory` (if relative). Throws SceneError (at
/// the parameter or entity) for unknown types, refused parameters and invalid values, and for
/// unreadable images (the image error's message). ReportUnused is the caller's.
void AddLight(const TransformedSceneEntity &entity, const std::string &baseDirectory,
              LightSet *lights);

/// Creates an area light "diffuse" from an AreaLightSource entity for the given triangles.
/// Throws SceneError for another type, refused parameters or a shape without area.
DiffuseAreaLight CreateAreaLight(const TransformedSceneEntity &entity,
                                 std::vector<EmitterTriangle> triangles);

}  // namespace dms::pbrt

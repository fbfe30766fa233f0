// dms_pbrt/camera.h: pbrt-v4's Film "rgb" (resolution, crop window, file name) and Camera
// "perspective" (fov, screenwindow, frameaspectratio).
//
// Conventions (exactly pbrt-v4's, so that pbrt scenes render as in pbrt):
// - Camera space is left-handed: +z forward, +y up, +x to the right of the image. The CTM at the
//   Camera directive is cameraFromWorld; LookAt builds camera +x = Cross(up, look - eye).
//   Consequently a right-handed scene seen by a bare LookAt appears mirrored, which is why many
//   pbrt scenes start with `Scale -1 1 1` (it becomes part of cameraFromWorld).
// - Raster space: x to the right, y *down*, in pixels of the full resolution; pixel (x, y) covers
//   [x, x+1) x [y, y+1). Raster (0, 0) is the screen window's (xmin, ymax) corner.
// - `fov` (degrees) spans the shorter image axis: the screen window is [-a, a] x [-1, 1] for
//   aspect a = frameaspectratio (default xres/yres) >= 1, else [-1, 1] x [-1/a, 1/a].
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <dms/geometry.h>
#include <dms/scene_input.h>
#include <dms_pbrt/scene_description.h>
#include <dms_pbrt/transform.h>

namespace dms::pbrt {

/// Film "rgb" parameters (pbrt-v4 names and defaults).
struct FilmOptions {
    int xResolution = 1280;  ///< "xresolution", pixels
    int yResolution = 720;   ///< "yresolution", pixels
    /// "cropwindow" [x0 x1 y0 y1] in NDC of the full image, 0 <= x0 < x1 <= 1 (same for y).
    std::array<float, 4> cropWindow{0, 1, 0, 1};
    /// "pixelbounds" [x0 x1 y0 y1]: the rendered pixels [x0, x1) x [y0, y1) of the full raster,
    /// 0 <= x0 < x1 <= xresolution (same for y). When set it replaces the crop window (pbrt-v4).
    std::optional<std::array<int, 4>> pixelBounds;
    std::string filename = "pbrt.exr";  ///< "filename"
    /// pbrt-v4's imaging ratio, exposure time * ISO / 100: the film multiplies the radiance by
    /// it (pbrt-v4's PixelSensor with the default "cie1931" sensor). "iso" (100) and the
    /// exposure time (the Camera's shutterclose - shutteropen, 1; or our Film "exposuretime").
    float iso = 100;
    float exposureTime = 1;
    float ImagingRatio() const { return exposureTime * iso / 100; }
    /// Resolutions > 0 and <= 65536 per axis, the image fitting in the image module's memory
    /// limit (kMaxImageBytes; the message says how much it would need), a valid crop window
    /// that covers at least one pixel, pixel bounds (if set) inside the raster and not empty.
    bool IsValid(std::string *why) const;
};

/// The film: full resolution and the pixel bounds that are rendered (pbrt-v4:
/// [ceil(xres * x0), ceil(xres * x1)) x [ceil(yres * y0), ceil(yres * y1))).
struct Film {
    FilmOptions options;
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;  ///< rendered pixels [x0, x1) x [y0, y1), full raster

    /// Throws std::invalid_argument (with the reason) if !options.IsValid().
    explicit Film(const FilmOptions &options = {});
    /// Reads Film "rgb": xresolution, yresolution, cropwindow, pixelbounds (which wins over
    /// cropwindow when both are given, with a note, as in pbrt-v4), filename, iso (> 0) and
    /// "exposuretime" (> 0; ours: pbrt-v4 takes it from the camera shutter, passed here as
    /// `shutterExposure`) are used; pbrt-v4's "savefp16", "maxcomponentvalue", "diagonal",
    /// "whitebalance" and "sensor" are accepted and reported in one note as not used (the
    /// default sensor "cie1931" and whitebalance 0 mean no conversion, so they are not noted).
    /// Throws SceneError for another film type or invalid values; ReportUnused is the caller's.
    static Film Create(const SceneEntity &film, std::vector<std::string> *notes = nullptr,
                       float shutterExposure = 1);

    int Width() const { return x1 - x0; }   ///< of the output image (the crop)
    int Height() const { return y1 - y0; }
    int FullWidth() const { return options.xResolution; }
    int FullHeight() const { return options.yResolution; }
};

/// Camera "perspective" parameters (pbrt-v4 names and defaults; lens blur is not modelled).
struct PerspectiveOptions {
    float fov = 90;  ///< "fov", degrees, of the shorter image axis, in (0, 180)
    /// "frameaspectratio": 0 means xResolution / yResolution.
    float frameAspectRatio = 0;
    /// "screenwindow" [xmin xmax ymin ymax]; all zero means the default from the aspect ratio.
    std::array<float, 4> screenWindow{0, 0, 0, 0};
    /// fov in (0, 180) and finite, frameAspectRatio >= 0 finite, screen window either unset or
    /// with xmin < xmax, ymin < ymax, finite.
    bool IsValid(std::string *why) const;
};

class PerspectiveCamera {
  public:
    /// Throws std::invalid_argument if !options.IsValid() or cameraFromWorld is degenerate.
    PerspectiveCamera(const Transform &cameraFromWorld, const PerspectiveOptions &options,
                      const Film &film);
    /// Reads Camera "perspective" (fov, frameaspectratio, screenwindow; lensradius must be 0;
    /// focaldistance is accepted and noted as not used; shutteropen/shutterclose are read by
    /// ShutterExposure()). Throws SceneError naming the parameter for another camera type or
    /// invalid values. ReportUnused is the caller's.
    static PerspectiveCamera Create(const CameraSceneEntity &camera, const Film &film,
                                    std::vector<std::string> *notes = nullptr);
    /// pbrt-v4's exposure time: shutterclose (1) - shutteropen (0), swapped if reversed; must
    /// be > 0 (SceneError at the parameter).
    static float ShutterExposure(const CameraSceneEntity &camera);

    /// The eye ray through raster point (x, y) of the full-resolution image (pixel (i, j)'s
    /// centre is (i + 0.5, j + 0.5)): world-space origin, unit direction, t in [0, inf).
    ShadowRay GenerateRay(float x, float y) const;
    /// The inverse: raster position of world point p, false if p is not in front of the camera.
    bool WorldToRaster(Vec3f p, float *x, float *y) const;

    /// The view frustum of the rendered pixels (the crop window) as six inward planes in world
    /// space: four sides through the eye, the plane through the eye facing forward, and an
    /// always-passing far plane. A box lying completely outside is culled (dms::ViewFrustum).
    ViewFrustum Frustum() const;

    Vec3f Position() const { return eye_; }
    Vec3f Forward() const { return forward_; }  ///< unit world direction of camera +z
    const Film &GetFilm() const { return film_; }
    const PerspectiveOptions &Options() const { return options_; }

  private:
    /// Camera-space direction (not normalised, z = 1) through raster point (x, y).
    Vec3f CameraDirection(float x, float y) const;

    Transform cameraFromWorld_, worldFromCamera_;
    PerspectiveOptions options_;
    Film film_;
    std::array<float, 4> window_;  ///< effective screen window
    float tanHalf_ = 1;
    Vec3f eye_, forward_;
};

}  // namespace dms::pbrt

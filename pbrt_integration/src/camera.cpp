// Film "rgb" and Camera "perspective" with pbrt-v4's conventions (see camera.h).
#include <dms_pbrt/camera.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/image.h>

namespace dms::pbrt {

namespace {
bool Fail(std::string *why, const std::string &msg) {
    if (why) *why = msg;
    return false;
}
bool AllFinite(const std::array<float, 4> &a) {
    for (float v : a)
        if (!std::isfinite(v)) return false;
    return true;
}
}  // namespace

bool FilmOptions::IsValid(std::string *why) const {
    if (xResolution <= 0 || yResolution <= 0)
        return Fail(why, "film resolution must be positive (got " + std::to_string(xResolution) +
                             " x " + std::to_string(yResolution) + ")");
    if (xResolution > 65536 || yResolution > 65536)
        return Fail(why, "film resolution " + std::to_string(xResolution) + " x " +
                             std::to_string(yResolution) + " exceeds 65536 per axis");
    std::string imgWhy;
    if (!ImageDimensionsOk(xResolution, yResolution, &imgWhy)) return Fail(why, "film: " + imgWhy);
    const auto &c = cropWindow;
    if (!AllFinite(c) || c[0] < 0 || c[1] > 1 || c[2] < 0 || c[3] > 1 || !(c[0] < c[1]) ||
        !(c[2] < c[3]))
        return Fail(why, "cropwindow must satisfy 0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1");
    int px0 = int(std::ceil(xResolution * c[0])), px1 = int(std::ceil(xResolution * c[1]));
    int py0 = int(std::ceil(yResolution * c[2])), py1 = int(std::ceil(yResolution * c[3]));
    if (px1 <= px0 || py1 <= py0) return Fail(why, "cropwindow covers no pixel");
    if (pixelBounds) {
        const auto &b = *pixelBounds;
        if (b[0] < 0 || b[1] > xResolution || b[2] < 0 || b[3] > yResolution || !(b[0] < b[1]) ||
            !(b[2] < b[3]))
            return Fail(why, "pixelbounds [" + std::to_string(b[0]) + " " + std::to_string(b[1]) +
                                 " " + std::to_string(b[2]) + " " + std::to_string(b[3]) +
                                 "] must satisfy 0 <= x0 < x1 <= " + std::to_string(xResolution) +
                                 " and 0 <= y0 < y1 <= " + std::to_string(yResolution));
    }
    if (filename.empty()) return Fail(why, "film filename is empty");
    return true;
}

Film::Film(const FilmOptions &o) : options(o) {
    std::string why;
    if (!o.IsValid(&why)) throw std::invalid_argument(why);
    if (o.pixelBounds) {
        x0 = (*o.pixelBounds)[0], x1 = (*o.pixelBounds)[1];
        y0 = (*o.pixelBounds)[2], y1 = (*o.pixelBounds)[3];
        return;
    }
    x0 = int(std::ceil(o.xResolution * o.cropWindow[0]));
    x1 = int(std::ceil(o.xResolution * o.cropWindow[1]));
    y0 = int(std::ceil(o.yResolution * o.cropWindow[2]));
    y1 = int(std::ceil(o.yResolution * o.cropWindow[3]));
}

Film Film::Create(const SceneEntity &film, std::vector<std::string> *notes, float shutterExposure) {
    if (film.name != "rgb")
        throw SceneError(film.loc, "film type \"" + film.name + "\" is not supported (only \"rgb\")");
    const ParameterDictionary &pd = film.parameters;
    FilmOptions o;
    o.xResolution = pd.GetOneInt("xresolution", o.xResolution);
    o.yResolution = pd.GetOneInt("yresolution", o.yResolution);
    std::vector<float> crop = pd.GetFloatArray("cropwindow");
    if (!crop.empty()) {
        if (crop.size() != 4)
            throw SceneError(pd.Loc("cropwindow"), "\"cropwindow\" needs 4 values [x0 x1 y0 y1]");
        o.cropWindow = {crop[0], crop[1], crop[2], crop[3]};
    }
    std::vector<int> bounds = pd.GetIntArray("pixelbounds");
    if (!bounds.empty()) {
        if (bounds.size() != 4)
            throw SceneError(pd.Loc("pixelbounds"), "\"pixelbounds\" needs 4 values [x0 x1 y0 y1]");
        o.pixelBounds = std::array<int, 4>{bounds[0], bounds[1], bounds[2], bounds[3]};
        if (notes && !crop.empty())
            notes->push_back(pd.Loc("pixelbounds").ToString() +
                             ": note: both \"pixelbounds\" and \"cropwindow\" are given; "
                             "\"pixelbounds\" is used (as in pbrt-v4)");
    }
    o.filename = pd.GetOneString("filename", o.filename);
    o.iso = pd.GetOneFloat("iso", 100.f);
    if (!(std::isfinite(o.iso) && o.iso > 0)) throw SceneError(pd.Loc("iso"), "\"iso\" must be positive and finite");
    o.exposureTime = pd.GetOneFloat("exposuretime", shutterExposure);
    if (!(std::isfinite(o.exposureTime) && o.exposureTime > 0))
        throw SceneError(pd.Loc("exposuretime"), "\"exposuretime\" must be positive and finite");
    // Accepted, not used (type-checked first). The default sensor and white balance convert
    // nothing, so they are not noted.
    std::vector<std::string> notUsed = {"savefp16", "maxcomponentvalue", "diagonal"};
    pd.GetOneBool("savefp16", true);
    pd.GetOneFloat("maxcomponentvalue", 0.f);
    pd.GetOneFloat("diagonal", 35.f);
    if (pd.GetOneString("sensor", "cie1931") != "cie1931") notUsed.push_back("sensor");
    if (pd.GetOneFloat("whitebalance", 0.f) != 0) notUsed.push_back("whitebalance");
    std::string note = pd.NoteNotUsed(notUsed, "Film \"" + film.name + "\"");
    if (notes && !note.empty()) notes->push_back(note);
    std::string why;
    if (!o.IsValid(&why)) {
        const char *param = why.find("pixelbounds") != std::string::npos ? "pixelbounds"
                            : why.find("crop") != std::string::npos ? "cropwindow"
                            : why.find("filename") != std::string::npos ? "filename"
                                                                       : "xresolution";
        throw SceneError(pd.Has(param) ? pd.Loc(param) : film.loc, why);
    }
    return Film(o);
}

bool PerspectiveOptions::IsValid(std::string *why) const {
    if (!std::isfinite(fov) || !(fov > 0) || !(fov < 180))
        return Fail(why, "\"fov\" must be in (0, 180) degrees (got " + std::to_string(fov) + ")");
    if (!std::isfinite(frameAspectRatio) || frameAspectRatio < 0)
        return Fail(why, "\"frameaspectratio\" must be positive and finite");
    const auto &w = screenWindow;
    bool unset = w[0] == 0 && w[1] == 0 && w[2] == 0 && w[3] == 0;
    if (!unset && (!AllFinite(w) || !(w[0] < w[1]) || !(w[2] < w[3])))
        return Fail(why, "\"screenwindow\" must be [xmin xmax ymin ymax] with xmin < xmax, ymin < ymax");
    return true;
}

PerspectiveCamera::PerspectiveCamera(const Transform &cameraFromWorld,
                                     const PerspectiveOptions &options, const Film &film)
    : cameraFromWorld_(cameraFromWorld), worldFromCamera_(cameraFromWorld.Inverse()),
      options_(options), film_(film) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    const auto &w = options.screenWindow;
    if (w[0] == 0 && w[1] == 0 && w[2] == 0 && w[3] == 0) {
        float a = options.frameAspectRatio > 0
                      ? options.frameAspectRatio
                      : float(film.FullWidth()) / float(film.FullHeight());
        window_ = a > 1 ? std::array<float, 4>{-a, a, -1, 1}
                        : std::array<float, 4>{-1, 1, -1 / a, 1 / a};
    } else {
        window_ = w;
    }
    tanHalf_ = float(std::tan(double(options.fov) * std::numbers::pi / 360.0));
    eye_ = worldFromCamera_.ApplyPoint(Vec3f(0, 0, 0));
    Vec3f f = worldFromCamera_.ApplyVector(Vec3f(0, 0, 1));
    if (!IsFinite(eye_) || !(LengthSquared(f) > 0))
        throw std::invalid_argument("camera transform is degenerate");
    forward_ = Normalize(f);
}

float PerspectiveCamera::ShutterExposure(const CameraSceneEntity &camera) {
    const ParameterDictionary &pd = camera.parameters;
    float open = pd.GetOneFloat("shutteropen", 0.f), close = pd.GetOneFloat("shutterclose", 1.f);
    for (const char *n : {"shutteropen", "shutterclose"})
        if (!std::isfinite(pd.GetOneFloat(n, 0.f)))
            throw SceneError(pd.Loc(n), "\"" + std::string(n) + "\" must be finite");
    float t = std::abs(close - open);
    if (!(t > 0))
        throw SceneError(pd.Has("shutterclose") ? pd.Loc("shutterclose") : pd.Loc("shutteropen"),
                         "the shutter times imply that the shutter does not open (shutterclose == shutteropen)");
    return t;
}

PerspectiveCamera PerspectiveCamera::Create(const CameraSceneEntity &camera, const Film &film,
                                            std::vector<std::string> *notes) {
    if (camera.name != "perspective")
        throw SceneError(camera.loc,
                         "camera type \"" + camera.name + "\" is not supported (only \"perspective\")");
    const ParameterDictionary &pd = camera.parameters;
    PerspectiveOptions o;
    o.fov = pd.GetOneFloat("fov", o.fov);
    o.frameAspectRatio = pd.GetOneFloat("frameaspectratio", o.frameAspectRatio);
    if (pd.Has("frameaspectratio") && !(o.frameAspectRatio > 0))
        throw SceneError(pd.Loc("frameaspectratio"), "\"frameaspectratio\" must be positive");
    std::vector<float> sw = pd.GetFloatArray("screenwindow");
    if (!sw.empty()) {
        if (sw.size() != 4)
            throw SceneError(pd.Loc("screenwindow"),
                             "\"screenwindow\" needs 4 values [xmin xmax ymin ymax]");
        o.screenWindow = {sw[0], sw[1], sw[2], sw[3]};
    }
    float lens = pd.GetOneFloat("lensradius", 0.f);
    if (lens != 0)
        throw SceneError(pd.Loc("lensradius"),
                         "\"lensradius\" > 0 (depth of field) is not supported; use 0");
    pd.GetOneFloat("focaldistance", 1e6f);  // meaningful only with a lens: accepted, not used
    ShutterExposure(camera);                 // the film's exposure time
    std::string note = pd.NoteNotUsed({"focaldistance"}, "Camera \"" + camera.name + "\"",
                                      "not used by this renderer (no lens)");
    if (notes && !note.empty()) notes->push_back(note);
    std::string why;
    if (!o.IsValid(&why)) {
        const char *param = why.find("fov") != std::string::npos ? "fov"
                            : why.find("screenwindow") != std::string::npos ? "screenwindow"
                                                                           : "frameaspectratio";
        throw SceneError(pd.Loc(param), why);
    }
    try {
        return PerspectiveCamera(camera.cameraFromWorld, o, film);
    } catch (const std::invalid_argument &e) {
        throw SceneError(camera.loc, e.what());
    }
}

Vec3f PerspectiveCamera::CameraDirection(float x, float y) const {
    const auto &w = window_;
    float sx = w[0] + (x / float(film_.FullWidth())) * (w[1] - w[0]);
    float sy = w[3] - (y / float(film_.FullHeight())) * (w[3] - w[2]);
    return Vec3f(sx * tanHalf_, sy * tanHalf_, 1.f);
}

ShadowRay PerspectiveCamera::GenerateRay(float x, float y) const {
    Vec3f d = Normalize(worldFromCamera_.ApplyVector(CameraDirection(x, y)));
    return ShadowRay{eye_, d, 0.f, std::numeric_limits<float>::infinity()};
}

bool PerspectiveCamera::WorldToRaster(Vec3f p, float *x, float *y) const {
    Vec3f pc = cameraFromWorld_.ApplyPoint(p);
    if (!(pc.z > 0)) return false;
    const auto &w = window_;
    float sx = pc.x / (pc.z * tanHalf_), sy = pc.y / (pc.z * tanHalf_);
    *x = (sx - w[0]) / (w[1] - w[0]) * float(film_.FullWidth());
    *y = (w[3] - sy) / (w[3] - w[2]) * float(film_.FullHeight());
    return true;
}

ViewFrustum PerspectiveCamera::Frustum() const {
    Vec3f lo = CameraDirection(float(film_.x0), float(film_.y1));  // left, bottom
    Vec3f hi = CameraDirection(float(film_.x1), float(film_.y0));  // right, top
    Vec3f nc[5] = {{1, 0, -lo.x}, {-1, 0, hi.x}, {0, 1, -lo.y}, {0, -1, hi.y}, {0, 0, 1}};
    ViewFrustum f;
    for (int i = 0; i < 5; ++i) {
        Vec3f nw = Normalize(worldFromCamera_.ApplyNormal(nc[i]));
        f.planes[i] = Plane{nw, -Dot(nw, eye_)};
    }
    f.planes[5] = Plane{Vec3f(0, 0, 0), 0.f};  // no far plane
    return f;
}

}  // namespace dms::pbrt

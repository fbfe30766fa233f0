// Emitters with pbrt-v4's parameters and defaults (see lights.h).
#include <dms_pbrt/lights.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include <dms/light_samples.h>
#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/sampling.h>

namespace dms::pbrt {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;

float Radians(float deg) { return deg * (kPi / 180.f); }

/// pbrt-v4's "power"/"illuminance" normalisations and other unsupported parameters.
void Refuse(const ParameterDictionary &pd, const char *name, const std::string &what,
            const std::string &hint) {
    if (pd.Has(name))
        throw SceneError(pd.Loc(name), "parameter \"" + std::string(name) + "\" of " + what +
                                           " is not supported" + (hint.empty() ? "" : ": " + hint));
}

RGB ReadScaledRGB(const ParameterDictionary &pd, const char *name) {
    RGB v = pd.GetOneRGB(name, RGB(1.f), SpectrumType::Illuminant);
    float scale = pd.GetOneFloat("scale", 1.f);
    if (!std::isfinite(scale) || scale < 0)
        throw SceneError(pd.Loc("scale"), "\"scale\" must be finite and >= 0");
    if (!IsFinite(v) || v.r < 0 || v.g < 0 || v.b < 0)
        throw SceneError(pd.Loc(name), "\"" + std::string(name) + "\" must be finite and >= 0");
    return v * scale;
}

Vec3f SafeNormalize(Vec3f v, Vec3f fallback) {
    float l2 = LengthSquared(v);
    return l2 > 0 && std::isfinite(l2) ? v / std::sqrt(l2) : fallback;
}
}  // namespace

RGB PointLight::Power() const { return I * (4 * kPi); }

RGB SpotLight::Intensity(Vec3f w) const {
    Vpl v;
    v.cosFalloffStart = cosFalloffStart;
    v.cosFalloffEnd = cosFalloffEnd;
    return I * SpotFalloff(v, Dot(axis, w));
}

RGB SpotLight::Power() const {
    return I * (2 * kPi * ((1 - cosFalloffStart) + (cosFalloffStart - cosFalloffEnd) / 2));
}

RGB DistantLight::Power(float r) const { return E * (kPi * r * r); }

InfiniteLight::InfiniteLight(RGB L) : L_(L) {}

InfiniteLight::InfiniteLight(std::shared_ptr<const EnvironmentMap> map, RGB scale,
                             const Transform &renderFromLight)
    : L_(scale), map_(std::move(map)), lightFromRender_(renderFromLight.Inverse()),
      renderFromLight_(renderFromLight) {
    if (!map_) throw std::invalid_argument("InfiniteLight: null environment map");
}

RGB InfiniteLight::Le(Vec3f w) const {
    if (!map_) return L_;
    return map_->Lookup(lightFromRender_.ApplyVector(w)) * L_;
}

Vec3f InfiniteLight::Sample(float u0, float u1, float *pdf) const {
    if (!map_) {
        *pdf = UniformSpherePdf();
        return SampleUniformSphere(u0, u1);
    }
    Vec3f wl = map_->Sample(u0, u1, pdf);
    return SafeNormalize(renderFromLight_.ApplyVector(wl), wl);
}

float InfiniteLight::Pdf(Vec3f w) const {
    if (!map_) return UniformSpherePdf();
    return map_->Pdf(lightFromRender_.ApplyVector(w));
}

RGB InfiniteLight::IntegralOverSphere() const {
    if (!map_) return L_ * (4 * kPi);
    return map_->IntegralOverSphere() * L_;
}

RGB InfiniteLight::Power(float r) const { return IntegralOverSphere() * (kPi * r * r); }

std::vector<EmitterTriangle> MakeEmitterTriangles(const TriangleMesh &mesh,
                                                  const Transform &renderFromObject,
                                                  bool reverseOrientation) {
    bool flip = reverseOrientation != renderFromObject.SwapsHandedness();
    std::vector<EmitterTriangle> out;
    out.reserve(mesh.TriangleCount());
    for (size_t t = 0; t < mesh.TriangleCount(); ++t) {
        const uint32_t *v = &mesh.indices[3 * t];
        if (v[0] >= mesh.p.size() || v[1] >= mesh.p.size() || v[2] >= mesh.p.size())
            throw std::invalid_argument("emitter mesh: vertex index out of range");
        EmitterTriangle e;
        e.p0 = renderFromObject.ApplyPoint(mesh.p[v[0]]);
        e.p1 = renderFromObject.ApplyPoint(mesh.p[v[1]]);
        e.p2 = renderFromObject.ApplyPoint(mesh.p[v[2]]);
        Vec3f c = Cross(e.p1 - e.p0, e.p2 - e.p0);
        e.area = 0.5f * Length(c);
        if (!(e.area > 0) || !std::isfinite(e.area)) continue;
        e.n = c / (2 * e.area);
        if (flip) e.n = -e.n;
        if (!mesh.n.empty()) {
            Vec3f ns = renderFromObject.ApplyNormal(mesh.n[v[0]] + mesh.n[v[1]] + mesh.n[v[2]]);
            if (reverseOrientation) ns = -ns;
            if (Dot(ns, e.n) < 0) e.n = -e.n;
        }
        out.push_back(e);
    }
    return out;
}

DiffuseAreaLight::DiffuseAreaLight(RGB L_, bool twoSided_, std::vector<EmitterTriangle> tris)
    : L(L_), twoSided(twoSided_), triangles(std::move(tris)) {
    triangleCdf.assign(triangles.size() + 1, 0.f);
    double sum = 0;
    for (size_t i = 0; i < triangles.size(); ++i) {
        sum += triangles[i].area;
        triangleCdf[i + 1] = float(sum);
    }
    if (!(sum > 0)) throw std::invalid_argument("area light: the shape has no area");
    area = float(sum);
    for (float &c : triangleCdf) c /= area;
    triangleCdf.back() = 1;
}

RGB DiffuseAreaLight::Power() const { return L * (kPi * area * (twoSided ? 2.f : 1.f)); }

int DiffuseAreaLight::SampleTriangle(float u) const {
    auto it = std::upper_bound(triangleCdf.begin() + 1, triangleCdf.end(), u);
    int i = int(it - triangleCdf.begin()) - 1;
    return std::clamp(i, 0, int(triangles.size()) - 1);
}

RGB LightSet::EscapedRadiance(Vec3f w) const {
    RGB L;
    for (const InfiniteLight &e : infinite) L += e.Le(w);
    return L;
}

RGB LightSet::TotalPower(float r) const {
    RGB P;
    for (const auto &l : points) P += l.Power();
    for (const auto &l : spots) P += l.Power();
    for (const auto &l : distant) P += l.Power(r);
    for (const auto &l : infinite) P += l.Power(r);
    for (const auto &l : areas) P += l.Power();
    return P;
}

void AddLight(const TransformedSceneEntity &e, const std::string &baseDirectory, LightSet *lights) {
    const ParameterDictionary &pd = e.parameters;
    const Transform &xf = e.renderFromObject;
    std::string what = "LightSource \"" + e.name + "\"";
    Refuse(pd, "power", what, "give the emission (\"I\"/\"L\") and \"scale\" instead");
    if (e.name == "point") {
        PointLight l;
        l.I = ReadScaledRGB(pd, "I");
        l.p = xf.ApplyPoint(pd.GetOnePoint3f("from", Vec3f(0, 0, 0)));
        lights->points.push_back(l);
    } else if (e.name == "spot") {
        SpotLight l;
        l.I = ReadScaledRGB(pd, "I");
        Vec3f from = pd.GetOnePoint3f("from", Vec3f(0, 0, 0)), to = pd.GetOnePoint3f("to", Vec3f(0, 0, 1));
        float cone = pd.GetOneFloat("coneangle", 30.f), delta = pd.GetOneFloat("conedelta", 5.f);
        if (!(cone > 0 && cone <= 180))
            throw SceneError(pd.Loc("coneangle"), "\"coneangle\" must be in (0, 180] degrees");
        if (!(delta >= 0 && delta <= cone))
            throw SceneError(pd.Loc("conedelta"), "\"conedelta\" must be in [0, coneangle]");
        Vec3f axis = xf.ApplyVector(to - from);
        if (!(LengthSquared(axis) > 0))
            throw SceneError(pd.Loc("to"), "spot light: \"from\" and \"to\" coincide");
        l.p = xf.ApplyPoint(from);
        l.axis = Normalize(axis);
        l.cosFalloffEnd = std::cos(Radians(cone));
        l.cosFalloffStart = std::cos(Radians(cone - delta));
        lights->spots.push_back(l);
    } else if (e.name == "distant") {
        Refuse(pd, "illuminance", what, "give \"L\" and \"scale\" instead");
        DistantLight l;
        l.E = ReadScaledRGB(pd, "L");
        Vec3f from = pd.GetOnePoint3f("from", Vec3f(0, 0, 0)), to = pd.GetOnePoint3f("to", Vec3f(0, 0, 1));
        Vec3f w = xf.ApplyVector(from - to);
        if (!(LengthSquared(w) > 0))
            throw SceneError(pd.Loc("to"), "distant light: \"from\" and \"to\" coincide");
        l.w = Normalize(w);
        lights->distant.push_back(l);
    } else if (e.name == "infinite") {
        Refuse(pd, "illuminance", what, "give \"L\" or \"filename\" and \"scale\" instead");
        Refuse(pd, "portal", what, "");
        std::string file = pd.GetOneString("filename", "");
        if (file.empty()) {
            lights->infinite.emplace_back(ReadScaledRGB(pd, "L"));
        } else {
            if (pd.Has("L"))
                throw SceneError(pd.Loc("L"), "infinite light: give either \"L\" or \"filename\", not both");
            RGB scale = ReadScaledRGB(pd, "L");  // L absent: (1,1,1) * scale
            std::filesystem::path path(file);
            if (path.is_relative() && !baseDirectory.empty()) path = std::filesystem::path(baseDirectory) / path;
            std::shared_ptr<const EnvironmentMap> map;
            try {
                Image img = ReadImage(path.string());
                map = std::make_shared<EnvironmentMap>(std::move(img), path.string());
            } catch (const std::exception &ex) {
                throw SceneError(pd.Loc("filename"), ex.what());
            }
            lights->infinite.emplace_back(std::move(map), scale, xf);
        }
    } else {
        throw SceneError(e.loc, "light type \"" + e.name +
                                    "\" is not supported (point, spot, distant, infinite)");
    }
}

DiffuseAreaLight CreateAreaLight(const TransformedSceneEntity &e,
                                 std::vector<EmitterTriangle> triangles) {
    const ParameterDictionary &pd = e.parameters;
    if (e.name != "diffuse")
        throw SceneError(e.loc, "area light type \"" + e.name + "\" is not supported (only \"diffuse\")");
    std::string what = "AreaLightSource \"diffuse\"";
    Refuse(pd, "power", what, "give \"L\" and \"scale\" instead");
    Refuse(pd, "filename", what, "image area lights are not modelled");
    RGB L = ReadScaledRGB(pd, "L");
    bool twoSided = pd.GetOneBool("twosided", false);
    try {
        return DiffuseAreaLight(L, twoSided, std::move(triangles));
    } catch (const std::invalid_argument &ex) {
        throw SceneError(e.loc, ex.what());
    }
}

}  // namespace dms::pbrt

// Lights from scene entities: pbrt-v4 parameters and defaults, radiance queries, and each light
// type's power against its closed form (or an independent numerical integral).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/parser.h>

using namespace dms;
using namespace dms::pbrt;

namespace {
constexpr double kPi = std::numbers::pi;

const char *kCamera = R"(LookAt 0 0 5  0 0 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" 8 "integer yresolution" 8
WorldBegin
)";

std::unique_ptr<HostScene> Build(const std::string &world, const std::string &name = "lights.pbrt") {
    SceneDescription d = ParseSceneString(std::string(kCamera) + world, name);
    return HostScene::Build(d);
}
void ExpectRGBNear(RGB a, RGB b, double rel) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], rel * std::max(1e-6f, std::abs(b[c]))) << "channel " << c;
}
}  // namespace

TEST(Lights, PointLightDefaultsScaleTransformAndPower) {
    auto s = Build(R"(AttributeBegin
Translate 1 2 3
LightSource "point" "rgb I" [1 2 3] "float scale" 2 "point3 from" [0 1 0]
AttributeEnd
LightSource "point"
)");
    ASSERT_EQ(s->Lights().points.size(), 2u);
    const PointLight &l = s->Lights().points[0];
    ExpectRGBNear(l.I, RGB(2, 4, 6), 1e-6);
    EXPECT_NEAR(l.p.x, 1, 1e-6);
    EXPECT_NEAR(l.p.y, 3, 1e-6);
    EXPECT_NEAR(l.p.z, 3, 1e-6);
    ExpectRGBNear(l.Power(), RGB(2, 4, 6) * float(4 * kPi), 1e-6);
    ExpectRGBNear(s->Lights().points[1].I, RGB(1), 1e-6);  // pbrt-v4 default I
}

TEST(Lights, SpotPowerMatchesNumericalIntegral) {
    auto s = Build(R"(LightSource "spot" "rgb I" [5 5 5] "point3 from" [0 0 0] "point3 to" [1 0 0]
    "float coneangle" 40 "float conedelta" 15
LightSource "spot"
)");
    ASSERT_EQ(s->Lights().spots.size(), 2u);
    const SpotLight &l = s->Lights().spots[0];
    EXPECT_NEAR(l.axis.x, 1, 1e-6);
    EXPECT_NEAR(l.cosFalloffEnd, std::cos(40 * kPi / 180), 1e-6);
    EXPECT_NEAR(l.cosFalloffStart, std::cos(25 * kPi / 180), 1e-6);
    // Integral of I(w) over the sphere by the midpoint rule in theta (axis-symmetric).
    double sum = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        double theta = (i + 0.5) * kPi / n;
        Vec3f w(float(std::cos(theta)), float(std::sin(theta)), 0);
        sum += l.Intensity(w).r * 2 * kPi * std::sin(theta) * (kPi / n);
    }
    EXPECT_NEAR(l.Power().r, sum, 1e-4 * sum);
    // Full intensity inside the inner cone, none outside the outer one.
    EXPECT_NEAR(l.Intensity(Normalize(Vec3f(1, 0.1f, 0))).r, 5, 1e-5);
    EXPECT_EQ(l.Intensity(Normalize(Vec3f(1, 1, 0))).r, 0);
    // pbrt-v4 defaults: coneangle 30, conedelta 5, along +z.
    const SpotLight &d = s->Lights().spots[1];
    EXPECT_NEAR(d.axis.z, 1, 1e-6);
    EXPECT_NEAR(d.cosFalloffEnd, std::cos(30 * kPi / 180), 1e-6);
    EXPECT_NEAR(d.cosFalloffStart, std::cos(25 * kPi / 180), 1e-6);
}

TEST(Lights, DistantDirectionAndPower) {
    auto s = Build(R"(LightSource "distant" "rgb L" [3 3 3] "point3 from" [0 0 0] "point3 to" [0 -2 0]
LightSource "distant"
Shape "trianglemesh" "point3 P" [-1 -1 0 1 -1 0 1 1 0 -1 1 0] "integer indices" [0 1 2 0 2 3]
)");
    ASSERT_EQ(s->Lights().distant.size(), 2u);
    const DistantLight &l = s->Lights().distant[0];
    EXPECT_NEAR(l.w.y, 1, 1e-6);  // towards the light: from - to
    EXPECT_NEAR(s->Lights().distant[1].w.z, -1, 1e-6);  // default from (0,0,0) to (0,0,1)
    float r = s->SceneRadius();
    EXPECT_NEAR(r, std::sqrt(2.f), 1e-5);
    ExpectRGBNear(l.Power(r), RGB(float(3 * kPi * 2)), 1e-5);
}

TEST(Lights, InfiniteConstantAndImage) {
    auto s = Build(R"(LightSource "infinite" "rgb L" [0.5 1 2] "float scale" 2
)");
    ASSERT_EQ(s->Lights().infinite.size(), 1u);
    const InfiniteLight &c = s->Lights().infinite[0];
    ExpectRGBNear(c.Le(Vec3f(0, 0, 1)), RGB(1, 2, 4), 1e-6);
    ExpectRGBNear(c.IntegralOverSphere(), RGB(1, 2, 4) * float(4 * kPi), 1e-6);
    ExpectRGBNear(s->Lights().EscapedRadiance(Vec3f(1, 0, 0)), RGB(1, 2, 4), 1e-6);

    // A 2:1 equirectangular map: bright upper half (+z), written to a temporary EXR.
    std::filesystem::path dir = std::filesystem::temp_directory_path() / "dms_test_lights";
    std::filesystem::create_directories(dir);
    Image img(64, 32);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x) img.At(x, y) = y < 16 ? RGB(4, 2, 1) : RGB(0.25f);
    WriteImage(img, (dir / "env.exr").string());
    auto s2 = Build(R"(LightSource "infinite" "string filename" "env.exr" "float scale" 0.5
)", (dir / "scene.pbrt").string());
    const InfiniteLight &e = s2->Lights().infinite[0];
    ExpectRGBNear(e.Le(Vec3f(0, 0, 1)), RGB(2, 1, 0.5f), 1e-5);
    ExpectRGBNear(e.Le(Vec3f(0, 0, -1)), RGB(0.125f), 1e-5);
    // Numerical integral over the sphere (midpoint rule in z and phi) vs the closed form.
    double sum = 0;
    const int nz = 400, np = 64;
    for (int i = 0; i < nz; ++i)
        for (int j = 0; j < np; ++j) {
            double z = -1 + (i + 0.5) * 2.0 / nz, phi = (j + 0.5) * 2 * kPi / np, sr = std::sqrt(1 - z * z);
            sum += e.Le(Vec3f(float(sr * std::cos(phi)), float(sr * std::sin(phi)), float(z))).g * (2.0 / nz) * (2 * kPi / np);
        }
    EXPECT_NEAR(e.IntegralOverSphere().g, sum, 0.01 * sum);
    // Importance sampling pdf is a density over the sphere.
    float pdf = 0;
    Vec3f w = e.Sample(0.3f, 0.2f, &pdf);
    EXPECT_GT(pdf, 0);
    EXPECT_NEAR(e.Pdf(w), pdf, 1e-3 * pdf);
}

TEST(Lights, AreaLightPowerSidesAndEmission) {
    // A 2 x 3 rectangle facing +z; and a two-sided copy.
    auto s = Build(R"(AttributeBegin
AreaLightSource "diffuse" "rgb L" [1 2 3] "float scale" 2
Shape "trianglemesh" "point3 P" [0 0 0 2 0 0 2 3 0 0 3 0] "integer indices" [0 1 2 0 2 3]
AttributeEnd
AttributeBegin
AreaLightSource "diffuse" "bool twosided" true
Translate 0 0 -1
Shape "trianglemesh" "point3 P" [0 0 0 2 0 0 2 3 0 0 3 0] "integer indices" [0 1 2 0 2 3]
AttributeEnd
)");
    ASSERT_EQ(s->Lights().areas.size(), 2u);
    const DiffuseAreaLight &a = s->Lights().areas[0];
    EXPECT_NEAR(a.area, 6, 1e-5);
    ExpectRGBNear(a.Power(), RGB(2, 4, 6) * float(kPi * 6), 1e-5);
    ExpectRGBNear(a.Le(a.triangles[0].n, Vec3f(0, 0, 1)), RGB(2, 4, 6), 1e-6);
    EXPECT_TRUE(IsBlack(a.Le(a.triangles[0].n, Vec3f(0, 0, -1))));
    EXPECT_NEAR(a.triangles[0].n.z, 1, 1e-6);
    const DiffuseAreaLight &b = s->Lights().areas[1];
    ExpectRGBNear(b.Power(), RGB(float(2 * kPi * 6)), 1e-5);
    ExpectRGBNear(b.Le(b.triangles[0].n, Vec3f(0, 0, -1)), RGB(1), 1e-6);
    // The emitter is visible to eye rays: the camera at z = 5 sees the front of light 0.
    SurfaceHit h;
    ASSERT_TRUE(s->Geometry().Intersect(Ray{{1, 1, 5}, {0, 0, -1}}, &h));
    EXPECT_EQ(h.areaLight, 0);
    ExpectRGBNear(s->Lights().areas[size_t(h.areaLight)].Le(h.ng, Vec3f(0, 0, 1)), RGB(2, 4, 6), 1e-6);
    ExpectRGBNear(s->Lights().TotalPower(s->SceneRadius()), a.Power() + b.Power(), 1e-5);
    // ReverseOrientation flips the emitting side.
    auto r = Build(R"(AttributeBegin
ReverseOrientation
AreaLightSource "diffuse"
Shape "trianglemesh" "point3 P" [0 0 0 2 0 0 2 3 0 0 3 0] "integer indices" [0 1 2 0 2 3]
AttributeEnd
)");
    EXPECT_NEAR(r->Lights().areas[0].triangles[0].n.z, -1, 1e-6);
    // An AreaLightSource that no shape uses emits nothing and is not an error.
    auto none = Build("AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nAttributeEnd\n");
    EXPECT_TRUE(none->Lights().areas.empty());
}

TEST(Lights, RefusedParametersAndTypes) {
    auto expectError = [](const std::string &world, const std::string &needle) {
        try {
            Build(world);
            ADD_FAILURE() << "no error for: " << world;
        } catch (const SceneError &e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    expectError("LightSource \"point\" \"float power\" 10\n", "power");
    expectError("LightSource \"spot\" \"float power\" 10\n", "power");
    expectError("LightSource \"distant\" \"float illuminance\" 10\n", "illuminance");
    expectError("LightSource \"infinite\" \"float illuminance\" 10\n", "illuminance");
    expectError("LightSource \"infinite\" \"string portal\" \"x\"\n", "portal");
    expectError("LightSource \"goniometric\"\n", "goniometric");
    expectError("LightSource \"spot\" \"float coneangle\" -3\n", "coneangle");
    expectError("LightSource \"point\" \"float bogus\" 1\n", "bogus");  // unused parameter
    expectError("LightSource \"infinite\" \"string filename\" \"does-not-exist.exr\"\n", "does-not-exist");
    expectError("AreaLightSource \"diffuse\" \"float power\" 3\nShape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"integer indices\" [0 1 2]\n", "power");
    expectError("AreaLightSource \"diffuse\" \"string filename\" \"a.exr\"\nShape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"integer indices\" [0 1 2]\n", "filename");
}

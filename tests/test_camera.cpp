// Film "rgb" and Camera "perspective": pbrt-v4 conventions (un-mirrored LookAt in pbrt's
// left-handed camera space, fov on the shorter axis, crop windows) and the view frustum.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <dms_pbrt/camera.h>

using namespace dms;
using namespace dms::pbrt;

namespace {
Film MakeFilm(int w, int h, std::array<float, 4> crop = {0, 1, 0, 1}) {
    FilmOptions o;
    o.xResolution = w;
    o.yResolution = h;
    o.cropWindow = crop;
    return Film(o);
}
float Deg(float cosv) { return float(std::acos(double(cosv)) * 180.0 / std::numbers::pi); }
}  // namespace

TEST(Camera, CentrePixelLooksAlongLookAt) {
    Vec3f eye(1, 2, 3), look(4, 2, 7);
    PerspectiveCamera cam(Transform::LookAt(eye, look, {0, 1, 0}), {}, MakeFilm(200, 100));
    ShadowRay r = cam.GenerateRay(100, 50);
    Vec3f want = Normalize(look - eye);
    EXPECT_NEAR(r.d.x, want.x, 1e-6);
    EXPECT_NEAR(r.d.y, want.y, 1e-6);
    EXPECT_NEAR(r.d.z, want.z, 1e-6);
    EXPECT_NEAR(r.o.x, 1, 1e-6);
    EXPECT_NEAR(r.o.y, 2, 1e-6);
    EXPECT_NEAR(r.o.z, 3, 1e-6);
    EXPECT_NEAR(Length(cam.Forward() - want), 0, 1e-6);
}

TEST(Camera, FovSpansShorterAxis) {
    // Landscape 200x100: the vertical extent spans fov; horizontal spans 2*atan(2 tan(fov/2)).
    PerspectiveOptions o;
    o.fov = 60;
    PerspectiveCamera cam(Transform::LookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0}), o, MakeFilm(200, 100));
    ShadowRay top = cam.GenerateRay(100, 0), bottom = cam.GenerateRay(100, 100);
    EXPECT_NEAR(Deg(Dot(top.d, bottom.d)), 60, 1e-3);
    ShadowRay left = cam.GenerateRay(0, 50), right = cam.GenerateRay(200, 50);
    float wantH = float(2 * std::atan(2 * std::tan(std::numbers::pi / 6)) * 180 / std::numbers::pi);
    EXPECT_NEAR(Deg(Dot(left.d, right.d)), wantH, 1e-3);
    // Portrait 100x200: now the horizontal extent spans fov.
    PerspectiveCamera camP(Transform::LookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0}), o, MakeFilm(100, 200));
    EXPECT_NEAR(Deg(Dot(camP.GenerateRay(0, 100).d, camP.GenerateRay(100, 100).d)), 60, 1e-3);
}

TEST(Camera, NotMirroredAndYDown) {
    // pbrt-v4 (left-handed world): looking along +z with +y up, image right is world +x and
    // raster y grows downwards.
    PerspectiveCamera cam(Transform::LookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0}), {}, MakeFilm(64, 64));
    EXPECT_GT(cam.GenerateRay(63.5f, 32).d.x, 0.5f);
    EXPECT_LT(cam.GenerateRay(0.5f, 32).d.x, -0.5f);
    EXPECT_GT(cam.GenerateRay(32, 0.5f).d.y, 0.5f);   // top row looks up
    EXPECT_LT(cam.GenerateRay(32, 63.5f).d.y, -0.5f);
    // `Scale -1 1 1` before LookAt (the usual right-handed scene): image right is world -x.
    Transform flipped = Transform::Scale(-1, 1, 1) * Transform::LookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0});
    PerspectiveCamera camF(flipped, {}, MakeFilm(64, 64));
    EXPECT_LT(camF.GenerateRay(63.5f, 32).d.x, -0.5f);
}

TEST(Camera, WorldToRasterInvertsGenerateRay) {
    PerspectiveCamera cam(Transform::LookAt({0.3f, -1, 2}, {0, 0, 0}, {0, 0, 1}), {},
                          MakeFilm(320, 240));
    for (float x : {0.5f, 17.25f, 160.f, 319.f})
        for (float y : {0.5f, 99.f, 239.5f}) {
            ShadowRay r = cam.GenerateRay(x, y);
            float rx, ry;
            ASSERT_TRUE(cam.WorldToRaster(r.o + r.d * 3.7f, &rx, &ry));
            EXPECT_NEAR(rx, x, 2e-3);
            EXPECT_NEAR(ry, y, 2e-3);
        }
}

TEST(Camera, ScreenWindowAndFrameAspect) {
    PerspectiveOptions o;
    o.fov = 90;
    o.screenWindow = {0, 1, 0, 1};  // upper-right quadrant only
    PerspectiveCamera cam(Transform(), o, MakeFilm(10, 10));
    ShadowRay r = cam.GenerateRay(0, 10);  // raster bottom-left = screen (0, 0)
    EXPECT_NEAR(r.d.x, 0, 1e-6);
    EXPECT_NEAR(r.d.y, 0, 1e-6);
    ShadowRay c = cam.GenerateRay(10, 0);  // screen (1, 1) at tan 45 = 1
    EXPECT_NEAR(c.d.x / c.d.z, 1, 1e-5);
    EXPECT_NEAR(c.d.y / c.d.z, 1, 1e-5);
    PerspectiveOptions fa;
    fa.frameAspectRatio = 2;  // window [-2,2]x[-1,1] on a square film
    PerspectiveCamera cam2(Transform(), fa, MakeFilm(10, 10));
    ShadowRay e = cam2.GenerateRay(10, 5);
    EXPECT_NEAR(e.d.x / e.d.z, 2, 1e-5);
}

TEST(Camera, CropWindowPixelBounds) {
    Film f = MakeFilm(100, 50, {0.25f, 0.755f, 0.1f, 0.5f});
    EXPECT_EQ(f.x0, 25);
    EXPECT_EQ(f.x1, 76);  // ceil(75.5)
    EXPECT_EQ(f.y0, 5);
    EXPECT_EQ(f.y1, 25);
    EXPECT_EQ(f.Width(), 51);
    EXPECT_EQ(f.Height(), 20);
}

TEST(Camera, RefusesInvalidParameters) {
    std::string why;
    FilmOptions huge;
    huge.xResolution = 1000000;
    huge.yResolution = 1000000;
    EXPECT_FALSE(huge.IsValid(&why));
    FilmOptions big;
    big.xResolution = 60000;
    big.yResolution = 60000;  // 43 GB of RGB floats
    EXPECT_FALSE(big.IsValid(&why));
    EXPECT_NE(why.find("GiB"), std::string::npos) << why;
    FilmOptions neg;
    neg.xResolution = -3;
    EXPECT_FALSE(neg.IsValid(&why));
    FilmOptions crop;
    crop.cropWindow = {0.5f, 0.5f, 0, 1};
    EXPECT_FALSE(crop.IsValid(&why));
    for (float fov : {0.f, 180.f, -5.f, std::nanf(""), INFINITY}) {
        PerspectiveOptions o;
        o.fov = fov;
        EXPECT_FALSE(o.IsValid(&why)) << fov;
        EXPECT_THROW(PerspectiveCamera(Transform(), o, MakeFilm(4, 4)), std::invalid_argument);
    }
    EXPECT_THROW(Film{huge}, std::invalid_argument);
}

TEST(Camera, FrustumCullsBoxBehindAndBeside) {
    PerspectiveOptions o;
    o.fov = 60;
    PerspectiveCamera cam(Transform::LookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0}), o, MakeFilm(64, 64));
    ViewFrustum f = cam.Frustum();
    EXPECT_FALSE(f.Culls(Bounds3f({-1, -1, -6}, {1, 1, -4})));   // in front
    EXPECT_TRUE(f.Culls(Bounds3f({-1, -1, 4}, {1, 1, 6})));      // behind
    EXPECT_TRUE(f.Culls(Bounds3f({10, -1, -6}, {12, 1, -4})));   // far to the side
    EXPECT_TRUE(f.Culls(Bounds3f({-1, 10, -6}, {1, 12, -4})));   // above
    EXPECT_FALSE(f.Culls(Bounds3f({-1, -1, -1}, {1, 1, 1})));    // contains the eye
    // Every eye ray's points are inside all planes.
    for (float x : {0.f, 31.f, 64.f})
        for (float y : {0.f, 17.f, 64.f}) {
            ShadowRay r = cam.GenerateRay(x, y);
            Vec3f p = r.o + r.d * 5.f;
            for (const Plane &pl : f.planes) EXPECT_GE(Dot(pl.n, p) + pl.d, -1e-4f);
        }
    // The same with a mirroring, scaled camera transform (Scale -1 1 1 and a uniform scale).
    Transform mirrored = Transform::Scale(-2, 2, 2) * Transform::LookAt({1, 2, 3}, {1, 2, -1}, {0, 1, 0});
    PerspectiveCamera camM(mirrored, o, MakeFilm(64, 48));
    ViewFrustum fm = camM.Frustum();
    for (float x : {0.f, 40.f, 64.f})
        for (float y : {0.f, 30.f, 48.f}) {
            ShadowRay r = camM.GenerateRay(x, y);
            for (const Plane &pl : fm.planes) EXPECT_GE(Dot(pl.n, r.o + r.d * 7.f) + pl.d, -1e-4f);
        }
    EXPECT_TRUE(fm.Culls(Bounds3f({0, 1, 4}, {2, 3, 6})));  // behind the mirrored camera
    EXPECT_FALSE(fm.Culls(Bounds3f({0, 1, -4}, {2, 3, -2})));
    // A crop window narrows it: the left half of the image does not see the right side.
    PerspectiveCamera half(Transform::LookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0}), o,
                           MakeFilm(64, 64, {0, 0.5f, 0, 1}));
    EXPECT_TRUE(half.Frustum().Culls(Bounds3f({0.5f, -0.1f, 4}, {1, 0.1f, 5})));
    EXPECT_FALSE(half.Frustum().Culls(Bounds3f({-1, -0.1f, 4}, {-0.5f, 0.1f, 5})));
}

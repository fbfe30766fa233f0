// Images of simple scenes against closed forms: a diffuse plane under a constant environment
// (radiance = reflectance x L), a diffuse plane under a point light (reflectance/pi * I cos/d^2,
// with an occluder's exact shadow), emitters and the environment seen directly, the translucent
// path (Fresnel mirror term + one multiple-scattering call per pixel and object, weighted by
// coverage), crop windows and determinism across thread counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include <dms/diffusion/media.h>

#include <dms/diffusion/fresnel.h>
#include <dms/methods/single_scattering.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/render.h>
#include <dms_pbrt/vpls.h>

using namespace dms;
using namespace dms::pbrt;

namespace {
constexpr double kPi = std::numbers::pi;

std::string Header(int res, float fov) {
    return "LookAt 0 0 3  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" " + std::to_string(fov) +
           "\nFilm \"rgb\" \"integer xresolution\" " + std::to_string(res) + " \"integer yresolution\" " +
           std::to_string(res) + "\nSampler \"zsobol\" \"integer pixelsamples\" 4\n"
           "PixelFilter \"box\"\nWorldBegin\n";  // pixel-exact checks: each pixel sees only itself
}
std::string QuadZ0(float h) {
    std::string s = std::to_string(h);
    return "Shape \"trianglemesh\" \"point3 P\" [-" + s + " -" + s + " 0 " + s + " -" + s + " 0 " + s + " " + s +
           " 0 -" + s + " " + s + " 0] \"integer indices\" [0 1 2 0 2 3]\n";
}
VplOptions Only(int env, int area, int indirect) {
    VplOptions o;
    o.envVpls = env;
    o.areaVpls = area;
    o.indirectVpls = indirect;
    o.vplClamp = 0;
    return o;
}
/// Where the eye ray through raster (x, y) meets the plane z = z0 (camera looks down -z).
Vec3f OnPlane(const PerspectiveCamera &cam, float x, float y, float z0) {
    ShadowRay r = cam.GenerateRay(x, y);
    float t = (z0 - r.o.z) / r.d.z;
    return r.o + r.d * t;
}
}  // namespace

TEST(Render, DiffusePlaneUnderConstantEnvironment) {
    auto s = HostScene::Build(ParseSceneString(
        Header(12, 30) + "LightSource \"infinite\" \"rgb L\" [0.5 1 2]\n"
                         "Material \"diffuse\" \"rgb reflectance\" [0.8 0.5 0.25]\n" + QuadZ0(100),
        "env.pbrt"));
    VplSet v = GenerateVpls(*s, Only(4096, 0, 0));
    RenderSettings rs;
    rs.spp = 2;
    RenderOutput out = RenderImage(*s, v, rs, {});
    ASSERT_EQ(out.image.width, 12);
    RGB want(0.4f, 0.5f, 0.5f);  // reflectance x L
    double maxRel = 0;
    for (const RGB &p : out.image.pixels)
        for (int c = 0; c < 3; ++c) maxRel = std::max(maxRel, std::abs(double(p[c]) / want[c] - 1));
    // The rotated Hammersley set is stratified in z = cos(theta): the cosine-weighted sum is a
    // midpoint rule, far more accurate than Monte Carlo.
    EXPECT_LT(maxRel, 2e-3) << "stratified env VPLs: relative error " << maxRel;
    EXPECT_EQ(out.counts.nonfinite, 0);
    EXPECT_EQ(out.counts.diffusePoints, 12 * 12 * 2);
    EXPECT_GT(out.counts.diffuseShadowRays, 0);
    RecordProperty("max_relative_error", std::to_string(maxRel));
}

TEST(Render, DiffusePlaneUnderPointLightWithShadow) {
    // Light at (0.3, -0.2, 1), I = 10; occluder [0.2,0.4]x[-0.3,-0.1] at z = 0.5 casts the shadow
    // [0.1,0.5]x[-0.4,0] on the floor.
    const Vec3f light(0.3f, -0.2f, 1);
    const float I = 10, rho = 0.6f;
    auto s = HostScene::Build(ParseSceneString(
        Header(32, 40) + "LightSource \"point\" \"rgb I\" [10 10 10] \"point3 from\" [0.3 -0.2 1]\n"
                         "Material \"diffuse\" \"rgb reflectance\" [0.6 0.6 0.6]\n" + QuadZ0(2) +
            "Shape \"trianglemesh\" \"point3 P\" [0.2 -0.3 0.5 0.4 -0.3 0.5 0.4 -0.1 0.5 0.2 -0.1 0.5] "
            "\"integer indices\" [0 1 2 0 2 3]\n",
        "point.pbrt"));
    VplSet v = GenerateVpls(*s, Only(0, 0, 0));
    RenderSettings rs;
    rs.spp = 4;
    RenderOutput out = RenderImage(*s, v, rs, {});
    const PerspectiveCamera &cam = s->Camera();
    auto inOcc = [](Vec3f p) { return p.x >= 0.2f && p.x <= 0.4f && p.y >= -0.3f && p.y <= -0.1f; };
    int lit = 0, shadowed = 0;
    double maxRel = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            bool anyOcc = false, allShadow = true, anyShadow = false;
            double lo = 1e30, hi = -1e30;
            for (int j = 0; j <= 4; ++j)
                for (int i = 0; i <= 4; ++i) {
                    float fx = x + i / 4.f, fy = y + j / 4.f;
                    if (inOcc(OnPlane(cam, fx, fy, 0.5f))) anyOcc = true;
                    Vec3f q = OnPlane(cam, fx, fy, 0);
                    bool sh = inOcc((q + light) * 0.5f);
                    allShadow &= sh;
                    anyShadow |= sh;
                    double d2 = DistanceSquared(q, light), d = std::sqrt(d2);
                    double L = rho / kPi * I * (light.z / d) / d2;
                    lo = std::min(lo, L);
                    hi = std::max(hi, L);
                }
            if (anyOcc) continue;  // the occluder itself is in the pixel
            float got = out.image.At(x, y).g;
            if (allShadow) {
                EXPECT_EQ(got, 0.f) << x << "," << y;
                ++shadowed;
            } else if (!anyShadow) {
                EXPECT_GE(got, lo * (1 - 1e-4)) << x << "," << y;
                EXPECT_LE(got, hi * (1 + 1e-4)) << x << "," << y;
                maxRel = std::max(maxRel, std::abs(got / (0.5 * (lo + hi)) - 1));
                ++lit;
            }
        }
    EXPECT_GT(lit, 700);
    EXPECT_GT(shadowed, 4);
    RecordProperty("max_relative_deviation_from_pixel_mid", std::to_string(maxRel));
}

TEST(Render, EmittersAndEnvironmentSeenDirectly) {
    // Emitter quad [-0.5,0.5]^2 facing the camera; environment elsewhere; no VPLs at all.
    auto s = HostScene::Build(ParseSceneString(
        Header(16, 40) + "LightSource \"infinite\" \"rgb L\" [0.1 0.2 0.3]\n"
                         "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [3 2 1]\n" + QuadZ0(0.5f) +
            "AttributeEnd\n",
        "emit.pbrt"));
    VplSet v = GenerateVpls(*s, Only(0, 0, 0));
    RenderSettings rs;
    rs.spp = 4;
    RenderOutput out = RenderImage(*s, v, rs, {});
    // Centre pixels see the emitter only; corner pixels see the environment only.
    EXPECT_EQ(out.image.At(8, 8), RGB(3, 2, 1));
    EXPECT_EQ(out.image.At(7, 7), RGB(3, 2, 1));
    EXPECT_NEAR(out.image.At(0, 0).r, 0.1f, 1e-7);
    EXPECT_NEAR(out.image.At(15, 0).b, 0.3f, 1e-7);
}

TEST(Render, TranslucentFresnelTermAndOneMsCallPerPixelAndObject) {
    const float L = 2, eta = 1.5f;
    auto s = HostScene::Build(ParseSceneString(
        Header(10, 20) + "LightSource \"infinite\" \"rgb L\" [2 2 2]\n"
                         "Material \"subsurface\" \"rgb reflectance\" [0.5 0.5 0.5] \"float mfp\" 0.2 \"float eta\" 1.5\n" +
            QuadZ0(3),
        "sss.pbrt"));
    ASSERT_EQ(s->Objects().size(), 1u);
    VplSet v = GenerateVpls(*s, Only(0, 0, 0));
    int calls = 0;
    size_t nSamples = 0;
    MultipleScatteringFn ms = [&](std::span<const CameraSample> cs) {
        ++calls;
        nSamples = cs.size();
        for (const CameraSample &c : cs) {
            EXPECT_EQ(c.object, 0u);
            EXPECT_NEAR(c.n.z, 1, 1e-6);
            EXPECT_GT(Dot(c.wo, c.n), 0.9f);
            EXPECT_NEAR(c.p.z, 0, 1e-6);
        }
        return std::vector<RGB>(cs.size(), RGB(1, 2, 3));
    };
    RenderSettings rs;
    rs.spp = 9;
    RenderOutput out = RenderImage(*s, v, rs, ms);
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(nSamples, 100u);
    EXPECT_EQ(out.counts.cameraSamples, 100);
    EXPECT_EQ(out.counts.mirrorRays, 900);
    const PerspectiveCamera &cam = s->Camera();
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 10; ++x) {
            double lo = 1e30, hi = -1e30;
            for (int j = 0; j <= 4; ++j)
                for (int i = 0; i <= 4; ++i) {
                    ShadowRay r = cam.GenerateRay(x + i / 4.f, y + j / 4.f);
                    double F = FrDielectric(-r.d.z, eta) * L;
                    lo = std::min(lo, F);
                    hi = std::max(hi, F);
                }
            RGB p = out.image.At(x, y);
            EXPECT_GE(p.r - 1, lo - 1e-6);
            EXPECT_LE(p.r - 1, hi + 1e-6);
            EXPECT_NEAR(p.g - p.r, 1, 1e-5);  // the MS term, coverage 1
            EXPECT_NEAR(p.b - p.r, 2, 1e-5);
        }
}

TEST(Render, CoverageWeightsPartialPixels) {
    // A translucent quad covering part of the image: pixels straddling its edge get the
    // MS term times the fraction of their samples on it.
    auto s = HostScene::Build(ParseSceneString(
        Header(8, 30) + "Material \"subsurface\" \"rgb reflectance\" [0.5 0.5 0.5] \"float mfp\" 0.2 \"float eta\" 1.0\n"
                        "Shape \"trianglemesh\" \"point3 P\" [-3 -3 0 0.05 -3 0 0.05 3 0 -3 3 0] \"integer indices\" [0 1 2 0 2 3]\n",
        "cover.pbrt"));
    VplSet v = GenerateVpls(*s, Only(0, 0, 0));
    MultipleScatteringFn ms = [](std::span<const CameraSample> cs) { return std::vector<RGB>(cs.size(), RGB(1)); };
    RenderSettings rs;
    rs.spp = 16;
    RenderOutput out = RenderImage(*s, v, rs, ms);
    // eta = 1: no Fresnel reflection; pixel value = coverage in multiples of 1/16.
    bool partial = false;
    for (int y = 0; y < 8; ++y) {
        // pbrt's left-handed camera: looking down -z with +y up, image right is world -x.
        EXPECT_EQ(out.image.At(7, y).r, 1.f);
        EXPECT_EQ(out.image.At(0, y).r, 0.f);
        for (int x = 0; x < 8; ++x) {
            float c = out.image.At(x, y).r * 16;
            EXPECT_NEAR(c, std::round(c), 1e-4);
            partial |= c > 0.5f && c < 15.5f;
        }
    }
    EXPECT_TRUE(partial);
}

TEST(Render, DeterministicAcrossThreadsAndCropConsistent) {
    auto s = HostScene::Build(ParseSceneString(
        Header(16, 40) + "LightSource \"infinite\" \"rgb L\" [1 1 1]\n"
                         "LightSource \"point\" \"rgb I\" [3 3 3] \"point3 from\" [0 0 1]\n" + QuadZ0(2) +
            "Shape \"trianglemesh\" \"point3 P\" [0.2 -0.3 0.5 0.4 -0.3 0.5 0.4 -0.1 0.5] \"integer indices\" [0 1 2]\n",
        "det.pbrt"));
    VplOptions o = Only(64, 0, 200);
    o.seed = 3;
    VplSet v = GenerateVpls(*s, o);
    RenderSettings rs;
    rs.spp = 3;
    rs.seed = 11;
    rs.nthreads = 1;
    RenderOutput a = RenderImage(*s, v, rs, {});
    rs.nthreads = 2;
    RenderOutput b = RenderImage(*s, v, rs, {});
    EXPECT_EQ(a.image.pixels, b.image.pixels);
    // A crop renders the same pixels as the full image.
    SceneDescription d = ParseSceneString(
        Header(16, 40) + "LightSource \"infinite\" \"rgb L\" [1 1 1]\n"
                         "LightSource \"point\" \"rgb I\" [3 3 3] \"point3 from\" [0 0 1]\n" + QuadZ0(2) +
            "Shape \"trianglemesh\" \"point3 P\" [0.2 -0.3 0.5 0.4 -0.3 0.5 0.4 -0.1 0.5] \"integer indices\" [0 1 2]\n",
        "det.pbrt");
    HostSceneOptions ho;
    ho.cropWindow = std::array<float, 4>{0.25f, 0.75f, 0.5f, 1.f};
    auto sc = HostScene::Build(d, ho);
    ASSERT_EQ(sc->GetFilm().Width(), 8);
    ASSERT_EQ(sc->GetFilm().Height(), 8);
    int64_t lastDone = 0, lastTotal = 0;
    rs.progress = [&](const char *, int64_t done, int64_t total) { lastDone = done; lastTotal = total; };
    RenderOutput c = RenderImage(*sc, v, rs, {});
    EXPECT_EQ(lastDone, 8);
    EXPECT_EQ(lastTotal, 8);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) EXPECT_EQ(c.image.At(x, y), a.image.At(x + 4, y + 8)) << x << "," << y;
}

// Interleaved MRCS through the image loop: a pixel's samples share the light clusters (about
// `columns` rays per pixel, not per sample), its values stay close to every VPL at every sample,
// and the image does not depend on the thread count.
TEST(Render, InterleavedMrcsSharesClustersAcrossAPixelsSamples) {
    std::string scene = Header(24, 40) + "LightSource \"infinite\" \"rgb L\" [1 1 1]\n"
                        "LightSource \"point\" \"rgb I\" [3 3 3] \"point3 from\" [0 0 1]\n"
                        "Material \"diffuse\" \"rgb reflectance\" [0.7 0.6 0.5]\n" + QuadZ0(2) +
                        "Shape \"trianglemesh\" \"point3 P\" [0.2 -0.3 0.5 0.4 -0.3 0.5 0.4 -0.1 0.5] "
                        "\"integer indices\" [0 1 2]\n";
    auto s = HostScene::Build(ParseSceneString(scene, "mrcs.pbrt"));
    VplOptions o = Only(1024, 0, 300);
    o.seed = 5;
    VplSet v = GenerateVpls(*s, o);
    ASSERT_GT(v.vpls.size(), 1000u);
    MrcsOptions mo;
    mo.rows = 64;
    mo.columns = 64;
    RenderSettings rs;
    rs.spp = 8;
    rs.seed = 2;
    rs.bandRows = 24;
    RenderOutput exact = RenderImage(*s, v, rs, {});
    RenderOutput perSample = RenderImage(*s, v, rs, {}, MrcsDiffuseShading(*s, v.vpls, v.clampDistance, mo, false));
    rs.nthreads = 1;
    RenderOutput inter1 = RenderImage(*s, v, rs, {}, MrcsDiffuseShading(*s, v.vpls, v.clampDistance, mo, true));
    rs.nthreads = 2;
    RenderOutput inter2 = RenderImage(*s, v, rs, {}, MrcsDiffuseShading(*s, v.vpls, v.clampDistance, mo, true));
    EXPECT_EQ(inter1.image.pixels, inter2.image.pixels);
    auto rmse = [&](const RenderOutput &a) {
        double se = 0, mean = 0;
        for (size_t i = 0; i < a.image.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                double d = a.image.pixels[i][c] - exact.image.pixels[i][c];
                se += d * d;
                mean += exact.image.pixels[i][c];
            }
        return std::sqrt(se / mean / mean * double(3 * a.image.pixels.size()));
    };
    double ei = rmse(inter1), ep = rmse(perSample);
    const int64_t pixels = 24 * 24, reduced = int64_t(mo.rows) * int64_t(v.vpls.size());
    std::printf("[ render   ] MRCS vs exact, RMSE/mean: per sample %.4f (%.1f rays/sample), "
                "interleaved %.4f (%.1f rays/sample)\n", ep,
                double(perSample.counts.diffuseShadowRays) / double(perSample.counts.eyeRays), ei,
                double(inter1.counts.diffuseShadowRays) / double(inter1.counts.eyeRays));
    EXPECT_LT(ei, 1.5 * ep + 0.01);
    EXPECT_LE(inter1.counts.diffuseShadowRays, pixels * mo.columns + reduced);
    EXPECT_GT(perSample.counts.diffuseShadowRays, 4 * inter1.counts.diffuseShadowRays);
    EXPECT_EQ(inter1.counts.diffusePoints, exact.counts.diffusePoints);
}

TEST(Render, RejectsBadSettingsAndCallbackResults) {
    auto s = HostScene::Build(ParseSceneString(
        Header(4, 40) + "Material \"subsurface\" \"rgb reflectance\" [0.5 0.5 0.5]\n" + QuadZ0(3), "bad.pbrt"));
    VplSet v = GenerateVpls(*s, Only(0, 0, 0));
    RenderSettings rs;
    rs.spp = -1;
    EXPECT_THROW(RenderImage(*s, v, rs, {}), std::invalid_argument);
    rs.spp = 1;
    MultipleScatteringFn wrong = [](std::span<const CameraSample>) { return std::vector<RGB>(1); };
    EXPECT_THROW(RenderImage(*s, v, rs, wrong), std::runtime_error);
    MultipleScatteringFn nan = [](std::span<const CameraSample> cs) { return std::vector<RGB>(cs.size(), RGB(NAN)); };
    RenderOutput out = RenderImage(*s, v, rs, nan);
    EXPECT_EQ(out.counts.nonfinite, 16);
    EXPECT_EQ(out.image.At(0, 0), RGB(0));
}

// ---- HostScene: materials, translucent objects, instancing ----

TEST(HostScene, InstancedTranslucentObjectsAreSeparateWorldSpaceMeshes) {
    auto s = HostScene::Build(ParseSceneString(
        Header(8, 40) + R"(ObjectBegin "statue"
Material "subsurface" "string name" "Marble" "float scale" 2
Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0] "integer indices" [0 1 2]
ObjectEnd
AttributeBegin
Translate 5 0 0
ObjectInstance "statue"
AttributeEnd
AttributeBegin
Translate -5 0 0
ReverseOrientation
ObjectInstance "statue"
AttributeEnd
AttributeBegin
ReverseOrientation
Material "subsurface" "rgb reflectance" [0.5 0.5 0.5] "float mfp" 1
Shape "trianglemesh" "point3 P" [0 0 -1 1 0 -1 0 1 -1] "integer indices" [0 1 2]
AttributeEnd
)",
        "inst.pbrt"));
    ASSERT_EQ(s->Objects().size(), 3u);
    ASSERT_EQ(s->Media().size(), 2u);
    // Marble at scale 2: the table's coefficients doubled (1/scene-unit).
    std::optional<MeasuredMedium> marble = FindMeasuredMedium("Marble");
    ASSERT_TRUE(marble);
    const SubsurfaceParameters &mp = s->Materials().mediumParameters[0];
    EXPECT_NEAR(mp.sigma_a.r, 2 * marble->sigma_a.r, 1e-6);
    EXPECT_NEAR(mp.sigma_s_prime.g, 2 * marble->sigma_s_prime.g, 1e-5);
    EXPECT_FLOAT_EQ(s->Media()[0].Eta(), 1.33f);  // pbrt-v4's default eta, also for "name"
    // World-space copies, translated per instance; the reversed shape's triangle is reordered
    // so that Cross(p1 - p0, p2 - p0) points out of the medium (-z).
    std::set<uint32_t> media;
    for (const TranslucentObject &o : s->Objects()) media.insert(o.medium);
    EXPECT_EQ(media.size(), 2u);
    int found = 0;
    for (const TranslucentObject &o : s->Objects()) {
        const auto &P = o.mesh.positions;
        const auto &I = o.mesh.indices;
        Vec3f c = Cross(P[I[1]] - P[I[0]], P[I[2]] - P[I[0]]);
        if (P[0].z == -1) {
            EXPECT_LT(c.z, 0);
            ++found;
        } else {
            EXPECT_NEAR(std::abs(P[0].x), 5, 1e-6);
        }
    }
    EXPECT_EQ(found, 1);
    // Eye-ray hits map to the right object.
    SurfaceHit h;
    ASSERT_TRUE(s->Geometry().Intersect(Ray{{5.2f, 0.2f, 3}, {0, 0, -1}}, &h));
    int a = s->ObjectIndex(h);
    ASSERT_TRUE(s->Geometry().Intersect(Ray{{-4.8f, 0.2f, 3}, {0, 0, -1}}, &h));
    int b = s->ObjectIndex(h);
    EXPECT_GE(a, 0);
    EXPECT_GE(b, 0);
    EXPECT_NE(a, b);
    EXPECT_NEAR(s->Objects()[size_t(a)].mesh.positions[0].x, 5, 1e-6);
    EXPECT_GT(h.ng.z, 0);  // ReverseOrientation applies to Shapes, not to ObjectInstance (pbrt-v4)
    // SceneInput for libdms.
    std::vector<CameraSample> cs(1);
    SceneInput in = s->MakeSceneInput({}, cs);
    EXPECT_EQ(in.objects.size(), 3u);
    EXPECT_EQ(in.media.size(), 2u);
    EXPECT_EQ(in.cameraSamples.size(), 1u);
    EXPECT_NE(in.visibility, nullptr);
    EXPECT_NE(in.frustum, nullptr);
    EXPECT_FLOAT_EQ(in.sceneRadius, s->SceneRadius());
}

TEST(HostScene, MaterialsInterfaceNamedAndRefused) {
    auto s = HostScene::Build(ParseSceneString(
        Header(8, 40) + R"(MakeNamedMaterial "wall" "string type" "diffuse" "rgb reflectance" [0.1 0.2 0.3]
NamedMaterial "wall"
Shape "trianglemesh" "point3 P" [-1 -1 0 1 -1 0 0 1 0] "integer indices" [0 1 2]
Material "interface"
Shape "trianglemesh" "point3 P" [-1 -1 1 1 -1 1 0 1 1] "integer indices" [0 1 2]
)",
        "mat.pbrt"));
    SurfaceHit h;
    ASSERT_TRUE(s->Geometry().Intersect(Ray{{0, 0, 3}, {0, 0, -1}}, &h));  // through the interface
    EXPECT_NEAR(h.p.z, 0, 1e-6);
    EXPECT_EQ(s->MaterialOf(h).reflectance, RGB(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(s->Geometry().TriangleCount(), 1);
    auto expectError = [](const std::string &world, const std::string &needle) {
        try {
            HostScene::Build(ParseSceneString(Header(8, 40) + world, "bad.pbrt"));
            ADD_FAILURE() << "no error for: " << world;
        } catch (const SceneError &e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    const std::string tri = "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"integer indices\" [0 1 2]\n";
    expectError("Material \"dielectric\"\n" + tri, "dielectric");
    expectError("Material \"conductor\"\n" + tri, "conductor");
    expectError("NamedMaterial \"nope\"\n" + tri, "nope");
    expectError("Material \"subsurface\" \"string name\" \"Unobtainium\"\n" + tri, "Unobtainium");
    expectError("Material \"subsurface\" \"float rougness\" 0.2\n" + tri, "rougness");  // misspelt
    expectError("Material \"subsurface\" \"string profile\" \"missing-profile.json\"\n" + tri, "missing-profile");
    expectError("Material \"diffuse\" \"float sigma\" 3\n" + tri, "sigma");  // unused parameter
    expectError("ObjectBegin \"o\"\nAreaLightSource \"diffuse\"\n" + tri + "ObjectEnd\nObjectInstance \"o\"\n", "area light");
}

namespace {
/// An axis-aligned box [lo, hi] as a closed triangle mesh, counter-clockwise seen from outside.
std::string Box(Vec3f lo, Vec3f hi) {
    auto f = [](float v) { return std::to_string(v); };
    std::string P;
    for (int k = 0; k < 8; ++k)
        P += f(k & 1 ? hi.x : lo.x) + " " + f(k & 2 ? hi.y : lo.y) + " " + f(k & 4 ? hi.z : lo.z) + " ";
    // vertices: bit 0 = x, bit 1 = y, bit 2 = z
    return "Shape \"trianglemesh\" \"point3 P\" [" + P +
           "] \"integer indices\" [0 2 3 0 3 1  4 5 7 4 7 6  0 1 5 0 5 4  2 6 7 2 7 3  0 4 6 0 6 2  1 3 7 1 7 5]\n";
}
}  // namespace

TEST(HostScene, ExitQueriesFindTheBoundaryAndOcclusionBeyond) {
    // A translucent box [-1, 1]^3, an opaque quad above it at y = 3 covering x > 0.
    auto s = HostScene::Build(ParseSceneString(
        Header(4, 30) + "AttributeBegin\nMaterial \"subsurface\" \"rgb sigma_a\" [0.1 0.1 0.1] \"rgb sigma_s\" [1 1 1] \"float g\" 0.5\n" +
            Box({-1, -1, -1}, {1, 1, 1}) + "AttributeEnd\n"
            "Shape \"trianglemesh\" \"point3 P\" [0 3 -5  5 3 -5  5 3 5  0 3 5] \"integer indices\" [0 1 2 0 2 3]\n",
        "exit.pbrt"));
    const EmbreeVisibility &vis = s->VisibilityService();
    ASSERT_TRUE(vis.SupportsExitQueries());
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<ExitRay> rays = {
        {Vec3f(-0.5f, 0.2f, 0), Vec3f(0, 1, 0), 0, inf, 0},   // exits the top, unblocked
        {Vec3f(0.5f, 0.2f, 0), Vec3f(0, 1, 0), 0, inf, 0},    // exits the top, blocked above
        {Vec3f(0.5f, 0.2f, 0), Vec3f(0, 1, 0), 0, 2.5f, 0},   // light below the quad: visible
        {Vec3f(0.5f, 0.2f, 0), Vec3f(0, 1, 0), 0, 0, 0},      // boundary only
        {Vec3f(0, 0, 0.25f), Vec3f(0, 0, -1), 0, inf, 0},     // exits the back
        {Vec3f(2, 2.5f, 0), Vec3f(0, 1, 0), 0, inf, 0},       // starts outside: hits the quad
        {Vec3f(0, 0, 0), Vec3f(1, 0, 0), 0, inf, 1},          // wrong object index
    };
    std::vector<ExitHit> hits(rays.size());
    const int64_t before = vis.RayCount();
    vis.Exit(rays, hits);
    EXPECT_GT(vis.RayCount(), before);
    auto near = [](float a, float b) { return std::abs(a - b) < 1e-4f; };
    EXPECT_TRUE(hits[0].exited && near(hits[0].t, 0.8f) && !hits[0].occluded);
    EXPECT_TRUE(near(hits[0].n.y, 1));
    EXPECT_TRUE(hits[1].exited && hits[1].occluded);
    EXPECT_TRUE(hits[2].exited && !hits[2].occluded);
    EXPECT_TRUE(hits[3].exited && !hits[3].occluded);
    EXPECT_TRUE(hits[4].exited && near(hits[4].t, 1.25f) && near(hits[4].n.z, -1));
    EXPECT_FALSE(hits[5].exited);
    EXPECT_TRUE(near(hits[5].t, 0.5f));
    EXPECT_FALSE(hits[6].exited);
    // The material's unreduced coefficients reach the medium.
    const ScatteringCoefficients *sc = s->Media()[0].Scattering();
    ASSERT_NE(sc, nullptr);
    EXPECT_FLOAT_EQ(sc->g, 0.5f);
    EXPECT_FLOAT_EQ(sc->sigma_s.r, 1.f);
}

TEST(Render, SlabSingleScatteringThroughTheHostMatchesClosedForm) {
    // The issue's slab (sigma_a 0.05, sigma_s 1 /mm, g 0, eta 1.3, 60 x 60 x 20 mm) under a
    // uniform sky of radiance 1, seen from above through the whole host (Embree exit queries,
    // material coefficients, environment VPLs, image loop): the single-scattering term alone
    // must equal the half-space closed form (test_single_scattering.cpp derives it: 0.07089 for
    // eta 1.3, albedo 1/1.05, view at normal incidence; the view is within 3 degrees of it).
    auto s = HostScene::Build(ParseSceneString(
        "LookAt 0 100 0  0 0 0  0 0 -1\nCamera \"perspective\" \"float fov\" 6\n"
        "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n"
        "Sampler \"zsobol\" \"integer pixelsamples\" 1\nWorldBegin\n"
        "LightSource \"infinite\" \"rgb L\" [1 1 1]\n"
        "Material \"subsurface\" \"rgb sigma_a\" [0.05 0.05 0.05] \"rgb sigma_s\" [1 1 1] \"float g\" 0 \"float eta\" 1.3\n" +
            Box({-30, -20, -30}, {30, 0, 30}),
        "slab.pbrt"));
    VplSet v = GenerateVpls(*s, Only(4096, 0, 0));
    CommonOptions common;
    Stats stats;
    MultipleScatteringFn ms = [&](std::span<const CameraSample> cs) {
        Result r = RenderSingleScattering(s->MakeSceneInput(v.vpls, cs), common);
        stats = r.stats;
        return r.radiance;
    };
    RenderSettings rs;
    RenderOutput out = RenderImage(*s, v, rs, ms);
    const double F = FrDielectric(1.0, 1.3);  // the mirror term (the sky, radiance 1)
    double mean = 0;
    for (const RGB &p : out.image.pixels) mean += p.g - F;
    mean /= double(out.image.pixels.size());
    double var = 0;
    for (const RGB &p : out.image.pixels) var += (p.g - F - mean) * (p.g - F - mean);
    const double relStd = std::sqrt(var / double(out.image.pixels.size())) / mean;
    EXPECT_NEAR(mean / 0.07089, 1, 0.01) << mean;
    // The light selection follows the flat-boundary response, so the estimate is nearly
    // noise-free on a flat surface under a sky (measured 0.9% per pixel with 16 connections).
    EXPECT_LT(relStd, 0.02);
    RecordProperty("slab_single_scattering_pixel_std", std::to_string(relStd));
    EXPECT_EQ(stats.counts.singleScatteringSkipped, 0);
    EXPECT_EQ(stats.counts.singleScatteringQueries, 256 * (1 + common.singleScatteringSamples));
    RecordProperty("slab_single_scattering", std::to_string(mean));
}

TEST(Render, ThinTranslucentSlabTransmitsTheUnscatteredBackground) {
    // A 0.3-thick slab (sigma_t 2.001 + 1 + 0.5 per channel, almost no scattering) seen head-on
    // in front of a bright quad emitter, under a dim sky; the multiple-scattering callback
    // returns 0. A centre pixel is the mirror image of the sky, F(1) L_sky, plus the emitter
    // seen through the slab, (1 - F(1))^2 exp(-sigma_t h) L_e (normal incidence in and out).
    // transmission = false: the mirror term alone. A thick slab (h = 30) transmits nothing.
    const double eta = 1.4, Ls = 0.1, Le = 3;
    for (double h : {0.3, 30.0}) {
        auto s = HostScene::Build(ParseSceneString(
            "LookAt 0 0 10  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 2\n"
            "Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\n"
            "Sampler \"zsobol\" \"integer pixelsamples\" 4\nPixelFilter \"box\"\nWorldBegin\n"
            "LightSource \"infinite\" \"rgb L\" [0.1 0.1 0.1]\n"
            "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [3 3 3]\n"
            "Shape \"trianglemesh\" \"point3 P\" [-50 -50 -40  50 -50 -40  50 50 -40  -50 50 -40] "
            "\"integer indices\" [0 1 2 0 2 3]\nAttributeEnd\n"
            "Material \"subsurface\" \"rgb sigma_a\" [2 1 0.5] \"rgb sigma_s\" [0.001 0.001 0.001] "
            "\"float g\" 0 \"float eta\" 1.4\n" +
                Box({-20, -20, float(-h)}, {20, 20, 0}),
            "thin.pbrt"));
        VplSet v = GenerateVpls(*s, Only(0, 0, 0));
        MultipleScatteringFn ms = [](std::span<const CameraSample> cs) { return std::vector<RGB>(cs.size()); };
        const double F = FrDielectric(1.0, eta);
        const double sigmaT[3] = {2.001, 1.001, 0.501};
        for (bool on : {true, false}) {
            RenderSettings rs;
            rs.transmission = on;
            RenderOutput out = RenderImage(*s, v, rs, ms);
            for (int c = 0; c < 3; ++c) {
                double want = F * Ls + (on ? (1 - F) * (1 - F) * std::exp(-sigmaT[c] * h) * Le : 0.0);
                // The view is within 0.1 degrees of normal incidence; at h = 30 the 1e-7 that
                // passes continues by Russian roulette (transmittance < 1%).
                EXPECT_NEAR(out.image.At(4, 4)[c], want, 2e-4 * want + 1e-6) << "h " << h << " on " << on << " c " << c;
            }
            EXPECT_EQ(out.counts.transmissionRays > 0, on);
        }
    }
}

TEST(Render, UnscatteredLightCrossesTwoTranslucentObjectsInARow) {
    // Two 0.3-thick slabs (as ThinTranslucentSlabTransmitsTheUnscatteredBackground) one behind
    // the other with air between, in front of a bright quad emitter: the eye ray leaves the
    // first slab and meets the second (the two walls of a thin shell, a cup). The host follows
    // the chain (render.cpp, kMaxSpecularDepth), so a centre pixel is
    //   F Ls + T1 F T1 Ls + T1 T2 Le,   T_i = (1 - F)^2 exp(-sigma_t h)
    // (mirror of the sky; the second slab's mirror seen back through the first; the emitter
    // through both; terms of order F^2 are below the tolerance). A one-bounce chain, which saw
    // the second slab as black, gives F Ls alone: the test fails by a factor ~100.
    const double eta = 1.4, Ls = 0.1, Le = 3, h = 0.3;
    auto s = HostScene::Build(ParseSceneString(
        "LookAt 0 0 10  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 2\n"
        "Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\n"
        "Sampler \"zsobol\" \"integer pixelsamples\" 4\nPixelFilter \"box\"\nWorldBegin\n"
        "LightSource \"infinite\" \"rgb L\" [0.1 0.1 0.1]\n"
        "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [3 3 3]\n"
        "Shape \"trianglemesh\" \"point3 P\" [-50 -50 -40  50 -50 -40  50 50 -40  -50 50 -40] "
        "\"integer indices\" [0 1 2 0 2 3]\nAttributeEnd\n"
        "Material \"subsurface\" \"rgb sigma_a\" [2 1 0.5] \"rgb sigma_s\" [0.001 0.001 0.001] "
        "\"float g\" 0 \"float eta\" 1.4\n" +
            Box({-20, -20, float(-h)}, {20, 20, 0}) + Box({-20, -20, float(-2 - h)}, {20, 20, -2}),
        "two_slabs.pbrt"));
    ASSERT_EQ(s->Objects().size(), 2u);
    VplSet v = GenerateVpls(*s, Only(0, 0, 0));
    MultipleScatteringFn ms = [](std::span<const CameraSample> cs) { return std::vector<RGB>(cs.size()); };
    const double F = FrDielectric(1.0, eta);
    const double sigmaT[3] = {2.001, 1.001, 0.501};
    RenderSettings rs;
    RenderOutput out = RenderImage(*s, v, rs, ms);
    for (int c = 0; c < 3; ++c) {
        const double T = (1 - F) * (1 - F) * std::exp(-sigmaT[c] * h);
        const double want = F * Ls + T * F * T * Ls + T * T * Le;
        EXPECT_NEAR(out.image.At(4, 4)[c], want, 1e-3 * want) << "c " << c;
    }
}

// Spatially varying media (issue 15): a subsurface sphere whose "reflectance" is a two-albedo
// checkerboard (pbrt-v4's textured reflectance + mfp, as in pbrt-v4-scenes' head). The host gives
// every camera sample the medium inverted from the albedo at its point, libdms evaluates the
// profile from the exit point's medium (as pbrt-v4, Cycles and RenderMan do) and keeps its bounds
// over the media of each cluster. Checked against numbers produced independently of the
// approximations: the exact reference method on the same scene, and reference renders of the
// same sphere with each albedo as a constant (away from the checker boundary the textured sphere
// must show exactly those).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <dms/multiple_scattering.h>
#include <dms/reference.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/materials.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/render_job.h>

#include "render_job.h"

namespace fs = std::filesystem;

namespace {

// The sphere's uv is pbrt-v4's (phi / 2pi, 1 - theta / pi); with uscale 2 the checkerboard is
// tex1 where phi < pi (object y > 0: the upper half of the image) and tex2 below. The albedos
// are points of the host's quantisation grid (powers of 2^(1/64), materials.h QuantizeAlbedo),
// so that the uniform spheres have exactly the media of the halves.
std::string Scene(const std::string &reflectance) {
    return R"(LookAt 0 0 3   0 0 0   0 1 0
Camera "perspective" "float fov" [ 22 ]
Film "rgb" "integer xresolution" [ 40 ] "integer yresolution" [ 40 ]
Sampler "zsobol" "integer pixelsamples" [ 1 ]
Integrator "dms" "integer envvpls" [ 64 ] "integer areavpls" [ 0 ] "integer indirectvpls" [ 0 ]
  "bool translucentlight" [ false ] "integer surfacesamples" [ 4000 ]
WorldBegin
LightSource "infinite" "rgb L" [ 0.5 0.5 0.5 ]
LightSource "distant" "point3 from" [ 1 2 3 ] "point3 to" [ 0 0 0 ] "rgb L" [ 2 2 2 ]
Texture "checks" "spectrum" "checkerboard" "float uscale" [ 2 ] "float vscale" [ 1 ]
  "rgb tex1" [ 0.5 0.70710678 0.84089642 ] "rgb tex2" [ 0.125 0.1767767 0.25 ]
Material "subsurface" )" + reflectance + R"( "rgb mfp" [ 0.05 0.04 0.03 ] "float eta" [ 1.33 ]
Shape "sphere" "float radius" [ 0.5 ]
)";
}

struct Renders {
    fs::path dir;
    Renders() {
        dir = fs::temp_directory_path() / ("dms_spatial_" + std::to_string(::getpid()));
        fs::create_directories(dir);
        std::ofstream(dir / "tex.pbrt") << Scene(R"("texture reflectance" "checks")");
        std::ofstream(dir / "bright.pbrt") << Scene(R"("rgb reflectance" [ 0.5 0.70710678 0.84089642 ])");
        std::ofstream(dir / "dark.pbrt") << Scene(R"("rgb reflectance" [ 0.125 0.1767767 0.25 ])");
    }
    ~Renders() { fs::remove_all(dir); }
    dms::pbrt::Image Render(const std::string &scene, const std::string &method,
                            std::vector<std::pair<std::string, std::string>> sets = {}) const {
        const std::string out = (dir / (scene + method + std::to_string(sets.size()) + ".exr")).string();
        return dms_test::RenderSceneFile((dir / (scene + ".pbrt")).string(), method, out, 3,
                                         std::move(sets));
    }
};

/// Pixels on the sphere two or more rows away from the checker boundary (image row 20), upper
/// (tex1) or lower (tex2) half.
std::vector<size_t> HalfPixels(const dms::pbrt::Image &img, bool upper) {
    std::vector<size_t> out;
    for (int y = 0; y < img.height; ++y) {
        if (upper ? y > 17 : y < 22) continue;
        for (int x = 0; x < img.width; ++x) {
            const float dx = float(x) + 0.5f - 20.f, dy = float(y) + 0.5f - 20.f;
            if (dx * dx + dy * dy < 15.f * 15.f) out.push_back(size_t(y) * size_t(img.width) + size_t(x));
        }
    }
    return out;
}

double Mean(const dms::pbrt::Image &img, const std::vector<size_t> &px) {
    double s = 0;
    for (size_t i : px) s += img.pixels[i].r + img.pixels[i].g + img.pixels[i].b;
    return s / double(px.size());
}

/// Largest relative difference over `px` (per channel, against b, floor 1e-3).
double MaxRel(const dms::pbrt::Image &a, const dms::pbrt::Image &b, const std::vector<size_t> &px) {
    double m = 0;
    for (size_t i : px)
        for (int c = 0; c < 3; ++c)
            m = std::max(m, std::abs(double(a.pixels[i][c]) - b.pixels[i][c]) / std::max(double(b.pixels[i][c]), 1e-3));
    return m;
}
/// Mean relative difference over `px` of the channel sums.
double MeanRel(const dms::pbrt::Image &a, const dms::pbrt::Image &b, const std::vector<size_t> &px) {
    double s = 0;
    for (size_t i : px) {
        const double va = a.pixels[i].r + a.pixels[i].g + a.pixels[i].b;
        const double vb = b.pixels[i].r + b.pixels[i].g + b.pixels[i].b;
        s += std::abs(va - vb) / std::max(vb, 1e-3);
    }
    return s / double(px.size());
}

TEST(SpatialMedia, QuantizedAlbedoIsWithinHalfAStepAndKeysDiffer) {
    for (float a : {0.001f, 0.01f, 0.2f, 0.5f, 0.77f, 1.f}) {
        dms::pbrt::QuantizedAlbedo q = dms::pbrt::QuantizeAlbedo(dms::RGB(a, a, a));
        EXPECT_LE(std::abs(q.albedo.r - a) / a, std::exp2(1.0 / 128) - 1 + 1e-6) << a;
        EXPECT_EQ(q.albedo.r, q.albedo.g);
    }
    EXPECT_EQ(dms::pbrt::QuantizeAlbedo(dms::RGB(0.f)).key, 0u);
    EXPECT_EQ(dms::pbrt::QuantizeAlbedo(dms::RGB(0.f)).albedo.r, 0.f);
    EXPECT_NE(dms::pbrt::QuantizeAlbedo(dms::RGB(0.5f, 0.2f, 0.2f)).key,
              dms::pbrt::QuantizeAlbedo(dms::RGB(0.2f, 0.5f, 0.2f)).key);
}

TEST(SpatialMedia, CheckerboardSphereGetsTwoMediaPerCameraSample) {
    Renders r;
    dms::pbrt::SceneDescription desc = dms::pbrt::ParseSceneFile((r.dir / "tex.pbrt").string());
    auto scene = dms::pbrt::HostScene::Build(desc);
    ASSERT_EQ(scene->Objects().size(), 1u);
    const uint32_t objectMedium = scene->Objects()[0].medium;
    // Two hits, above and below the equator.
    for (float y : {0.25f, -0.25f}) {
        dms::pbrt::Ray ray{dms::Vec3f(0.f, y, 3.f), dms::Normalize(dms::Vec3f(0.f, y, 0.f) - dms::Vec3f(0.f, y, 3.f)), 0.f, INFINITY};
        dms::pbrt::SurfaceHit hit;
        ASSERT_TRUE(scene->Geometry().Intersect(ray, &hit));
        const uint32_t m = scene->CameraMedium(hit);
        EXPECT_NE(m, dms::kObjectMedium);
        EXPECT_NE(m, objectMedium);
    }
    EXPECT_EQ(scene->SpatialMediaCount(), 2u);
    std::vector<dms::CameraSample> none;
    dms::SceneInput in = scene->MakeSceneInput({}, none);
    ASSERT_EQ(in.media.size(), scene->Materials().media.size() + 2);
    // The bright medium reflects more than the dark one, channel by channel, as the albedos.
    const dms::RGB bright = in.media[in.media.size() - 2].TotalReflectance();
    const dms::RGB dark = in.media[in.media.size() - 1].TotalReflectance();
    EXPECT_GT(bright.r, 3 * dark.r);
    EXPECT_GT(bright.b, dark.b);
}

TEST(SpatialMedia, TwoAlbedoSphereMatchesTheReferenceAndEachHalfItsUniformMedium) {
    Renders r;
    const dms::pbrt::Image ref = r.Render("tex", "reference");
    const dms::pbrt::Image bright = r.Render("bright", "reference");
    const dms::pbrt::Image dark = r.Render("dark", "reference");
    const std::vector<size_t> up = HalfPixels(ref, true), down = HalfPixels(ref, false);
    ASSERT_GT(up.size(), 100u);
    ASSERT_GT(down.size(), 100u);
    // Away from the boundary each half is the uniform sphere of its albedo: the profile is
    // the exit point's, the irradiance of the surface samples does not depend on the medium.
    const double upRel = MaxRel(ref, bright, up), downRel = MaxRel(ref, dark, down);
    std::printf("textured vs uniform (reference): upper %.2e, lower %.2e; brightness upper %.4f lower %.4f "
                "(uniform bright %.4f, dark %.4f)\n",
                upRel, downRel, Mean(ref, up), Mean(ref, down), Mean(bright, up), Mean(dark, down));
    EXPECT_LT(upRel, 1e-4);
    EXPECT_LT(downRel, 1e-4);
    // ... and the halves differ as their media do (not the mean albedo's medium everywhere).
    EXPECT_GT(Mean(ref, up), 2.0 * Mean(ref, down));
    EXPECT_GT(Mean(bright, down), 2.0 * Mean(ref, down));

    // The methods on the textured sphere against the reference on the same samples.
    std::vector<size_t> sphere = up;
    sphere.insert(sphere.end(), down.begin(), down.end());
    const dms::pbrt::Image dmsExact =
        r.Render("tex", "dms", {{"epsilon", "0"}, {"delta", "0"}, {"exactlights", "true"}});
    const dms::pbrt::Image jbExact = r.Render("tex", "jb", {{"maxerror", "0"}, {"exactlights", "true"}});
    EXPECT_LT(MaxRel(dmsExact, ref, sphere), 1e-4);
    EXPECT_LT(MaxRel(jbExact, ref, sphere), 1e-4);
    // Default settings: the approximations (culling, selective reconstruction, the Eq. 4 and
    // solid-angle cuts) stay small on both halves, which they would not if a bound ignored the
    // dark medium. (Arbree is left out: on this scene its default cut costs ~40 s.)
    const dms::pbrt::Image dmsDefault = r.Render("tex", "dms");
    const dms::pbrt::Image jbDefault = r.Render("tex", "jb");
    for (auto [name, img] : {std::pair{"dms", &dmsDefault}, std::pair{"jb", &jbDefault}}) {
        const double meanUp = MeanRel(*img, ref, up), meanDown = MeanRel(*img, ref, down);
        std::printf("%s default vs reference: mean rel upper %.4f lower %.4f, max rel %.4f\n", name,
                    meanUp, meanDown, MaxRel(*img, ref, sphere));
        EXPECT_LT(meanUp, 0.02) << name;
        EXPECT_LT(meanDown, 0.02) << name;
        EXPECT_LT(MaxRel(*img, ref, sphere), 0.1) << name;
    }
}

}  // namespace

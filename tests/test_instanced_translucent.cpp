// Several translucent objects through the host (issue 13): two instances of one translucent
// object (ObjectBegin / ObjectInstance) and a sphere of another medium close to them render,
// every instance is lit, and every method matches the reference method on the same samples.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <dms_pbrt/image.h>
#include <dms_pbrt/render_job.h>

#include "render_job.h"

namespace fs = std::filesystem;

namespace {

const char *kScene = R"(LookAt 0 3 6   0 0.4 0   0 1 0
Camera "perspective" "float fov" [ 30 ]
Film "rgb" "integer xresolution" [ 48 ] "integer yresolution" [ 32 ]
Sampler "zsobol" "integer pixelsamples" [ 1 ]
Integrator "dms" "integer envvpls" [ 32 ] "integer areavpls" [ 8 ] "integer indirectvpls" [ 8 ]
  "integer surfacesamples" [ 300 ]
WorldBegin
LightSource "infinite" "rgb L" [ 0.4 0.4 0.5 ]
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 10 10 10 ]
  Shape "trianglemesh" "point3 P" [ -0.5 4 -0.5  0.5 4 -0.5  0.5 4 0.5  -0.5 4 0.5 ]
    "integer indices" [ 0 1 2 0 2 3 ]
AttributeEnd
Material "diffuse" "rgb reflectance" [ 0.5 0.5 0.5 ]
Shape "trianglemesh" "point3 P" [ -5 0 -5  -5 0 5  5 0 5  5 0 -5 ] "integer indices" [ 0 1 2 0 2 3 ]
ObjectBegin "ball"
  Material "subsurface" "string name" [ "Marble" ] "float scale" [ 10 ]
  Shape "sphere" "float radius" [ 0.5 ]
ObjectEnd
AttributeBegin
  Translate -1.02 0.5 0
  ObjectInstance "ball"
AttributeEnd
AttributeBegin
  Translate 0 0.5 0
  ObjectInstance "ball"
AttributeEnd
AttributeBegin
  Translate 1.02 0.5 0
  Material "subsurface" "string name" [ "Skin1" ] "float scale" [ 10 ]
  Shape "sphere" "float radius" [ 0.5 ]
AttributeEnd
)";

dms::pbrt::Image Render(const fs::path &dir, const std::string &method,
                        std::vector<std::pair<std::string, std::string>> sets) {
    const std::string out = (dir / (method + std::to_string(sets.size()) + ".exr")).string();
    return dms_test::RenderSceneFile((dir / "scene.pbrt").string(), method, out, 5, std::move(sets));
}

TEST(InstancedTranslucent, InstancesAndTwoMediaRenderAndMatchTheReference) {
    const fs::path dir = fs::temp_directory_path() / ("dms_instanced_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "scene.pbrt") << kScene;
    const dms::pbrt::Image ref = Render(dir, "reference", {});
    const dms::pbrt::Image dms0 =
        Render(dir, "dms", {{"epsilon", "0"}, {"delta", "0"}, {"exactlights", "true"}});
    const dms::pbrt::Image arb = Render(dir, "arbree", {{"relerror", "0"}, {"maxcut", "1000000000"}});
    const dms::pbrt::Image jb = Render(dir, "jb", {{"maxerror", "0"}, {"exactlights", "true"}});
    // The three balls sit on the image's centre row: left instance, right instance, Skin1.
    const int y = ref.height / 2 + 2;
    for (int x : {ref.width / 2 - 9, ref.width / 2, ref.width / 2 + 9}) {
        const dms::RGB v = ref.At(x, y);
        EXPECT_GT(v.g, 0.01f) << "pixel " << x << "," << y;
    }
    for (const dms::pbrt::Image *img : {&dms0, &arb, &jb}) {
        double maxRel = 0;
        for (size_t i = 0; i < ref.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                const double r = ref.pixels[i][c];
                maxRel = std::max(maxRel, std::abs(img->pixels[i][c] - r) / std::max(r, 1e-3));
            }
        EXPECT_LT(maxRel, 1e-4);
    }
    fs::remove_all(dir);
}

}  // namespace

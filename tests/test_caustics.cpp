// The caustic photon map (caustics.h) against closed forms: the Fresnel mirror image of a point
// light in a flat translucent ceiling (albedo ~0, opaque by absorption), the unscattered
// transmission of a thin absorbing slab under a distant light (power and irradiance, with the
// internal reflections' series), the kd-tree estimate against a brute-force sum, and the
// integrator's switch.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <dms/diffusion/fresnel.h>
#include <dms_pbrt/caustics.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/integrator.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/render.h>
#include <dms_pbrt/vpls.h>

using namespace dms;
using namespace dms::pbrt;

namespace {
constexpr double kPi = std::numbers::pi;

std::string Box(Vec3f lo, Vec3f hi) {
    auto f = [](float v) { return std::to_string(v); };
    std::string P;
    for (int k = 0; k < 8; ++k)
        P += f(k & 1 ? hi.x : lo.x) + " " + f(k & 2 ? hi.y : lo.y) + " " + f(k & 4 ? hi.z : lo.z) + " ";
    return "Shape \"trianglemesh\" \"point3 P\" [" + P +
           "] \"integer indices\" [0 2 3 0 3 1  4 5 7 4 7 6  0 1 5 0 5 4  2 6 7 2 7 3  0 4 6 0 6 2  1 3 7 1 7 5]\n";
}

const char *kHeader = R"(LookAt 0 8 8  0 0 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" 16 "integer yresolution" 16
)";
const char *kFloor = R"(Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-10 0 -10  10 0 -10  10 0 10  -10 0 10] "integer indices" [0 2 1 0 3 2]
)";

std::unique_ptr<HostScene> Build(const std::string &world, const std::string &integrator = "") {
    return HostScene::Build(ParseSceneString(std::string(kHeader) + integrator + "\nWorldBegin\n" + world, "caustics.pbrt"));
}

/// An absorbing medium (albedo ~0: no diffusion to speak of) with extinction st per unit.
std::string Absorbing(float st, float eta) {
    std::string a = std::to_string(st);
    return "Material \"subsurface\" \"rgb sigma_a\" [" + a + " " + a + " " + a +
           "] \"rgb sigma_s\" [1e-5 1e-5 1e-5] \"float scale\" 1 \"float eta\" " + std::to_string(eta) + "\n";
}
}  // namespace

TEST(Caustics, FloorUnderTranslucentCeilingSeesTheFresnelMirrorImageOfAPointLight) {
    // Ceiling y in [2, 2.5] (opaque by absorption: exp(-200) unscattered), point light at y = 1:
    // the floor's caustic is the light's image at y = 3, dimmed by F(theta):
    // E(a) = F(cos) I cos / d^2, d^2 = a^2 + 9, cos = 3 / d (the same angle at ceiling and floor).
    const float I = 10, eta = 1.33f;
    auto s = Build(std::string("LightSource \"point\" \"rgb I\" [10 10 10] \"point3 from\" [0 1 0]\n") + kFloor +
                   "AttributeBegin\n" + Absorbing(400, eta) + Box({-8, 2, -8}, {8, 2.5f, 8}) + "AttributeEnd\n");
    CausticOptions o;
    o.photons = 300000;
    o.knn = 2000;
    o.maxRadius = 0.1f;
    CausticMap map = CausticMap::Build(*s, o);
    ASSERT_GE(map.Size(), 300000u);
    // Every photon that reaches the ceiling's underside (half of them, uniform sphere) is stored.
    double stored = map.storedPower.g, emitted = 4 * kPi * I;
    // Power: the integral of F over the ceiling's solid angle from the light, numerically.
    double expect = 0;
    const int n = 400;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {  // the ceiling's underside [-8, 8]^2 at height 1 above the light
            double x = -8 + 16 * (i + 0.5) / n, z = -8 + 16 * (j + 0.5) / n, d2 = x * x + z * z + 1;
            double c = 1 / std::sqrt(d2);
            // ... reflected onto the floor inside [-10, 10]^2: the image point at height 3.
            double fx = 3 * x, fz = 3 * z;
            if (std::abs(fx) > 10 || std::abs(fz) > 10) continue;
            expect += I * FrDielectric(c, eta) * c / d2 * (16.0 / n) * (16.0 / n);
        }
    EXPECT_NEAR(stored / expect, 1, 0.02) << stored << " of " << emitted << " emitted";
    for (float a : {0.f, 1.5f, 3.f}) {
        double mean = 0;
        int k = 0;
        for (float phi = 0; phi < 6.28f; phi += 0.785f, ++k) {  // 8 points on a circle of radius a
            float x = a * std::cos(phi), z = a * std::sin(phi);
            mean += map.Irradiance(Vec3f(x, 0, z), Vec3f(0, 1, 0)).g;
            if (a == 0) {
                ++k;
                break;
            }
        }
        mean /= k;
        double d2 = double(a) * a + 9, c = 3 / std::sqrt(d2);
        double E = FrDielectric(c, eta) * I * c / d2;
        EXPECT_NEAR(mean / E, 1, a == 0 ? 0.08 : 0.05) << "a = " << a;
    }
    // The other side of the floor (normal down) gets nothing.
    EXPECT_EQ(map.Irradiance(Vec3f(0, 0, 0), Vec3f(0, -1, 0)).g, 0);
}

TEST(Caustics, ThinAbsorbingSlabTransmitsTheUnscatteredSeries) {
    // A 2 x 2 slab of thickness t = 0.2, extinction 2 (albedo ~0), under a distant light from
    // straight above: the floor under it gets E0 (1 - F0)^2 tau / (1 - F0^2 tau^2), tau =
    // exp(-2 t) (the internal reflections' geometric series), F0 = F(normal incidence).
    const float eta = 1.5f, E0 = 3;
    auto s = Build(std::string("LightSource \"distant\" \"rgb L\" [3 3 3] \"point3 from\" [0 1 0] \"point3 to\" [0 0 0]\n") +
                   kFloor + "AttributeBegin\n" + Absorbing(2, eta) + Box({-1, 1, -1}, {1, 1.2f, 1}) + "AttributeEnd\n");
    CausticOptions o;
    o.photons = 200000;
    o.knn = 2000;
    o.maxRadius = 0.1f;
    CausticMap map = CausticMap::Build(*s, o);
    ASSERT_GE(map.Size(), 200000u);
    const double F0 = FrDielectric(1, eta), tau = std::exp(-2 * 0.2);
    const double T = (1 - F0) * (1 - F0) * tau / (1 - F0 * F0 * tau * tau);
    // Power: every photon through the slab lands on the floor below it.
    EXPECT_NEAR(map.storedPower.r / (E0 * 4 * T), 1, 0.01);
    for (Vec3f p : {Vec3f(0, 0, 0), Vec3f(0.5f, 0, 0.3f), Vec3f(-0.4f, 0, -0.5f)})
        EXPECT_NEAR(map.Irradiance(p, Vec3f(0, 1, 0)).r / (E0 * T), 1, 0.08) << p.x << " " << p.z;
    // Outside the slab's shadow the light is direct (not in the map).
    EXPECT_EQ(map.Irradiance(Vec3f(3, 0, 3), Vec3f(0, 1, 0)).r, 0);
}

TEST(Caustics, KdTreeEstimateEqualsBruteForce) {
    std::mt19937 gen(7);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<CausticPhoton> ph;
    for (int i = 0; i < 5000; ++i)
        ph.push_back({Vec3f(u(gen), u(gen) * 0.01f, u(gen)), Vec3f(0, 1, 0), RGB(u(gen))});
    ph[3].n = Vec3f(0, -1, 0);
    const int k = 32;
    const float rMax = 0.3f;
    CausticMap map(ph, k, rMax);
    for (int q = 0; q < 50; ++q) {
        Vec3f p(u(gen) * 1.2f - 0.1f, 0, u(gen) * 1.2f - 0.1f);
        std::vector<std::pair<float, int>> d;
        for (int i = 0; i < int(ph.size()); ++i) d.push_back({LengthSquared(ph[size_t(i)].p - p), i});
        std::sort(d.begin(), d.end());
        float R2 = d[size_t(k - 1)].first < rMax * rMax ? d[size_t(k - 1)].first : rMax * rMax;
        double E = 0;
        for (int j = 0; j < k && d[size_t(j)].first < R2; ++j)
            if (ph[size_t(d[size_t(j)].second)].n.y > 0)
                E += ph[size_t(d[size_t(j)].second)].flux.r * (1 - d[size_t(j)].first / R2);
        E *= 2 / (kPi * R2);
        EXPECT_NEAR(map.Irradiance(p, Vec3f(0, 1, 0)).r, E, 1e-4 * (1 + E)) << q;
    }
}

TEST(Caustics, OptionOffRendersWithoutTheMapAndOnBrightensTheFloor) {
    // A black wall between the light and the floor under the camera shadows it from the light,
    // not from the light's mirror image in the ceiling (its rays pass above the wall).
    const std::string world = std::string("LightSource \"point\" \"rgb I\" [10 10 10] \"point3 from\" [3 1 0]\n") +
                              kFloor + "Material \"diffuse\" \"rgb reflectance\" [0 0 0]\n" +
                              "Shape \"trianglemesh\" \"point3 P\" [2 0 -1  2 0 1  2 0.8 1  2 0.8 -1] "
                              "\"integer indices\" [0 1 2 0 2 3]\n" + "AttributeBegin\n" + Absorbing(400, 1.33f) +
                              Box({-8, 2, -8}, {8, 2.5f, 8}) + "AttributeEnd\n";
    auto render = [&](const std::string &integrator, IntegratorStats *st) {
        // The camera under the ceiling sees only the floor (no multiple scattering to render).
        const std::string header = "LookAt 0 0.5 0  0 0 0  0 0 1\nCamera \"perspective\" \"float fov\" 60\n"
                                   "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n";
        SceneDescription d = ParseSceneString(header + integrator + "\nWorldBegin\n" + world, "c.pbrt");
        auto integ = SubsurfaceIntegrator::Create(d.integrator, "", false, nullptr);
        auto scene = HostScene::Build(d);
        RenderSettings rs;
        rs.nthreads = 2;
        *st = integ->Render(*scene, rs);
        // The same VPLs, rendered by RenderImage without a map.
        VplOptions vo = integ->Settings().vpl;
        vo.exitNormalization = integ->Settings().common.exitNormalization;
        vo.kernelGeometry = integ->Settings().common.kernelGeometry;
        vo.specularBranches = false;  // the photon paths of before
        VplSet v = GenerateVpls(*scene, vo);
        RenderSettings plain;
        plain.nthreads = 2;
        plain.transmission = integ->Settings().transmission;
        return std::make_pair(st->render.image, RenderImage(*scene, v, plain, {}, {}).image);
    };
    const std::string base = "Integrator \"dms\" \"string diffuseshading\" \"exact\" \"integer indirectvpls\" 64";
    IntegratorStats off, on;
    auto [offImage, offPlain] = render(base + " \"bool caustics\" false", &off);
    auto [onImage, onPlain] = render(base + " \"integer causticphotons\" 20000", &on);
    EXPECT_EQ(off.causticPhotons, 0);
    EXPECT_GE(on.causticPhotons, 20000);
    EXPECT_GT(on.causticPaths, 0);
    double sumOff = 0, sumOn = 0, sumOnPlain = 0;
    for (size_t i = 0; i < offImage.pixels.size(); ++i) {
        sumOnPlain += onPlain.pixels[i].g;
        EXPECT_EQ(offImage.pixels[i].g, offPlain.pixels[i].g) << i;  // off: the image without a map
        sumOff += offImage.pixels[i].g;
        sumOn += onImage.pixels[i].g;
    }
    EXPECT_GT(sumOn, sumOff * 2);
    EXPECT_NEAR(sumOnPlain, sumOff, 1e-6 * sumOff);  // the scene and the old VPLs are the same
}

TEST(Caustics, SpecularBranchesOfPhotonPathsCarryTheMirroredPowerAsVpls) {
    // The ceiling of the first test: with specular branches the photon paths add, on top of the
    // VPLs of the paths without them (the same ones), the floor's VPLs of the Fresnel-reflected
    // light: with vpldepth 2 (light -> ceiling -> floor) their power is rho times the mirrored
    // flux that lands on the floor, the integral of the first test.
    const float I = 10, eta = 1.33f, rho = 0.5f;
    auto s = Build(std::string("LightSource \"point\" \"rgb I\" [10 10 10] \"point3 from\" [0 1 0]\n") + kFloor +
                   "AttributeBegin\n" + Absorbing(400, eta) + Box({-8, 2, -8}, {8, 2.5f, 8}) + "AttributeEnd\n");
    VplOptions o;
    o.envVpls = 0;
    o.areaVpls = 0;
    o.indirectVpls = 100000;
    o.maxDepth = 2;
    o.translucentHits = 0;
    VplSet off = GenerateVpls(*s, o);
    o.specularBranches = true;
    VplSet on = GenerateVpls(*s, o);
    EXPECT_EQ(off.counts.specularBranch, 0);
    ASSERT_GT(on.counts.specularBranch, 1000);
    EXPECT_EQ(on.vpls.size(), off.vpls.size() + size_t(on.counts.specularBranch));
    EXPECT_EQ(on.counts.photonPaths, off.counts.photonPaths);
    auto power = [](const VplSet &v) {
        double p = 0;
        for (const Vpl &x : v.vpls)
            if (x.type == VplType::Oriented) p += VplPower(x).g;
        return p;
    };
    double expect = 0;
    const int n = 400;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            double x = -8 + 16 * (i + 0.5) / n, z = -8 + 16 * (j + 0.5) / n, d2 = x * x + z * z + 1;
            double c = 1 / std::sqrt(d2);
            if (std::abs(3 * x) > 10 || std::abs(3 * z) > 10) continue;
            expect += I * FrDielectric(c, eta) * c / d2 * (16.0 / n) * (16.0 / n);
        }
    const double added = power(on) - power(off);
    // ~ on.counts.specularBranch (~2800) equal-weight VPLs: a relative error of 1/sqrt(count), ~2%.
    EXPECT_NEAR(added / (rho * expect), 1, 0.06) << on.counts.specularBranch;
}

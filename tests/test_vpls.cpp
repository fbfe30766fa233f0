// VPL generation: energy of each emitter type (the sum of VPL power matches the emitter's power),
// environment irradiance, the photon-traced indirect VPLs against the closed-form bounce series
// of a closed box, options, and determinism across thread counts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <tbb/task_arena.h>

#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/vpls.h>

using namespace dms;
using namespace dms::pbrt;

namespace {
constexpr double kPi = std::numbers::pi;

std::unique_ptr<HostScene> Build(const std::string &world, const std::string &integrator = "") {
    std::string text = R"(LookAt 0 0 5  0 0 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" 8 "integer yresolution" 8
)" + integrator + "\nWorldBegin\n" + world;
    return HostScene::Build(ParseSceneString(text, "vpls.pbrt"));
}
RGB SumPower(const VplSet &s, VplType type) {
    RGB p;
    for (const Vpl &v : s.vpls)
        if (v.type == type) p += VplPower(v);
    return p;
}
VplOptions Only(int env, int area, int indirect) {
    VplOptions o;
    o.envVpls = env;
    o.areaVpls = area;
    o.indirectVpls = indirect;
    return o;
}
const char *kFloor = "Shape \"trianglemesh\" \"point3 P\" [-4 -4 -2 4 -4 -2 4 4 -2 -4 4 -2] \"integer indices\" [0 1 2 0 2 3]\n";
}  // namespace

TEST(Vpls, PointSpotDistantAreOneVplEach) {
    auto s = Build(std::string(R"(LightSource "point" "rgb I" [1 2 3] "point3 from" [0 1 0]
LightSource "spot" "rgb I" [4 4 4] "float coneangle" 20 "float conedelta" 10
LightSource "distant" "rgb L" [2 2 2]
)") + kFloor);
    VplSet v = GenerateVpls(*s, Only(0, 0, 0));
    ASSERT_EQ(v.vpls.size(), 3u);
    EXPECT_EQ(v.counts.point, 1);
    EXPECT_EQ(v.counts.spot, 1);
    EXPECT_EQ(v.counts.distant, 1);
    const Vpl &d = v.vpls[0], &p = v.vpls[1], &sp = v.vpls[2];
    EXPECT_EQ(d.type, VplType::Directional);
    EXPECT_NEAR(d.p.z, -1, 1e-6);
    EXPECT_EQ(p.type, VplType::Omni);
    EXPECT_NEAR(VplPower(p).g, 4 * kPi * 2, 1e-4);  // 4 pi I
    EXPECT_EQ(sp.type, VplType::Spot);
    EXPECT_NEAR(VplPower(sp).r, s->Lights().spots[0].Power().r, 1e-5);
    // The Spot VPL's irradiance follows the falloff: inside the inner cone 4 / d^2, outside 0.
    ShadowRay ray;
    RGB in = VplIrradiance(sp, Vec3f(0, 0, 2), Vec3f(0, 0, -1), 0, 0, &ray);
    EXPECT_NEAR(in.r, 1.0, 1e-5);
    RGB out = VplIrradiance(sp, Vec3f(2, 0, 2), Normalize(Vec3f(-1, 0, -1)), 0, 0, &ray);
    EXPECT_EQ(out.r, 0);
    // Distant light: irradiance at normal incidence.
    EXPECT_NEAR(VplIrradiance(d, Vec3f(0, 0, -2), Vec3f(0, 0, -1), 0, 0, &ray).r, 2, 1e-6);
}

TEST(Vpls, AreaVplPowerMatchesEmitter) {
    auto s = Build(std::string(R"(AttributeBegin
AreaLightSource "diffuse" "rgb L" [1 2 3]
Shape "trianglemesh" "point3 P" [0 0 0 2 0 0 2 3 0 0 3 0] "integer indices" [0 1 2 0 2 3]
AttributeEnd
AttributeBegin
AreaLightSource "diffuse" "rgb L" [1 1 1] "bool twosided" true
Shape "trianglemesh" "point3 P" [0 0 1 1 0 1 0 1 1] "integer indices" [0 1 2]
AttributeEnd
)") + kFloor);
    VplSet v = GenerateVpls(*s, Only(0, 300, 0));
    RGB want = s->Lights().areas[0].Power() + s->Lights().areas[1].Power();
    RGB got = SumPower(v, VplType::Oriented);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-4 * want[c]);
    EXPECT_NEAR(v.counts.area, 300, 2);
    // Each VPL lies on its emitter with its emitting normal; the rectangle's are spread over it.
    double meanX = 0, meanY = 0;
    int n0 = 0;
    for (const Vpl &l : v.vpls) {
        if (l.p.z == 0) {
            EXPECT_NEAR(l.n.z, 1, 1e-6);
            EXPECT_GE(l.p.x, 0); EXPECT_LE(l.p.x, 2);
            EXPECT_GE(l.p.y, 0); EXPECT_LE(l.p.y, 3);
            meanX += l.p.x; meanY += l.p.y; ++n0;
        } else {
            EXPECT_NEAR(std::abs(l.n.z), 1, 1e-6);
        }
    }
    ASSERT_GT(n0, 0);
    EXPECT_NEAR(meanX / n0, 1.0, 0.02);   // stratified: centroid of the rectangle
    EXPECT_NEAR(meanY / n0, 1.5, 0.03);
}

TEST(Vpls, EnvironmentIrradianceSumMatchesIntegral) {
    // Constant environment: uniform directional VPLs sum to 4 pi L exactly, and the irradiance of
    // an upward plane (cosine-weighted sum) approaches pi L.
    auto s = Build(std::string("LightSource \"infinite\" \"rgb L\" [0.5 1 2]\n") + kFloor);
    VplSet v = GenerateVpls(*s, Only(4096, 0, 0));
    EXPECT_EQ(v.counts.environment, 4096);
    RGB sum = SumPower(v, VplType::Directional);
    EXPECT_NEAR(sum.g, 4 * kPi, 1e-3 * 4 * kPi);
    double E = 0;
    ShadowRay ray;
    for (const Vpl &l : v.vpls) E += VplIrradiance(l, Vec3f(0, 0, 0), Vec3f(0, 0, 1), 0, 0, &ray).g;
    EXPECT_NEAR(E, kPi, 0.005 * kPi);
    // An image environment, uniform and importance sampled, vs the map's exact integral.
    std::filesystem::path dir = std::filesystem::temp_directory_path() / "dms_test_vpls";
    std::filesystem::create_directories(dir);
    Image img(128, 64);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 128; ++x)
            img.At(x, y) = RGB(0.2f + 3.f * std::exp(-0.01f * float((x - 40) * (x - 40) + (y - 20) * (y - 20))));
    WriteImage(img, (dir / "env.exr").string());
    std::string text = std::string(R"(LookAt 0 0 5  0 0 0  0 1 0
Camera "perspective"
Film "rgb" "integer xresolution" 8 "integer yresolution" 8
WorldBegin
LightSource "infinite" "string filename" "env.exr"
)") + kFloor;
    auto si = HostScene::Build(ParseSceneString(text, (dir / "scene.pbrt").string()));
    float want = si->Lights().infinite[0].IntegralOverSphere().r;
    for (bool importance : {false, true}) {
        VplOptions o = Only(4096, 0, 0);
        o.envImportance = importance;
        VplSet vi = GenerateVpls(*si, o);
        float got = SumPower(vi, VplType::Directional).r;
        EXPECT_NEAR(got, want, 0.02 * want) << "importance " << importance;
        RecordProperty(importance ? "env_importance_ratio" : "env_uniform_ratio", std::to_string(got / want));
    }
}

TEST(Vpls, IndirectPowerMatchesBounceSeriesInClosedBox) {
    // A point light inside a closed diffuse cube of albedo rho: every photon hits a wall, so the
    // expected total VPL power is 4 pi I * sum_{k=1..depth} rho^k (each stored VPL carries the
    // flux reflected at its bounce; Russian roulette keeps the expectation).
    const char *box = R"(Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-1 -1 -1  1 -1 -1  1 1 -1  -1 1 -1  -1 -1 1  1 -1 1  1 1 1  -1 1 1]
  "integer indices" [0 1 2 0 2 3  4 6 5 4 7 6  0 4 5 0 5 1  3 2 6 3 6 7  0 3 7 0 7 4  1 5 6 1 6 2]
LightSource "point" "rgb I" [1 1 1] "point3 from" [0.2 -0.1 0.3]
)";
    auto s = Build(box);
    VplOptions o = Only(0, 0, 8000);
    o.maxDepth = 5;
    VplSet v = GenerateVpls(*s, o);
    EXPECT_GE(v.counts.indirect, 8000);
    EXPECT_GT(v.counts.photonPaths, 2000);
    double want = 4 * kPi * (0.5 + 0.25 + 0.125 + 0.0625 + 0.03125);
    RGB got = SumPower(v, VplType::Oriented);
    EXPECT_NEAR(got.r, want, 0.04 * want);  // ~1.2% standard error for ~4000 paths
    RecordProperty("indirect_power_ratio", std::to_string(got.r / want));
    RecordProperty("photon_paths", std::to_string(v.counts.photonPaths));
    // VPLs face the inside of the box (the side photons arrive from).
    for (const Vpl &l : v.vpls)
        if (l.type == VplType::Oriented) {
            EXPECT_LT(Dot(l.n, l.p), 0);
        }
    // Same result for a different seed within the statistical error, different VPLs.
    o.seed = 99;
    VplSet v2 = GenerateVpls(*s, o);
    EXPECT_NEAR(SumPower(v2, VplType::Oriented).r, want, 0.04 * want);
    ASSERT_EQ(v.vpls[0].type, VplType::Omni);  // the direct VPL comes first
    EXPECT_NE(v2.vpls[1].p, v.vpls[1].p);
}

TEST(Vpls, TranslucentSurfacesStoreNoIndirectVpls) {
    auto s = Build(R"(Material "subsurface" "rgb reflectance" [0.8 0.8 0.8] "float mfp" 0.1
Shape "trianglemesh" "point3 P" [-4 -4 -2 4 -4 -2 4 4 -2 -4 4 -2] "integer indices" [0 1 2 0 2 3]
LightSource "point" "rgb I" [1 1 1]
)");
    VplSet v = GenerateVpls(*s, Only(0, 0, 100));
    EXPECT_EQ(v.counts.indirect, 0);
    EXPECT_GT(v.counts.photonPaths, 0);
}

TEST(Vpls, DeterministicAcrossThreadCounts) {
    auto s = Build(std::string(R"(LightSource "infinite" "rgb L" [1 1 1]
AttributeBegin
AreaLightSource "diffuse" "rgb L" [4 4 4]
Shape "trianglemesh" "point3 P" [0 0 1 1 0 1 0 1 1] "integer indices" [0 2 1]
AttributeEnd
)") + kFloor);
    VplOptions o = Only(500, 100, 3000);
    o.seed = 7;
    VplSet a, b;
    tbb::task_arena(1).execute([&] { a = GenerateVpls(*s, o); });
    tbb::task_arena(2).execute([&] { b = GenerateVpls(*s, o); });
    ASSERT_EQ(a.vpls.size(), b.vpls.size());
    ASSERT_GT(a.counts.indirect, 0);
    for (size_t i = 0; i < a.vpls.size(); ++i) {
        EXPECT_EQ(a.vpls[i].p, b.vpls[i].p);
        EXPECT_EQ(a.vpls[i].intensity, b.vpls[i].intensity);
    }
}

TEST(Vpls, OptionsFromIntegratorParametersAndClamp) {
    auto s = Build(kFloor);
    SceneDescription d = ParseSceneString(
        "Integrator \"dms\" \"integer envvpls\" 12 \"integer areavpls\" 3 \"integer indirectvpls\" 0 "
        "\"float vplclamp\" 0.05 \"string envsampling\" \"importance\" \"integer vpldepth\" 2\nWorldBegin\n",
        "opts.pbrt");
    VplOptions o = VplOptionsFromParameters(d.integrator.parameters);
    EXPECT_EQ(o.envVpls, 12);
    EXPECT_EQ(o.areaVpls, 3);
    EXPECT_EQ(o.indirectVpls, 0);
    EXPECT_EQ(o.maxDepth, 2);
    EXPECT_TRUE(o.envImportance);
    EXPECT_FLOAT_EQ(o.vplClamp, 0.05f);
    VplSet v = GenerateVpls(*s, o);
    EXPECT_NEAR(v.clampDistance, 0.05f * s->SceneRadius(), 1e-6);
    SceneDescription bad = ParseSceneString("Integrator \"dms\" \"float vplclamp\" -1\nWorldBegin\n", "bad.pbrt");
    EXPECT_THROW(VplOptionsFromParameters(bad.integrator.parameters), SceneError);
    VplOptions neg;
    neg.envVpls = -1;
    EXPECT_THROW(GenerateVpls(*s, neg), std::invalid_argument);
}

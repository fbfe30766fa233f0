// VPL generation: energy of each emitter type (the sum of VPL power matches the emitter's power),
// environment irradiance, the photon-traced indirect VPLs against the closed-form bounce series
// of a closed box, options, and determinism across thread counts.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <filesystem>
#include <numbers>

#include <tbb/task_arena.h>

#include <dms_pbrt/envmap.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/render.h>
#include <dms_pbrt/vpls.h>
#include <dms/diffusion/fresnel.h>
#include <dms/diffusion/media.h>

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

TEST(Vpls, EnvSunVplsGiveTheUpwardIrradianceWithTheSssdragonLightTransform) {
    // pbrt-v4-scenes' sssdragon orients its map with two ConcatTransforms, the first of which
    // has 8.87 in the projective row (pbrt-v4 reads the matrix column by column). pbrt-v4's own
    // ImageInfiniteLight::SampleLi breaks on it (pbrt_integration/pbrt-v4/README.md). Here: a
    // 256x256 equal-area map with a 3-degree sun of radiance 400 above the render-space horizon
    // under that transform; importance-sampled directional VPLs must deliver the irradiance of
    // an upward plane that a quadrature of Le over the render-space hemisphere gives.
    constexpr int kRes = 256;
    // The light transform's 3x3 (light -> render), as pbrt-v4 composes the two matrices.
    const float R[3][3] = {{0, -0.224951f, -0.97437f}, {-1, 0, 0}, {0, -0.97437f, 0.224951f}};
    const Vec3f sun = Normalize(Vec3f(0.5f, 0.3f, 0.81f));  // render space, 54 deg elevation
    const float cosSun = std::cos(1.5f * float(kPi) / 180);
    Image img(kRes, kRes);
    for (int y = 0; y < kRes; ++y)
        for (int x = 0; x < kRes; ++x) {
            Vec3f d = EqualAreaSquareToSphere((x + 0.5f) / kRes, (y + 0.5f) / kRes);
            Vec3f w(R[0][0] * d.x + R[0][1] * d.y + R[0][2] * d.z, R[1][0] * d.x + R[1][1] * d.y + R[1][2] * d.z,
                    R[2][0] * d.x + R[2][1] * d.y + R[2][2] * d.z);
            img.At(x, y) = Dot(w, sun) > cosSun ? RGB(400.f) : RGB(0.2f + 0.3f * std::max(w.z, 0.f));
        }
    std::filesystem::path dir = std::filesystem::temp_directory_path() / "dms_test_vpls_sun";
    std::filesystem::create_directories(dir);
    WriteImage(img, (dir / "sun.exr").string());
    std::string text = std::string(R"(LookAt 3.69558 -3.46243 3.25463  3.04072 -2.85176 2.80939  -0.317366 0.312466 0.895346
Camera "perspective"
Film "rgb" "integer xresolution" 8 "integer yresolution" 8
WorldBegin
AttributeBegin
ConcatTransform [ -0.224951 0 -0.97437 0 -0.97437 0 0.224951 0 0 1 0 8.87 0 0 0 1 ]
ConcatTransform [ 0 0 -1 0 1 0 0 0 0 1 0 0 0 0 0 1 ]
LightSource "infinite" "float scale" 0.3 "string filename" "sun.exr"
AttributeEnd
)") + kFloor;
    auto s = HostScene::Build(ParseSceneString(text, (dir / "scene.pbrt").string()));
    const InfiniteLight &light = s->Lights().infinite[0];
    // Quadrature: stratified over the upward hemisphere (z uniform in [0, 1], phi uniform).
    const int nz = 1024, nphi = 4096;
    double want = 0, wantSun = 0;
    for (int j = 0; j < nz; ++j)
        for (int i = 0; i < nphi; ++i) {
            float z = (j + 0.5f) / nz, phi = 2 * float(kPi) * (i + 0.5f) / nphi, r = std::sqrt(1 - z * z);
            Vec3f w(r * std::cos(phi), r * std::sin(phi), z);
            double e = double(light.Le(w).r) * z * (2 * kPi / (double(nz) * nphi));
            want += e;
            if (Dot(w, sun) > cosSun) wantSun += e;
        }
    ASSERT_GT(wantSun, 0.2 * want);  // about 28%: VPLs that missed the sun would fail below
    VplOptions o = Only(1024, 0, 0);
    o.envImportance = true;
    VplSet v = GenerateVpls(*s, o);
    double got = 0;
    for (const Vpl &l : v.vpls)
        if (l.type == VplType::Directional) got += double(l.intensity.r) * std::max(l.p.z, 0.f);
    EXPECT_NEAR(got, want, 0.03 * want);
    RecordProperty("env_sun_upward_irradiance_ratio", std::to_string(got / want));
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

TEST(Vpls, TranslucentLightOffStoresNoVplsOnTranslucentSurfaces) {
    auto s = Build(R"(Material "subsurface" "rgb reflectance" [0.8 0.8 0.8] "float mfp" 0.1
Shape "trianglemesh" "point3 P" [-4 -4 -2 4 -4 -2 4 4 -2 -4 4 -2] "integer indices" [0 1 2 0 2 3]
LightSource "point" "rgb I" [1 1 1]
)");
    VplOptions o = Only(0, 0, 100);
    o.translucentLight = false;
    VplSet v = GenerateVpls(*s, o);
    EXPECT_EQ(v.counts.indirect, 0);
    EXPECT_EQ(v.counts.translucent, 0);
    EXPECT_GT(v.counts.photonPaths, 0);
    // On (the default): the photons leave the plane through its diffusion exits.
    VplSet on = GenerateVpls(*s, Only(0, 0, 100));
    EXPECT_GE(on.counts.indirect, 100);
    EXPECT_EQ(on.counts.translucent, on.counts.indirect);
}

namespace {
/// (1/pi) int F_t(eta, w) cos dw = 2 int_0^1 F_t(mu) mu dmu by the midpoint rule (the exit
/// energy fraction of "exitnormalization" "jensen").
// A medium whose better-dipole total diffuse reflectance is `albedo` (transport mfp `mfp`),
// written as coefficients: "rgb reflectance" follows pbrt-v4's own inversion (photon beam
// diffusion, materials.h), whose albedo is not the diffusion profile's total.
std::string MediumWithAlbedo(const std::array<double, 3> &albedo, double mfp, double eta) {
    MediumCoefficientsDouble c = CoefficientsFromDiffuse(albedo, {mfp, mfp, mfp}, eta);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "\"rgb sigma_a\" [%.17g %.17g %.17g] \"rgb sigma_s\" [%.17g %.17g %.17g] \"float eta\" %.17g",
                  c.sigma_a[0], c.sigma_a[1], c.sigma_a[2], c.sigma_s_prime[0], c.sigma_s_prime[1],
                  c.sigma_s_prime[2], eta);
    return buf;
}

double ExitEnergyFraction(double eta) {
    const int n = 20000;
    double s = 0;
    for (int i = 0; i < n; ++i) {
        double mu = (i + 0.5) / n;
        s += FtDielectric(mu, eta) * mu;
    }
    return 2 * s / n;
}
/// Sum of the VPL powers (channel c) and its standard error when every photon path stores at
/// most one VPL (vpldepth 1): sqrt(sum p^2 - (sum p)^2 / N_paths).
std::pair<double, double> PowerAndError(const VplSet &v, bool (*keep)(const Vpl &), int c = 0) {
    double sum = 0, sum2 = 0;
    for (const Vpl &l : v.vpls)
        if (l.type == VplType::Oriented && keep(l)) {
            double p = VplPower(l)[c];
            sum += p;
            sum2 += p * p;
        }
    double n = double(v.counts.photonPaths);
    return {sum, std::sqrt(std::max(0.0, sum2 - sum * sum / n))};
}
}  // namespace

/// Integral of the oriented kernel over a sphere of radius R for an entry point on it (the same
/// for every entry point): exit points at polar angle th from the entry, midpoint rule in th.
std::array<double, 3> OrientedKernelOverSphere(const DiffusionProfile &planar, double R) {
    const DiffusionProfile k = planar.WithGeometry(KernelGeometry::Oriented);
    std::array<double, 3> sum{};
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        double th = (i + 0.5) / n * kPi;
        std::array<double, 3> no{std::sin(th), std::cos(th), 0.0};
        std::array<double, 3> d{R * no[0], R * (no[1] - 1), 0.0};
        std::array<double, 3> v = k.KernelDouble(d, {0.0, 1.0, 0.0}, no);
        for (int c = 0; c < 3; ++c) sum[c] += v[c] * 2 * kPi * R * R * std::sin(th) * kPi / n;
    }
    return sum;
}

TEST(Vpls, TranslucentSphereExitPowerIsIncidentTimesAlbedo) {
    // A light at distance D = 2 from a translucent sphere of radius 1 whose medium is given
    // by its total diffuse reflectance (the albedo, 0.8 / 0.5 / 0.2). With vpldepth 1 the VPLs are
    // the first diffusion exits; their power must be the transmitted incident flux
    // I int F_t(eta, cos theta_i) dw over the sphere's cap, times the kernel's integral over the
    // sphere, times the exit energy fraction 2 int F_t mu dmu. Planar kernel: on a sphere the
    // area within chord distance d of a point is pi d^2, so the kernel integrates to the plane's
    // total, the albedo (the mean free path 0.02 keeps the profile's tail far inside the
    // diameter). Oriented kernel (the default): the quadrature of the kernel over the sphere,
    // which exceeds the albedo (red, whose diffusion length is longest, by ~23%): the exits carry
    // the kernel the gathers render the sphere with.
    // A spot light whose cone is the sphere's silhouette, so that nearly every photon counts.
    for (KernelGeometry geom : {KernelGeometry::Planar, KernelGeometry::Oriented}) {
    SCOPED_TRACE(geom == KernelGeometry::Planar ? "planar" : "oriented");
    auto s = Build(R"(LightSource "spot" "rgb I" [1 1 1] "point3 from" [0 0 2] "point3 to" [0 0 0]
  "float coneangle" 30 "float conedelta" 0
Material "subsurface" )" + MediumWithAlbedo({0.8, 0.5, 0.2}, 0.02, 1.33) + R"(
Shape "sphere" "float radius" 1
)");
    VplOptions o = Only(0, 0, 20000);
    o.maxDepth = 1;
    o.translucentSplit = 1;  // one VPL per path: PowerAndError's standard error holds
    o.kernelGeometry = geom;
    VplSet v = GenerateVpls(*s, o);
    ASSERT_EQ(v.counts.translucent, v.counts.indirect);
    ASSERT_GE(v.counts.translucent, 20000);
    // Split exits (8 per hit, 1/8 of the estimate each): the same power, 8x the VPLs per hit, no
    // larger an error than one exit per hit.
    VplOptions o8 = o;
    o8.translucentSplit = 8;
    o8.indirectVpls = 4000;
    VplSet v8 = GenerateVpls(*s, o8);
    EXPECT_GT(v8.counts.translucent, 5 * v8.counts.photonPaths);  // ~1/4 of the probes miss
    const double eta = 1.33, D = 2, R = 1;
    const double thetaMax = std::asin(R / D);
    const int n = 20000;
    double phiT = 0;
    for (int i = 0; i < n; ++i) {
        double th = (i + 0.5) / n * thetaMax;
        double b = D * std::sin(th) / R;
        phiT += FtDielectric(std::sqrt(std::max(0.0, 1 - b * b)), eta) * 2 * kPi * std::sin(th);
    }
    phiT *= thetaMax / n;
    const double K = ExitEnergyFraction(eta);
    std::array<double, 3> albedo{0.8, 0.5, 0.2};
    if (geom == KernelGeometry::Oriented) {
        const std::array<double, 3> planar = albedo;
        albedo = OrientedKernelOverSphere(s->Media()[0], R);
        EXPECT_GT(albedo[0], 1.1 * planar[0]);  // the finite body's extra light (red: +23%)
        for (int c = 0; c < 3; ++c) EXPECT_GT(albedo[c], planar[c]);
    }
    for (int c = 0; c < 3; ++c) {
        auto [got, err] = PowerAndError(v, [](const Vpl &) { return true; }, c);
        double want = phiT * albedo[c] * K;
        EXPECT_NEAR(got, want, 4 * err + 0.01 * want) << "channel " << c;
        EXPECT_NEAR(SumPower(v8, VplType::Oriented)[c], want, 4 * err * std::sqrt(5.0) + 0.01 * want)
            << "split, channel " << c;
        EXPECT_LT(err, 0.008 * got);  // the test sees a 4% error (missing F_t or K: 7%)
        RecordProperty("sphere_exit_power_ratio_" + std::to_string(c), std::to_string(got / want));
        RecordProperty("sphere_exit_power_stderr_" + std::to_string(c), std::to_string(err / want));
    }
    // Exits lie on the sphere with outward normals; on a convex object they light none of its
    // own surface (the cosine at the VPL vanishes), so they never double the kernel's transport.
    const TranslucentMesh &m = s->TranslucentMeshes().at(0);
    const Vpl light = v.vpls[0];
    ASSERT_EQ(light.type, VplType::Spot);
    v.vpls.erase(v.vpls.begin());
    for (const Vpl &l : v.vpls) {
        EXPECT_NEAR(Length(l.p), 1.0, 2e-3);
        EXPECT_GT(Dot(l.n, l.p), 0.99f * Length(l.p));
    }
    double self = 0, direct = 0;
    ShadowRay ray;
    const float clamp2 = v.clampDistance * v.clampDistance;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3 * 97) {
        Vec3f p = (m.positions[m.indices[t]] + m.positions[m.indices[t + 1]] + m.positions[m.indices[t + 2]]) / 3.f;
        Vec3f nn = Normalize(m.normals[m.indices[t]] + m.normals[m.indices[t + 1]] + m.normals[m.indices[t + 2]]);
        direct += VplIrradiance(light, p, nn, clamp2, 0, &ray).r;
        for (const Vpl &l : v.vpls) self += VplIrradiance(l, p, nn, clamp2, 0, &ray).r;
    }
    EXPECT_GT(direct, 0);
    EXPECT_LE(self, 1e-5 * direct);
    RecordProperty("sphere_self_over_direct", std::to_string(self / direct));
    }
}

TEST(Vpls, TranslucentExitsContinueWithTheFluxTheyLetOut) {
    // The sphere of the test above inside a closed diffuse box of reflectance 0.5, vpldepth 2:
    // a convex sphere's exit directions never meet it again, so every continued photon reaches
    // a wall, whose VPLs must then carry 0.5 x the flux the exits let out (cosine sampling with
    // the exit Fresnel F_t(eta, cos) / (1 - 2C1(1/eta)) keeps the expectation).
    auto s = Build(R"(LightSource "spot" "rgb I" [1 1 1] "point3 from" [0 0 2] "point3 to" [0 0 0]
  "float coneangle" 30 "float conedelta" 0
Material "subsurface" )" + MediumWithAlbedo({0.8, 0.5, 0.2}, 0.02, 1.33) + R"(
Shape "sphere" "float radius" 1
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-3 -3 -3  3 -3 -3  3 3 -3  -3 3 -3  -3 -3 3  3 -3 3  3 3 3  -3 3 3]
  "integer indices" [0 1 2 0 2 3  4 6 5 4 7 6  0 4 5 0 5 1  3 2 6 3 6 7  0 3 7 0 7 4  1 5 6 1 6 2]
)");
    // One run's ratio scatters by ~1.3% (3% off for 1 seed in 12): the mean over 8 seeds (standard
    // error ~0.4%, from the seeds' spread) within 4 standard errors + 0.3%.
    const int seeds = 8;
    std::array<double, 3> mean{}, mean2{};
    for (int seed = 0; seed < seeds; ++seed) {
        VplOptions o = Only(0, 0, 16000);  // 8 exits per hit: the path goes on from one
        o.maxDepth = 2;
        o.translucentSplit = 8;
        o.translucentHits = 0;
        o.seed = uint64_t(seed);
        VplSet v = GenerateVpls(*s, o);
        ASSERT_GT(v.counts.translucent, 30000);
        ASSERT_GT(v.counts.indirect - v.counts.translucent, 5000);
        RGB exits, walls;
        for (const Vpl &l : v.vpls) {
            if (l.type != VplType::Oriented) continue;
            (Length(l.p) < 1.01f ? exits : walls) += VplPower(l);
        }
        for (int c = 0; c < 3; ++c) {
            const double ratio = walls[c] / (0.5 * exits[c]);
            mean[c] += ratio / seeds;
            mean2[c] += ratio * ratio / seeds;
        }
    }
    for (int c = 0; c < 3; ++c) {
        const double se = std::sqrt(std::max(0.0, mean2[c] - mean[c] * mean[c]) / (seeds - 1));
        EXPECT_LT(se, 0.0075) << "channel " << c;  // a 3% error fails
        EXPECT_NEAR(mean[c], 1.0, 4 * se + 0.003) << "channel " << c;
        RecordProperty("continued_ratio_" + std::to_string(c), std::to_string(mean[c]));
        RecordProperty("continued_ratio_stderr_" + std::to_string(c), std::to_string(se));
    }
}

TEST(Vpls, ThinTranslucentSlabTransmitsToItsFarSide) {
    // A point light 0.5 above a 20 x 20 x 0.1 translucent slab (albedo 0.9, mfp 0.05). The exits
    // carry the kernel libdms renders the slab's faces with, R_d of the Euclidean distance: the
    // top face (a plane through the entry) its whole total, the albedo; the bottom face the
    // share beyond the thickness, int_h^rMax 2 pi d R_d(d) dd (a bottom point at in-plane
    // distance r lies at sqrt(r^2 + h^2)); with the oriented kernel (the default) the bottom gets
    // the quadrature of that kernel over the bottom plane. The light transmitted by the thin slab
    // leaves below it.
    // (So on parts thinner than the profile's reach the kernel lets out more than the albedo:
    // docs/integrator.md.)
    auto s = Build(R"(LightSource "point" "rgb I" [1 1 1] "point3 from" [0 0.5 0]
Material "subsurface" )" + MediumWithAlbedo({0.9, 0.9, 0.9}, 0.05, 1.33) + R"(
Shape "trianglemesh" "point3 P" [-10 0 -10  10 0 -10  10 0 10  -10 0 10  -10 -0.1 -10  10 -0.1 -10  10 -0.1 10  -10 -0.1 10]
  "integer indices" [0 2 1 0 3 2  4 5 6 4 6 7  0 1 5 0 5 4  1 2 6 1 6 5  2 3 7 2 7 6  3 0 4 3 4 7]
)");
    for (KernelGeometry geom : {KernelGeometry::Planar, KernelGeometry::Oriented}) {
    SCOPED_TRACE(geom == KernelGeometry::Planar ? "planar" : "oriented");
    VplOptions o = Only(0, 0, 8000);
    o.maxDepth = 1;
    o.translucentSplit = 1;
    o.kernelGeometry = geom;
    VplSet v = GenerateVpls(*s, o);
    ASSERT_GE(v.counts.translucent, 8000);
    const double eta = 1.33, H = 0.5, h = 0.1;
    const double thetaMax = std::atan(10 / H);
    const int n = 20000;
    double phiT = 0;
    for (int i = 0; i < n; ++i) {
        double th = (i + 0.5) / n * thetaMax;
        phiT += FtDielectric(std::cos(th), eta) * 2 * kPi * std::sin(th);
    }
    phiT *= thetaMax / n;
    const DiffusionProfile &prof = s->Media()[0];
    RadialSampler rs(prof);
    double all = 0, beyond = 0;
    const int m = 200000;
    for (int i = 0; i < m; ++i) {  // midpoint rule, independent of the sampler's table
        double d = (i + 0.5) / m * rs.RMax();
        double f = 2 * kPi * d * prof.RdDouble(d)[0] * rs.RMax() / m;
        all += f;
        if (d > h) beyond += f;
    }
    if (geom == KernelGeometry::Oriented) {
        // The bottom face at in-plane distance r from the entry, normal -y: the oriented
        // kernel's dipole lies along the entry normal +y, its flux is taken along -y.
        const DiffusionProfile k = prof.WithGeometry(KernelGeometry::Oriented);
        const double planarBeyond = beyond;
        beyond = 0;
        for (int i = 0; i < m; ++i) {
            double r = (i + 0.5) / m * rs.RMax();
            beyond += 2 * kPi * r * k.KernelDouble({r, -h, 0.0}, {0.0, 1.0, 0.0}, {0.0, -1.0, 0.0})[0] * rs.RMax() / m;
        }
        EXPECT_GT(beyond, 1.2 * planarBeyond);  // the kernel transmits more through the slab
    }
    const double K = ExitEnergyFraction(eta);
    auto [top, errTop] = PowerAndError(v, [](const Vpl &l) { return l.n.y > 0.5f; });
    auto [bottom, errBottom] = PowerAndError(v, [](const Vpl &l) { return l.n.y < -0.5f; });
    const double wantTop = phiT * K * all, wantBottom = phiT * K * beyond;
    ASSERT_GT(beyond, 0.05 * all);  // the slab is thin for this medium
    EXPECT_NEAR(all, 0.9, 0.01);    // the albedo the scene asked for
    EXPECT_NEAR(top, wantTop, 4 * errTop + 0.015 * wantTop);
    EXPECT_NEAR(bottom, wantBottom, 4 * errBottom + 0.015 * wantBottom);
    EXPECT_LT(errBottom, 0.05 * bottom);
    RecordProperty("slab_bottom_ratio", std::to_string(bottom / wantBottom));
    RecordProperty("slab_top_ratio", std::to_string(top / wantTop));
    }
}

TEST(Vpls, FloorInTheShadowOfATranslucentSphereGetsItsRedLight) {
    // A Skin1 sphere (scale 10: red diffuses furthest) on a diffuse floor under a point light:
    // floor points in the umbra see no light VPL and no floor VPL (coplanar), so without
    // translucent light they are black; with it the sphere's exits light them, red > green > blue.
    auto s = Build(R"(LightSource "point" "rgb I" [10 10 10] "point3 from" [0 4 0]
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-6 -1 -6  6 -1 -6  6 -1 6  -6 -1 6] "integer indices" [0 2 1 0 3 2]
Material "subsurface" "string name" "Skin1" "float scale" 10 "float eta" 1.33
Shape "sphere" "float radius" 1
)");
    std::vector<ShadingPoint> pts;
    for (int k = 0; k < 8; ++k)
        for (float r : {0.4f, 0.7f, 1.0f}) {
            float a = float(k) * 0.785398f;
            pts.push_back(ShadingPoint{Vec3f(r * std::cos(a), -1.f, r * std::sin(a)), Vec3f(0, 1, 0), RGB(0.5f)});
        }
    auto shade = [&](bool on) {
        VplOptions o = Only(0, 0, 4000);
        o.translucentLight = on;
        VplSet v = GenerateVpls(*s, o);
        std::vector<uint32_t> groups(pts.size() + 1);  // one point per group
        std::iota(groups.begin(), groups.end(), 0u);
        std::vector<RGB> L = ExactDiffuseShading(*s, v.vpls, v.clampDistance)(pts, ShadingGroups{groups, {}});
        RGB sum;
        for (const RGB &x : L) sum += x;
        return std::make_pair(sum, v.counts.translucent);
    };
    auto [off, exitsOff] = shade(false);
    auto [on, exitsOn] = shade(true);
    EXPECT_EQ(exitsOff, 0);
    EXPECT_GT(exitsOn, 100);
    EXPECT_GT(on.r, 0);
    EXPECT_LT(off.r, 1e-3 * on.r);
    EXPECT_GT(on.r, 2 * on.g);
    EXPECT_GT(on.g, on.b);
    RecordProperty("umbra_rgb", std::to_string(on.r) + " " + std::to_string(on.g) + " " + std::to_string(on.b));
}

TEST(Vpls, SmallTranslucentObjectGetsItsHitTargetWithUnbiasedPowers) {
    // A point light 2 above a large floor (reflectance 0.5) and a small translucent sphere
    // (radius 0.2, centre 1.8 from the light) that catches ~0.3% of the photons; vpldepth 1.
    // The floor VPLs (normalised by the paths of the first phase) must carry rho I times the
    // floor's solid angle minus the sphere's shadow, the exits (normalised by every path)
    // I phi_T albedo K as in the test above (planar kernel); "translucenthits" H = 1000 gets at
    // least H hits and cuts the exits' standard error against H = 0 (the indirect budget alone).
    // The 2000-wide floor makes RayEpsilon() (1e-4 of the scene radius) 0.14, more than the exit
    // probe's chord: stepping the probe by it lost the probe's second crossings of the sphere and
    // the exits came out ~11% low (2-5 standard errors of one run, for every seed). One run's
    // error is ~3.5%, so the exits are checked on the mean of 16 seeds (error ~0.9%) within 3 of
    // its standard errors, a tolerance below one run's standard error.
    auto s = Build(R"(LightSource "point" "rgb I" [1 1 1] "point3 from" [0 2 0]
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-1000 0 -1000  1000 0 -1000  1000 0 1000  -1000 0 1000] "integer indices" [0 2 1 0 3 2]
Material "subsurface" )" + MediumWithAlbedo({0.8, 0.5, 0.2}, 0.002, 1.33) + R"(
Translate 1.5 1 0
Shape "sphere" "float radius" 0.2
)");
    ASSERT_GT(s->RayEpsilon(), RadialSampler(s->Media()[0]).RMax());  // the case of the bug
    const double eta = 1.33, R = 0.2, D = std::sqrt(1.5 * 1.5 + 1.0);
    const double thetaMax = std::asin(R / D);
    double phiT = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        double th = (i + 0.5) / n * thetaMax;
        double b = D * std::sin(th) / R;
        phiT += FtDielectric(std::sqrt(std::max(0.0, 1 - b * b)), eta) * 2 * kPi * std::sin(th);
    }
    phiT *= thetaMax / n;
    const double capSolidAngle = 2 * kPi * (1 - std::cos(thetaMax));
    const double floorSolidAngle = 2 * kPi * (1 - 2 / std::sqrt(4 + 2 * 1000.0 * 1000.0)) - capSolidAngle;
    const double wantExits = phiT * 0.8 * ExitEnergyFraction(eta), wantFloor = 0.5 * floorSolidAngle;
    struct Run {
        double exits, exitsErr, floor, floorErr;
    };
    auto run = [&](int h, uint64_t seed) {
        VplOptions o = Only(0, 0, 8000);
        o.maxDepth = 1;
        o.translucentSplit = 1;
        o.translucentHits = h;
        o.seed = seed;
        o.kernelGeometry = KernelGeometry::Planar;
        VplSet v = GenerateVpls(*s, o);
        EXPECT_GE(v.counts.translucentHits, h);
        EXPECT_EQ(v.counts.translucent, v.counts.translucentHits);
        EXPECT_GE(v.counts.photonPaths, v.counts.diffusePhotonPaths);
        // Per class: sum of powers and its standard error with the class's path count.
        auto classPower = [&](bool exits, double paths) {
            double sum = 0, sum2 = 0;
            for (const Vpl &l : v.vpls) {
                if (l.type != VplType::Oriented || (Length(l.p - Vec3f(1.5f, 1, 0)) < 0.21f) != exits) continue;
                double p = VplPower(l)[0];
                sum += p;
                sum2 += p * p;
            }
            return std::make_pair(sum, std::sqrt(std::max(0.0, sum2 - sum * sum / paths)));
        };
        auto [exitsP, eErr] = classPower(true, double(v.counts.photonPaths));
        auto [floorP, fErr] = classPower(false, double(v.counts.diffusePhotonPaths));
        return Run{exitsP, eErr, floorP, fErr};
    };
    // H = 0: one run, the budget alone (~50 hits).
    const Run r0 = run(0, 0);
    EXPECT_NEAR(r0.exits, wantExits, 4 * r0.exitsErr + 0.01 * wantExits);
    EXPECT_NEAR(r0.floor, wantFloor, 4 * r0.floorErr + 0.005 * wantFloor);
    // H = 1000: the mean of 16 independent runs; its error is the root sum of squares / 16.
    const int seeds = 16;
    double exits = 0, exitsVar = 0, floor = 0, floorVar = 0, oneRunErr = 0;
    for (int seed = 0; seed < seeds; ++seed) {
        const Run r = run(1000, uint64_t(seed));
        exits += r.exits / seeds;
        exitsVar += r.exitsErr * r.exitsErr / (seeds * seeds);
        floor += r.floor / seeds;
        floorVar += r.floorErr * r.floorErr / (seeds * seeds);
        oneRunErr += r.exitsErr / r.exits / seeds;
        if (seed == 0) EXPECT_LT(r.exitsErr / r.exits, 0.5 * r0.exitsErr / r0.exits);
    }
    const double exitsErr = std::sqrt(exitsVar), floorErr = std::sqrt(floorVar);
    const double exitsTol = 3 * exitsErr + 0.005 * wantExits;  // 0.5%: quadrature, tessellation
    EXPECT_LT(exitsTol, oneRunErr * wantExits);  // a bias of one run's standard error fails
    EXPECT_NEAR(exits, wantExits, exitsTol);
    EXPECT_NEAR(floor, wantFloor, 3 * floorErr + 0.005 * wantFloor);
    RecordProperty("exits_ratio_H1000_16seeds", std::to_string(exits / wantExits));
    RecordProperty("exits_stderr_H1000_16seeds", std::to_string(exitsErr / wantExits));
    RecordProperty("floor_ratio_H1000_16seeds", std::to_string(floor / wantFloor));
}

TEST(Vpls, RadialSamplerMatchesTheClosedFormTotal) {
    for (const char *medium : {"Skin1", "Ketchup", "Marble"}) {
        std::optional<MeasuredMedium> mm = FindMeasuredMedium(medium);
        ASSERT_TRUE(mm.has_value()) << medium;
        MediumCoefficients c;
        c.sigma_a = mm->sigma_a * 10.f;
        c.sigma_s_prime = mm->sigma_s_prime * 10.f;
        DiffusionProfile p = DiffusionProfile::Create(ProfileModel::BetterDipole, c);
        RadialSampler rs(p);
        ASSERT_GT(rs.RMax(), 0);
        RGB total = p.TotalReflectance();
        for (int ch = 0; ch < 3; ++ch) {
            ASSERT_TRUE(rs.Valid(ch));
            EXPECT_NEAR(rs.TabulatedTotal(ch), total[ch], 2e-3 * total[ch]) << medium << " " << ch;
            // Sample() draws from Pdf(): the mean of r over stratified u matches int r Pdf dr.
            const int n = 4096;
            double mean = 0, quad = 0;
            for (int i = 0; i < n; ++i) mean += rs.Sample(ch, (i + 0.5f) / n) / n;
            const int m = 100000;
            for (int i = 0; i < m; ++i) {
                double r = (i + 0.5) / m * rs.RMax();
                quad += r * rs.Pdf(ch, float(r)) * rs.RMax() / m;
            }
            EXPECT_NEAR(mean, quad, 0.01 * quad) << medium << " " << ch;
        }
        EXPECT_EQ(rs.Pdf(0, -1.f), 0);
        EXPECT_EQ(rs.Pdf(0, rs.RMax()), 0);
    }
}

TEST(Vpls, DeterministicAcrossThreadCounts) {
    auto s = Build(std::string(R"(LightSource "infinite" "rgb L" [1 1 1]
AttributeBegin
AreaLightSource "diffuse" "rgb L" [4 4 4]
Shape "trianglemesh" "point3 P" [0 0 1 1 0 1 0 1 1] "integer indices" [0 2 1]
AttributeEnd
AttributeBegin
Material "subsurface" "string name" "Skin1" "float scale" 10
Translate 0 0 -1
Shape "sphere" "float radius" 0.9
AttributeEnd
)") + kFloor);
    VplOptions o = Only(500, 100, 3000);
    o.seed = 7;
    VplSet a, b;
    tbb::task_arena(1).execute([&] { a = GenerateVpls(*s, o); });
    tbb::task_arena(2).execute([&] { b = GenerateVpls(*s, o); });
    ASSERT_EQ(a.vpls.size(), b.vpls.size());
    ASSERT_GT(a.counts.indirect, 0);
    ASSERT_GT(a.counts.translucent, 100);  // the translucent sphere's exits are in the test
    EXPECT_EQ(a.counts.translucent, b.counts.translucent);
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
    EXPECT_TRUE(o.translucentLight);  // the default
    VplSet v = GenerateVpls(*s, o);
    EXPECT_NEAR(v.clampDistance, 0.05f * s->SceneRadius(), 1e-6);
    SceneDescription off = ParseSceneString(
        "Integrator \"dms\" \"bool translucentlight\" false \"integer translucentsplit\" 3\nWorldBegin\n", "off.pbrt");
    EXPECT_FALSE(VplOptionsFromParameters(off.integrator.parameters).translucentLight);
    EXPECT_EQ(VplOptionsFromParameters(off.integrator.parameters).translucentSplit, 3);
    SceneDescription badSplit = ParseSceneString("Integrator \"dms\" \"integer translucentsplit\" 0\nWorldBegin\n", "bad.pbrt");
    EXPECT_THROW(VplOptionsFromParameters(badSplit.integrator.parameters), SceneError);
    SceneDescription bad = ParseSceneString("Integrator \"dms\" \"float vplclamp\" -1\nWorldBegin\n", "bad.pbrt");
    EXPECT_THROW(VplOptionsFromParameters(bad.integrator.parameters), SceneError);
    VplOptions neg;
    neg.envVpls = -1;
    EXPECT_THROW(GenerateVpls(*s, neg), std::invalid_argument);
}

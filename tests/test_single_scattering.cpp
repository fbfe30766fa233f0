// The single-scattering stage (dms/methods/single_scattering.h) against closed forms of the radiative
// transfer equation's single-scatter integral for a flat medium, derived here independently of
// the library's formulation; determinism across thread counts; singleScattering = false leaving
// every method's result untouched; skipped cases; NaN/Inf safety.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <dms/arbree.h>
#include <dms/dual_matrix.h>
#include <dms/diffusion/fresnel.h>
#include <dms/jensen_buhler.h>
#include <dms/reference.h>
#include <dms/methods/single_scattering.h>

#include "dms_test_scene.h"

using namespace dms;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kInf = std::numeric_limits<float>::infinity();

/// A flat medium between z = -thickness and z = 0 (thickness may be +inf: a half-space), one
/// object. Optional opaque blocker: the half-plane x > blockerX at height z = blockerZ > 0.
class SlabVisibility final : public Visibility {
  public:
    float thickness = kInf;
    bool blocker = false;
    float blockerZ = 1, blockerX = 0;
    mutable std::atomic<int64_t> exitCalls{0};

    bool Blocked(Vec3f o, Vec3f d, float tMin, float tMax) const {
        if (!blocker || !(d.z > 0)) return false;
        float s = (blockerZ - o.z) / d.z;
        return s >= tMin && s <= tMax && o.x + d.x * s > blockerX;
    }
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occ) const override {
        for (size_t i = 0; i < rays.size(); ++i)
            occ[i] = Blocked(rays[i].o, rays[i].d, rays[i].tMin, rays[i].tMax) ? 1 : 0;
    }
    bool SupportsExitQueries() const override { return true; }
    void Exit(std::span<const ExitRay> rays, std::span<ExitHit> hits) const override {
        ++exitCalls;
        for (size_t i = 0; i < rays.size(); ++i) {
            const ExitRay &r = rays[i];
            ExitHit h;
            if (r.d.z > 0) {
                h.t = -r.o.z / r.d.z;
                h.n = Vec3f(0, 0, 1);
            } else if (r.d.z < 0 && std::isfinite(thickness)) {
                h.t = (-thickness - r.o.z) / r.d.z;
                h.n = Vec3f(0, 0, -1);
            }
            h.exited = std::isfinite(h.t) && h.t >= r.tMin;
            if (!h.exited) h.t = kInf;
            if (h.exited && r.occlusionEnd > h.t)
                h.occluded = Blocked(r.o + r.d * h.t, r.d, 1e-6f, r.occlusionEnd - h.t);
            hits[i] = h;
        }
    }
};

/// Exit queries on the unit sphere at the origin (the icosphere's limit), occlusion by spheres.
class SphereExitVisibility final : public Visibility {
  public:
    dms_test::SphereVisibility occluders;
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occ) const override {
        occluders.Occluded(rays, occ);
    }
    bool SupportsExitQueries() const override { return true; }
    void Exit(std::span<const ExitRay> rays, std::span<ExitHit> hits) const override {
        for (size_t i = 0; i < rays.size(); ++i) {
            const ExitRay &r = rays[i];
            ExitHit h;
            float b = Dot(r.o, r.d), c = Dot(r.o, r.o) - 1;
            float disc = b * b - c;
            if (disc >= 0) {
                float t = -b + std::sqrt(disc);
                if (t >= r.tMin) {
                    h.t = t;
                    h.exited = 1;
                    h.n = Normalize(r.o + r.d * t);
                    if (r.occlusionEnd > t) {
                        ShadowRay s{r.o + r.d * t, r.d, 1e-4f, r.occlusionEnd - t};
                        uint8_t o = 0;
                        occluders.Occluded({&s, 1}, {&o, 1});
                        h.occluded = o;
                    }
                }
            }
            hits[i] = h;
        }
    }
};

/// A large quad at z = 0 facing +z (only the methods' surface samples use it).
struct Plane {
    std::vector<Vec3f> p{{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}};
    std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
    TranslucentObject Object() const {
        TranslucentObject o;
        o.mesh.positions = p;
        o.mesh.indices = idx;
        o.medium = 0;
        return o;
    }
};

DiffusionProfile Medium(RGB sigma_a, RGB sigma_s, float g, float eta) {
    MediumCoefficients c;
    c.sigma_a = sigma_a;
    c.sigma_s_prime = sigma_s * (1 - g);
    c.eta = eta;
    return DiffusionProfile::Create(ProfileModel::BetterDipole, c).WithScattering({sigma_a, sigma_s, g});
}

CameraSample Looking(Vec3f p, float thetaDeg, float phiDeg = 0) {
    float th = float(thetaDeg * kPi / 180), ph = float(phiDeg * kPi / 180);
    CameraSample c;
    c.p = p;
    c.n = Vec3f(0, 0, 1);
    c.wo = Vec3f(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    return c;
}

Vpl Directional(Vec3f towardsLight, RGB E) {
    Vpl l;
    l.type = VplType::Directional;
    l.p = Normalize(towardsLight);
    l.intensity = E;
    return l;
}

// ---- the closed forms, derived here -----------------------------------------------------------
//
// A flat medium (sigma_s, sigma_t, phase function p) below the plane z = 0, relative index eta.
// Single scattering is radiance that enters, scatters once at depth z and leaves.
//
// Collimated light of irradiance E (normal incidence), arriving at cos(theta_i) outside: the
// boundary transmits the power F_t(theta_i) E cos(theta_i) per unit area; inside, the beam
// travels at theta_t (Snell), so its power per unit area across the beam is
// Phi = F_t E cos(theta_i) / cos(theta_t), and it reaches depth z with e^{-sigma_t z/cos(theta_t)}.
// Per unit length, sigma_s p(angle) Phi is scattered into unit solid angle towards the eye ray.
// The eye ray inside (theta_o', from the outside view angle by Snell) crosses depth z over
// dz/cos(theta_o') and loses e^{-sigma_t z / cos(theta_o')} on the way up. Leaving the medium,
// radiance is multiplied by F_t(theta_o) / eta^2 (L/n^2 is invariant along a ray). So
//   L = F_t(theta_o)/eta^2 * int_0^D sigma_s p Phi e^{-sigma_t z (1/cos t_t + 1/cos t_o')} dz/cos t_o',
// which the test integrates by Simpson's rule in z, to depth D (the slab's thickness).
//
// A uniform sky of radiance L_sky: inside, the radiance arriving from inside direction mu'
// (cosine with the upward normal, mu' above the critical cosine) is eta^2 F_t L_sky (the eta^2
// being the same invariance). The single-scatter source at depth z is then
// sigma_s int p eta^2 F_t L_sky e^{-sigma_t z/mu'} dw', and with the eye ray as above,
// integrating z from 0 to infinity first, for an isotropic p = 1/(4 pi):
//   L = F_t(theta_o) (sigma_s/sigma_t) (1/2) int_{mu_c}^1 F_t(mu'_out) mu'/(mu' + mu_o') dmu'.
// Here eta^2 cancels; the test integrates over mu' by the midpoint rule.

double CosRefr(double cosOut, double eta) { return std::sqrt(1 - (1 - cosOut * cosOut) / (eta * eta)); }

double HG(double cosTheta, double g) {
    return (1 - g * g) / (4 * kPi * std::pow(1 + g * g - 2 * g * cosTheta, 1.5));
}

/// Collimated light from outside direction wl (unit, pointing to the light), eye direction wo.
double CollimatedClosedForm(Vec3f wl, Vec3f wo, double E, double sigma_s, double sigma_t, double g,
                            double eta, double D) {
    const double cosI = wl.z, cosO = wo.z;
    const double cosTI = CosRefr(cosI, eta), cosTO = CosRefr(cosO, eta);
    // Propagation directions inside: the light's, refracted downwards; the eye ray's, upwards.
    auto refractDown = [&](Vec3f w, double cosT) {
        return Vec3f(float(-w.x / eta), float(-w.y / eta), float(-cosT));
    };
    Vec3f light = refractDown(wl, cosTI);
    Vec3f eyeUp = -refractDown(wo, cosTO);
    const double cosScatter = Dot(light, eyeUp);
    const double phi = FtDielectric(cosI, eta) * E * cosI / cosTI;
    const double k = sigma_t * (1 / cosTI + 1 / cosTO);
    const double depth = std::isfinite(D) ? D : 60 / k;
    const int n = 20000;
    double sum = 0, h = depth / n;
    for (int i = 0; i <= n; ++i) {
        double z = i * h, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        sum += w * std::exp(-k * z);
    }
    sum *= h / 3;
    return FtDielectric(cosO, eta) / (eta * eta) * sigma_s * HG(cosScatter, g) * phi * sum / cosTO;
}

double UniformSkyClosedForm(double cosO, double Lsky, double sigma_s, double sigma_t, double eta) {
    const double muO = CosRefr(cosO, eta), muC = std::sqrt(1 - 1 / (eta * eta));
    const int n = 200000;
    double s = 0;
    for (int i = 0; i < n; ++i) {
        double mu = muC + (1 - muC) * (i + 0.5) / n;
        double sinOut2 = eta * eta * (1 - mu * mu);
        if (sinOut2 >= 1) continue;
        s += FtDielectric(std::sqrt(1 - sinOut2), eta) * mu / (mu + muO);
    }
    s *= (1 - muC) / n;
    return FtDielectric(cosO, eta) * sigma_s / sigma_t * 0.5 * s * Lsky;
}

/// N directional VPLs on a Fibonacci sphere, each carrying L 4 pi / N (a uniform sky).
std::vector<Vpl> UniformSky(int N, float L) {
    std::vector<Vpl> v;
    const double golden = kPi * (3 - std::sqrt(5.0));
    for (int k = 0; k < N; ++k) {
        double z = 1 - 2 * (k + 0.5) / N, r = std::sqrt(1 - z * z), ph = golden * k;
        v.push_back(Directional(Vec3f(float(r * std::cos(ph)), float(r * std::sin(ph)), float(z)),
                                RGB(float(L * 4 * kPi / N))));
    }
    return v;
}

struct SceneHolder {
    Plane plane;
    std::vector<TranslucentObject> objects;
    std::vector<DiffusionProfile> media;
    std::vector<Vpl> lights;
    std::vector<CameraSample> cams;
    SceneInput Input(const Visibility *vis) {
        objects = {plane.Object()};
        SceneInput in;
        in.objects = objects;
        in.media = media;
        in.lights = lights;
        in.cameraSamples = cams;
        in.visibility = vis;
        in.sceneRadius = 10;
        return in;
    }
};

/// An icosphere object with one medium, cone lights and camera samples on the mesh.
struct SphereScene {
    dms_test::Mesh mesh;
    std::vector<TranslucentObject> objects;
    std::vector<DiffusionProfile> media;
    std::vector<Vpl> lights;
    std::vector<CameraSample> cams;
    SphereScene(int subdivisions, const DiffusionProfile &medium, int nDirLights, int nPointLights,
                int nCams, uint32_t lightSeed, uint32_t camSeed)
        : mesh(dms_test::Icosphere(subdivisions)) {
        TranslucentObject obj;
        obj.mesh.positions = mesh.positions;
        obj.mesh.indices = mesh.indices;
        objects = {obj};
        media = {medium};
        lights = dms_test::ConeLights(nDirLights, nPointLights, Vec3f(0, 1, 0), 0.3f, 3, 10, lightSeed);
        cams = dms_test::CameraSamplesOnMesh(mesh, nCams, Vec3f(0, 0, 1), 0.f, camSeed);
    }
    SceneInput Input(const Visibility *vis) const {
        SceneInput in;
        in.objects = objects;
        in.media = media;
        in.lights = lights;
        in.cameraSamples = cams;
        in.visibility = vis;
        in.sceneRadius = 3;
        return in;
    }
};

}  // namespace

TEST(SingleScattering, HenyeyGreensteinIsNormalised) {
    for (float g : {-0.7f, 0.f, 0.3f, 0.9f}) {
        const int n = 200000;
        double s = 0;
        for (int i = 0; i < n; ++i) s += HenyeyGreenstein(-1 + 2 * (i + 0.5f) / n, g);
        EXPECT_NEAR(s * 2 * kPi * 2 / n, 1.0, 2e-3) << "g " << g;
    }
    EXPECT_NEAR(HenyeyGreenstein(0.3f, 0.f), 1 / (4 * kPi), 1e-7);
}

TEST(SingleScattering, CollimatedLightOnHalfSpaceAndSlabMatchesClosedForm) {
    // A flat boundary and a directional light: the estimate has zero variance by construction, so
    // it must match the quadrature closely, with and without anisotropy, through thick and thin
    // slabs, for several view and light directions.
    SlabVisibility vis;
    for (float D : {kInf, 0.7f}) {
        vis.thickness = D;
        for (float g : {0.f, 0.6f, -0.4f}) {
            for (auto [thetaL, thetaO, phiO] : {std::array<float, 3>{0, 0, 0}, {40, 20, 180},
                                                std::array<float, 3>{65, 50, 90}}) {
                SceneHolder s;
                // sigma_t is the same in every channel (1.5): then the depth sampling is exact.
                const RGB sa(0.05f, 0.2f, 0.5f), ss(1.45f, 1.3f, 1.f);
                s.media = {Medium(sa, ss, g, 1.3f)};
                float th = float(thetaL * kPi / 180);
                Vec3f wl(std::sin(th), 0, std::cos(th));
                s.lights = {Directional(wl, RGB(2.f))};
                s.cams = {Looking({0.3f, -0.2f, 0}, thetaO, phiO), Looking({-1, 2, 0}, thetaO, phiO)};
                CommonOptions o;
                o.singleScatteringSamples = 4;
                Result r = RenderSingleScattering(s.Input(&vis), o);
                ASSERT_EQ(r.radiance.size(), 2u);
                for (int c = 0; c < 3; ++c) {
                    double want = CollimatedClosedForm(wl, s.cams[0].wo, 2, ss[c], ss[c] + sa[c], g, 1.3, D);
                    EXPECT_NEAR(r.radiance[0][c] / want, 1, 2e-4)
                        << "D " << D << " g " << g << " thetaL " << thetaL << " thetaO " << thetaO << " ch " << c;
                    EXPECT_NEAR(r.radiance[1][c] / want, 1, 2e-4);
                }
                EXPECT_EQ(r.stats.counts.singleScatteringSkipped, 0);
                EXPECT_EQ(r.stats.counts.singleScatteringQueries, 2 * (1 + 4));
            }
        }
    }
}

TEST(SingleScattering, ChromaticCollimatedLightMatchesClosedForm) {
    // sigma_t differs per channel: the depth is sampled from the mixture of the channels'
    // densities (unbiased, no longer zero-variance): many connections, Monte Carlo tolerance.
    SlabVisibility vis;
    SceneHolder s;
    const RGB sa(0.02f, 0.3f, 1.5f), ss(0.5f, 2.f, 4.f);
    s.media = {Medium(sa, ss, 0.5f, 1.4f)};
    Vec3f wl = Normalize(Vec3f(0.5f, 0.2f, 1));
    s.lights = {Directional(wl, RGB(1.f))};
    s.cams = {Looking({0, 0, 0}, 25, 200)};
    CommonOptions o;
    o.singleScatteringSamples = 20000;
    Result r = RenderSingleScattering(s.Input(&vis), o);
    for (int c = 0; c < 3; ++c) {
        double want = CollimatedClosedForm(wl, s.cams[0].wo, 1, ss[c], ss[c] + sa[c], 0.5, 1.4, kInf);
        EXPECT_NEAR(r.radiance[0][c] / want, 1, 0.02) << "channel " << c;
    }
}

TEST(SingleScattering, UniformSkyOnHalfSpaceMatchesClosedForm) {
    // The slab medium (sigma_a 0.05, sigma_s 1 /mm, g 0, eta 1.3) under a uniform sky of
    // radiance 1 seen from above, and at 45 degrees; the sky is 8192 directional VPLs.
    SlabVisibility vis;
    SceneHolder s;
    s.media = {Medium(RGB(0.05f), RGB(1.f), 0, 1.3f)};
    s.lights = UniformSky(8192, 1);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-4, 4);
    for (float thetaO : {0.f, 45.f}) {
        s.cams.clear();
        for (int i = 0; i < 256; ++i) s.cams.push_back(Looking({u(rng), u(rng), 0}, thetaO, 30));
        CommonOptions o;
        Result r = RenderSingleScattering(s.Input(&vis), o);
        double mean = 0;
        for (const RGB &L : r.radiance) mean += L.g;
        mean /= double(r.radiance.size());
        double want = UniformSkyClosedForm(std::cos(thetaO * kPi / 180), 1, 1, 1.05, 1.3);
        EXPECT_NEAR(mean / want, 1, 0.01) << "theta_o " << thetaO << ": " << mean << " vs " << want;
        RecordProperty(thetaO == 0 ? "sky_top" : "sky_45", std::to_string(mean) + " vs " + std::to_string(want));
        if (thetaO == 0) {
            EXPECT_NEAR(want, 0.0709, 5e-4);  // the slab's single-scatter share
        }
    }
}

TEST(SingleScattering, OccludedLightContributesNothing) {
    SlabVisibility vis;
    vis.blocker = true;
    vis.blockerZ = 2;
    vis.blockerX = 0;  // x > 0 at z = 2 is opaque
    SceneHolder s;
    s.media = {Medium(RGB(0.1f), RGB(2.f), 0, 1.4f)};
    s.lights = {Directional(Vec3f(1, 0, 1), RGB(1.f))};  // towards +x: blocked for x > -2
    s.cams = {Looking({-5, 0, 0}, 0), Looking({1, 0, 0}, 0)};
    CommonOptions o;
    Result r = RenderSingleScattering(s.Input(&vis), o);
    EXPECT_GT(r.radiance[0].r, 0);
    EXPECT_EQ(r.radiance[1].r, 0);
}

TEST(SingleScattering, DeterministicAcrossThreadCounts) {
    SphereExitVisibility vis;
    vis.occluders.spheres = {{Vec3f(0, 2, 0.5f), 0.5f}};
    const SphereScene scene(3, Medium(RGB(0.5f, 1, 2), RGB(20, 18, 15), 0.3f, 1.33f), 200, 50, 3000,
                            7, 11);
    const std::vector<CameraSample> &cams = scene.cams;
    SceneInput in = scene.Input(&vis);
    CommonOptions o;
    o.vplClampDistance = 0.05f;
    o.nthreads = 1;
    Result a = RenderSingleScattering(in, o);
    o.nthreads = 2;
    Result b = RenderSingleScattering(in, o);
    o.nthreads = 3;
    Result c = RenderSingleScattering(in, o);
    ASSERT_EQ(a.radiance.size(), cams.size());
    int64_t nonzero = 0;
    for (size_t i = 0; i < cams.size(); ++i) {
        for (int ch = 0; ch < 3; ++ch) {
            EXPECT_EQ(a.radiance[i][ch], b.radiance[i][ch]) << i;
            EXPECT_EQ(a.radiance[i][ch], c.radiance[i][ch]) << i;
        }
        nonzero += a.radiance[i].g > 0;
    }
    EXPECT_GT(nonzero, int64_t(cams.size()) / 4);
    EXPECT_EQ(a.stats.counts.singleScatteringQueries, b.stats.counts.singleScatteringQueries);
    EXPECT_EQ(a.stats.counts.nonfinite, 0);
    // Another seed changes the estimate, but not its mean by much.
    o.seed = 99;
    Result d = RenderSingleScattering(in, o);
    double ma = 0, md = 0;
    int differ = 0;
    for (size_t i = 0; i < cams.size(); ++i) {
        ma += a.radiance[i].g;
        md += d.radiance[i].g;
        differ += a.radiance[i].g != d.radiance[i].g;
    }
    EXPECT_GT(differ, 0);
    EXPECT_NEAR(md / ma, 1, 0.05);
}

TEST(SingleScattering, EveryMethodAddsTheSameTermAndOffLeavesItsResult) {
    // R(on) == R(off) + RenderSingleScattering, bit for bit, for every method; off issues no exit
    // query (the multiple-scattering result is computed exactly as before the stage existed).
    SphereExitVisibility vis;
    const SphereScene scene(2, Medium(RGB(0.5f, 1, 2), RGB(20, 18, 15), 0.f, 1.3f), 40, 10, 300, 5,
                            13);
    const std::vector<CameraSample> &cams = scene.cams;
    SceneInput in = scene.Input(&vis);
    CommonOptions on;
    on.surfaceSamplesPerObject = 400;
    on.nthreads = 2;
    CommonOptions off = on;
    off.singleScattering = false;
    Result ss = RenderSingleScattering(in, on);
    auto check = [&](const char *name, const Result &a, const Result &b) {
        ASSERT_EQ(a.radiance.size(), cams.size()) << name;
        ASSERT_EQ(b.radiance.size(), cams.size()) << name;
        for (size_t i = 0; i < cams.size(); ++i)
            for (int c = 0; c < 3; ++c)
                ASSERT_EQ(a.radiance[i][c], b.radiance[i][c] + ss.radiance[i][c]) << name << " " << i;
        EXPECT_EQ(b.stats.counts.singleScatteringQueries, 0) << name;
        EXPECT_EQ(b.stats.seconds.singleScattering, 0) << name;
        EXPECT_EQ(a.stats.counts.singleScatteringQueries, ss.stats.counts.singleScatteringQueries) << name;
    };
    check("dms", RenderDualMatrix(in, on, {}), RenderDualMatrix(in, off, {}));
    check("jb", RenderJensenBuhler(in, on, {}), RenderJensenBuhler(in, off, {}));
    check("arbree", RenderArbree(in, on, {}), RenderArbree(in, off, {}));
    check("reference", RenderReference(in, on), RenderReference(in, off));
    double sum = 0;
    for (const RGB &L : ss.radiance) sum += L.r;
    EXPECT_GT(sum, 0);
}

TEST(SingleScattering, SkippedWithoutExitQueriesOrCoefficients) {
    SceneHolder s;
    s.media = {Medium(RGB(0.05f), RGB(1.f), 0, 1.3f)};
    s.lights = {Directional(Vec3f(0, 0, 1), RGB(1.f))};
    s.cams = {Looking({0, 0, 0}, 0), Looking({1, 0, 0}, 30)};
    dms_test::SphereVisibility noExit;  // occlusion only
    CommonOptions o;
    Result r = RenderSingleScattering(s.Input(&noExit), o);
    EXPECT_EQ(r.stats.counts.singleScatteringSkipped, 2);
    EXPECT_EQ(r.radiance[0].r, 0);
    // A fitted profile has no coefficients; WithoutScattering removes them.
    SlabVisibility vis;
    s.media = {s.media[0].WithoutScattering()};
    r = RenderSingleScattering(s.Input(&vis), o);
    EXPECT_EQ(r.stats.counts.singleScatteringSkipped, 2);
    FittedProfileParams fp;
    fp.model = FittedModel::Burley;
    for (auto &c : fp.channels) c = FittedChannel{{0.5}, {1.0}};
    EXPECT_EQ(DiffusionProfile::FromFitted(fp).Scattering(), nullptr);
    // Reduced coefficients alone: g = 0, sigma_s = sigma_s'.
    MediumCoefficients mc{RGB(0.1f), RGB(2.f), 1.3f};
    const DiffusionProfile reduced = DiffusionProfile::Create(ProfileModel::Dipole, mc);
    const ScatteringCoefficients *sc = reduced.Scattering();
    ASSERT_NE(sc, nullptr);
    EXPECT_EQ(sc->g, 0);
    EXPECT_EQ(sc->sigma_s.r, 2.f);
    EXPECT_THROW(DiffusionProfile::FromFitted(fp).WithScattering({RGB(0.1f), RGB(1.f), 1.f}),
                 std::invalid_argument);
    EXPECT_THROW(DiffusionProfile::FromFitted(fp).WithScattering({RGB(0.f), RGB(0.f), 0.f}),
                 std::invalid_argument);
    o.singleScatteringSamples = 0;
    EXPECT_THROW(RenderSingleScattering(s.Input(&vis), o), std::invalid_argument);
}

TEST(SingleScattering, NonFiniteInputsGiveFiniteResults) {
    SlabVisibility vis;
    SceneHolder s;
    s.media = {Medium(RGB(0.05f), RGB(1.f), 0.2f, 1.3f)};
    const float nan = std::numeric_limits<float>::quiet_NaN();
    s.lights = {Directional(Vec3f(0, 0, 1), RGB(1.f)), Directional(Vec3f(0, 0, 1), RGB(nan, 1, 1)),
                Directional(Vec3f(0, 0, 1), RGB(kInf)), Directional(Vec3f(nan, 0, 1), RGB(1.f))};
    Vpl point;
    point.type = VplType::Oriented;
    point.p = Vec3f(0, 0, 1e-30f);  // touching the surface
    point.n = Vec3f(0, 0, -1);
    point.intensity = RGB(1e30f);
    s.lights.push_back(point);
    CameraSample bad = Looking({0, 0, 0}, 0);
    bad.n = Vec3f(nan, 0, 1);
    CameraSample grazing = Looking({0, 0, 0}, 90);
    s.cams = {Looking({0, 0, 0}, 0), bad, grazing, Looking({0, 0, 0}, 80)};
    CommonOptions o;
    Result r = RenderSingleScattering(s.Input(&vis), o);
    for (const RGB &L : r.radiance) {
        EXPECT_TRUE(IsFinite(L));
        EXPECT_GE(L.r, 0);
    }
    EXPECT_GT(r.radiance[0].r, 0);
    EXPECT_EQ(r.radiance[1].r, 0);
    // Every light non-finite or absent: zero, no crash.
    s.lights = {Directional(Vec3f(0, 0, 1), RGB(nan))};
    r = RenderSingleScattering(s.Input(&vis), o);
    EXPECT_EQ(r.radiance[0].r, 0);
    s.lights.clear();
    r = RenderSingleScattering(s.Input(&vis), o);
    EXPECT_EQ(r.radiance[0].r, 0);
}

// Absolute check of the whole dms_render pipeline (parser, Fresnel, exit factor, film) on the
// validation slab (data/scenes/validation/slab.pbrt), against numbers this file computes from
// the physics independently of the library:
//
//  * the diffusion closed form of the slab under a uniform sky, written out here from the formulas
//    (exact Fresnel by quadrature, the better dipole's total diffuse reflectance, the exit factor);
//  * the value of Mitsuba 3's volumetric path tracer for the same slab (see kMitsubaSlab).
//
// The slab is 60 x 60 x 20 mm, sigma_a 0.05 /mm, sigma_s 1 /mm, g 0, eta 1.3, under a sky of
// radiance 1, seen from straight above; its diffusion length 1/sigma_tr = 2.5 mm is small against
// the thickness and the distance to the edges, so it is a semi-infinite medium here.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <dms_pbrt/image.h>

namespace fs = std::filesystem;

namespace {

const std::string kSlab = std::string(DMS_SOURCE_DIR) + "/data/scenes/validation/slab.pbrt";

// ---- the physics, written out here (not the library's code) ----------------------------------

/// Unpolarized Fresnel reflectance for light going from index 1 into index eta (relative index
/// n_t / n_i = eta), at incidence cosine mu; 1 beyond the critical angle.
double Fresnel(double mu, double eta) {
    double sin2t = (1 - mu * mu) / (eta * eta);
    if (sin2t >= 1) return 1;
    double cost = std::sqrt(1 - sin2t);
    double rs = (mu - eta * cost) / (mu + eta * cost);
    double rp = (eta * mu - cost) / (eta * mu + cost);
    return 0.5 * (rs * rs + rp * rp);
}

/// n-th Fresnel moment int_0^1 F(mu, eta) mu^n dmu by the midpoint rule (200,000 intervals:
/// the integrand has a kink at the critical angle; the error is below 1e-8).
double FresnelMoment(int n, double eta) {
    const int N = 200000;
    double s = 0;
    for (int i = 0; i < N; ++i) {
        double mu = (i + 0.5) / N;
        s += Fresnel(mu, eta) * std::pow(mu, n);
    }
    return s / N;
}

struct SlabClosedForm {
    double specular;      ///< F_r(0): the mirror image of the uniform sky
    double Rd;            ///< better dipole's total diffuse reflectance
    double transmitted;   ///< fraction of the sky's irradiance pi L that enters: 1 - 2 C1_ext
    double Ft0;           ///< exit transmittance at normal view
    /// Radiance leaving the top face straight up, under sky radiance 1:
    ///   "jensen":     F_r(0) + (1/pi) F_t(0) * R_d * pi (1 - 2C1_ext)     (Eq. 3 as written)
    ///   "normalized": F_r(0) + (1/pi) F_t(0) * R_d * pi (1 - 2C1_ext) / (1 - 2C1_ext)
    double Radiance(bool normalized) const {
        double ms = Ft0 * Rd * transmitted;
        return specular + (normalized ? ms / transmitted : ms);
    }
};

/// d'Eon's better dipole (Grosjean's D, moment boundary condition A = (1 + 3C2)/(1 - 2C1),
/// exitance C_phi phi + C_E E_n), integrated over the plane in closed form:
///   R_d = (a'^2/2) [ C_phi/(D s_tr) (e^{-s_tr z_r} - e^{-s_tr(z_r + 2 z_b)})
///                  + C_E (e^{-s_tr z_r} + e^{-s_tr(z_r + 2 z_b)}) ],
/// z_r = 1/s_t', z_b = 2 A D, C_phi = (1 - 2C1)/4, C_E = (1 - 3C2)/2 with the moments of light
/// inside the medium (relative index 1/eta). Transmitted irradiance: the sky's pi L times
/// 1 - 2 C1 of light coming from outside (relative index eta).
SlabClosedForm Slab(double sigma_a, double sigma_s, double eta) {
    double st = sigma_a + sigma_s, alpha = sigma_s / st;
    double D = (2 * sigma_a + sigma_s) / (3 * st * st);
    double str = std::sqrt(sigma_a / D);
    double twoC1 = 2 * FresnelMoment(1, 1 / eta), threeC2 = 3 * FresnelMoment(2, 1 / eta);
    double A = (1 + threeC2) / (1 - twoC1), zr = 1 / st, zb = 2 * A * D;
    double Cphi = (1 - twoC1) / 4, CE = (1 - threeC2) / 2;
    double e1 = std::exp(-str * zr), e2 = std::exp(-str * (zr + 2 * zb));
    SlabClosedForm c;
    c.Rd = alpha * alpha / 2 * (Cphi / (D * str) * (e1 - e2) + CE * (e1 + e2));
    c.transmitted = 1 - 2 * FresnelMoment(1, eta);
    c.specular = Fresnel(1, eta);
    c.Ft0 = 1 - c.specular;
    return c;
}

// ---- running dms_render ------------------------------------------------------------------------

/// Mean of the slab's centre (the middle 16 x 16 pixels of the 64 x 64 image, about 4.4 mm
/// across) rendered by dms_render with `args`.
double RenderSlabCentre(const std::string &args) {
    static std::map<std::string, double> cache;  // the tests share renders of the same settings
    if (auto it = cache.find(args); it != cache.end()) return it->second;
    fs::path dir = fs::temp_directory_path() / ("dms_validation_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    fs::path exr = dir / "slab.exr";
    std::string cmd = std::string(DMS_RENDER_EXE) + " " + kSlab + " --quiet --outfile " +
                      exr.string() + " --cropwindow 0.375 0.625 0.375 0.625 " + args + " >" +
                      (dir / "log").string() + " 2>&1";
    int rc = std::system(cmd.c_str());
    std::ifstream log(dir / "log");
    std::stringstream ss;
    ss << log.rdbuf();
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd << "\n" << ss.str();
    dms::pbrt::Image img = dms::pbrt::ReadImage(exr.string());
    double sum = 0;
    for (const dms::RGB &p : img.pixels) sum += (double(p.r) + p.g + p.b) / 3;
    fs::remove_all(dir);
    return cache[args] = sum / double(img.pixels.size());
}

// Fast settings: 256 directional VPLs for the uniform sky (its irradiance integral is smooth;
// the quadrature error of a stratified sphere of 256 directions is far below 1%), 1 sample per
// pixel; the default sample spacing and everything else as a user gets it.
const std::string kFast = "--spp 1 --set envvpls=256";
/// The diffusion model alone (the closed form and Mitsuba's multiple scattering).
const std::string kFastMs = kFast + " --set singlescattering=false";

}  // namespace

TEST(ValidationSlab, ClosedFormItself) {
    // The moments of light inside (eta 1.3) against d'Eon & Irving's (2011) published polynomial
    // fits for eta >= 1, within the fits' accuracy (about 1e-3 for 2C1, 5e-3 for 3C2).
    double e = 1.3;
    double fit2C1 = -9.23372 + e * (22.2272 + e * (-20.9292 + e * (10.2291 + e * (-2.54396 + e * 0.254913))));
    double fit3C2 = -1641.1 + 135.926 / (e * e * e) - 656.175 / (e * e) + 1376.53 / e +
                    e * (1213.67 + e * (-568.556 + e * (164.798 + e * (-27.0181 + e * 1.91826))));
    EXPECT_NEAR(2 * FresnelMoment(1, 1 / e), fit2C1, 1.5e-3);
    EXPECT_NEAR(3 * FresnelMoment(2, 1 / e), fit3C2, 5e-3);
    SlabClosedForm c = Slab(0.05, 1.0, 1.3);
    EXPECT_NEAR(c.specular, 0.09 / 5.29, 1e-12);
    // As albedo -> 1 the better dipole reflects everything (R_d -> 1 for any eta).
    EXPECT_NEAR(Slab(1e-9, 1.0, 1.3).Rd, 1.0, 1e-3);
    EXPECT_GT(c.Rd, 0.3);
    EXPECT_LT(c.Rd, 0.45);
}

// The host against the closed form of its own model: this is where a wrong Fresnel factor, a
// lost pi, a wrong exit normalisation, an envmap/irradiance or film scale error shows. Tolerance
// 3%: the mean over the centre still moves by up to ~3% with the sample spacing (Monte Carlo
// sample areas, point-evaluated R_d near samples; issue 13's grain table), everything else
// (256 sky VPLs, view angles up to 1.3 degrees in the crop, the finite slab, the moment fits the
// library uses instead of quadrature) is below 0.5%.
TEST(ValidationSlab, DmsRenderMatchesDiffusionClosedForm) {
    SlabClosedForm c = Slab(0.05, 1.0, 1.3);
    for (bool normalized : {false, true}) {
        double expected = c.Radiance(normalized);
        // "jensen" is the default (docs/design.md, "Exit term"): rendered without --set.
        double got = RenderSlabCentre(kFastMs + std::string(normalized ? " --set exitnormalization=normalized" : ""));
        std::printf("slab centre, exit %s: dms_render %.4f, closed form %.4f (%+.2f%%)\n",
                    normalized ? "normalized" : "jensen", got, expected, 100 * (got / expected - 1));
        EXPECT_NEAR(got / expected, 1.0, 0.03)
            << (normalized ? "normalized" : "jensen") << ": dms_render " << got
            << ", closed form " << expected << " (specular " << c.specular << ", R_d " << c.Rd
            << ", transmitted " << c.transmitted << ")";
    }
}

// Numbers produced by Mitsuba 3.9.1 (volpath, scalar_rgb) for this slab as a homogeneous medium
// inside a smooth dielectric: 0.4261 +- 0.0004 in total at 1,024 spp (issue 13), of which the
// paths with exactly one scattering event (single scattering: --max-depth 4 minus
// --max-depth 2 of scripts/to_mitsuba.py, 256 spp, centre 16x16 pixels) are 0.0708.
constexpr double kMitsubaSlab = 0.4261;
constexpr double kMitsubaSlabSingle = 0.0708;

// dms_render's diffusion term models multiple scattering only, so it is compared with the path
// tracer without its single scattering: 0.4261 - 0.0708 = 0.3553. Tolerance 6%: the diffusion
// closed form itself is +3.2% above the path tracer's multiple scattering at this albedo
// (docs/validation.md, slab table), and the host's mean over the centre moves by up to 3% with
// the sample spacing (see above). The 3% target on the total is checked by the heavy
// test validation_mitsuba. Rendered with single scattering switched off.
TEST(ValidationSlab, DmsRenderAgainstMitsubaMultipleScattering) {
    double got = RenderSlabCentre(kFastMs);
    double expected = kMitsubaSlab - kMitsubaSlabSingle;
    std::printf("slab centre: dms_render %.4f, Mitsuba without single scattering %.4f (%+.2f%%)\n",
                got, expected, 100 * (got / expected - 1));
    EXPECT_NEAR(got / expected, 1.0, 0.06) << "dms_render " << got << ", Mitsuba " << expected;
}

// The single-scattering term (on minus off, same seed) against Mitsuba's paths with exactly one
// scattering event (its closed form, 0.0709, is derived in test_single_scattering.cpp). The
// total is printed: it carries the diffusion term's bias (previous test), which the 3%
// target on the total leaves to the exit term and the grain work; validation_mitsuba checks it.
TEST(ValidationSlab, DmsRenderSingleScatteringAgainstMitsuba) {
    double on = RenderSlabCentre(kFast), off = RenderSlabCentre(kFastMs);
    std::printf("slab centre: single scattering %.4f (Mitsuba %.4f), total %.4f (Mitsuba %.4f, %+.2f%%)\n",
                on - off, kMitsubaSlabSingle, on, kMitsubaSlab, 100 * (on / kMitsubaSlab - 1));
    EXPECT_NEAR((on - off) / kMitsubaSlabSingle, 1.0, 0.03);
}

// ---- the curved body: a sphere a few diffusion lengths across (data/scenes/validation/sky_sphere.pbrt)

namespace {

/// Whole-image mean of data/scenes/validation/sky_sphere.pbrt (32 x 32, the sphere's central cap)
/// rendered by dms_render with `args`.
double RenderSkySphere(const std::string &args) {
    const std::string scene = std::string(DMS_SOURCE_DIR) + "/data/scenes/validation/sky_sphere.pbrt";
    fs::path dir = fs::temp_directory_path() / ("dms_validation_sphere_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    fs::path exr = dir / "sphere.exr";
    std::string cmd = std::string(DMS_RENDER_EXE) + " " + scene + " --quiet --outfile " + exr.string() +
                      " " + args + " >" + (dir / "log").string() + " 2>&1";
    int rc = std::system(cmd.c_str());
    std::ifstream log(dir / "log");
    std::stringstream ss;
    ss << log.rdbuf();
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd << "\n" << ss.str();
    dms::pbrt::Image img = dms::pbrt::ReadImage(exr.string());
    double sum = 0;
    for (const dms::RGB &p : img.pixels) sum += (double(p.r) + p.g + p.b) / 3;
    fs::remove_all(dir);
    return sum / double(img.pixels.size());
}

// Mitsuba 3.9.1 (volpath, scalar_rgb, 512 spp, scripts/to_mitsuba.py) of sky_sphere.pbrt: a
// sphere of the slab's medium, radius 10 mm (about 4 diffusion lengths), under a uniform sky of
// radiance 1; whole-image mean (docs/validation.md, sky_sphere table). The slab gives 0.4261:
// the finite body adds 21%, all of it multiple scattering.
constexpr double kMitsubaSkySphere = 0.5172;

}  // namespace

// The oriented kernel (the default) carries the finite body's multiple scattering: within 6% of
// the path tracer (measured +2.6%; the planar-limit bias of the host on the slab is of the same
// size). The paper's planar kernel cannot see the body's size (-14%): the test fails if the
// curved-body correction is lost or the switch stops switching.
TEST(ValidationSkySphere, OrientedKernelMatchesMitsubaPlanarDoesNot) {
    const double oriented = RenderSkySphere(kFast), planar = RenderSkySphere(kFast + " --set kernel=planar");
    std::printf("sky_sphere: oriented %.4f (%+.1f%%), planar %.4f (%+.1f%%), Mitsuba %.4f\n", oriented,
                100 * (oriented / kMitsubaSkySphere - 1), planar, 100 * (planar / kMitsubaSkySphere - 1),
                kMitsubaSkySphere);
    EXPECT_NEAR(oriented / kMitsubaSkySphere, 1.0, 0.06);
    EXPECT_LT(planar / kMitsubaSkySphere, 0.90);
}

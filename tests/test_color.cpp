// Spectrum -> linear sRGB: CIE fit sanity, rgb passthrough, flat spectra, blackbodies,
// illuminant luminance normalisation, named spectra.
#include <gtest/gtest.h>

#include <cmath>

#include <dms_pbrt/color.h>
#include <dms_pbrt/parser.h>

using namespace dms;
using namespace dms::pbrt;

TEST(Color, CmfFitMatchesTabulatedValues) {
    // CIE 1931 2-degree table values (CIE 15): ybar(555) = 1.0 (peak ~ 0.99997), xbar(600) =
    // 1.0622, zbar(450) = 1.7471, ybar(500) = 0.3230. The WSS 2013 fit is within a few percent.
    EXPECT_NEAR(CieCmf(555)[1], 1.0, 0.02);
    EXPECT_NEAR(CieCmf(600)[0], 1.0622, 0.03);
    EXPECT_NEAR(CieCmf(450)[2], 1.7471, 0.05);
    EXPECT_NEAR(CieCmf(500)[1], 0.3230, 0.02);
    // int ybar over 360..830 nm = 106.857 (pbrt-v4's CIE_Y_integral).
    double y = 0;
    for (int l = 360; l <= 830; ++l) y += CieCmf(l)[1];
    EXPECT_NEAR(y, 106.857, 0.5);
}

TEST(Color, SrgbMatrixRoundTripAndWhite) {
    RGB c(0.2f, 0.5f, 0.9f);
    RGB back = XyzToLinearSrgb(LinearSrgbToXyz(c));
    EXPECT_NEAR(back.r, c.r, 1e-5);
    EXPECT_NEAR(back.g, c.g, 1e-5);
    EXPECT_NEAR(back.b, c.b, 1e-5);
    // D65 white (0.95047, 1, 1.08883) -> (1, 1, 1)
    RGB w = XyzToLinearSrgb({0.95047, 1.0, 1.08883});
    EXPECT_NEAR(w.r, 1, 1e-3);
    EXPECT_NEAR(w.g, 1, 1e-3);
    EXPECT_NEAR(w.b, 1, 1e-3);
    EXPECT_NEAR(LinearSrgbToXyz(RGB(1.f))[1], 1.0, 1e-6);  // Y of white = 1
}

TEST(Color, FlatSpectrumGivesEqualRgb) {
    for (double v : {0.0, 0.18, 0.5, 1.0}) {
        auto s = PiecewiseLinearSpectrum::FromInterleaved({400, v, 550, v, 700, v}, nullptr);
        ASSERT_TRUE(s);
        RGB c = SpectrumToRgb(*s, SpectrumType::Albedo);
        EXPECT_NEAR(c.r, v, 1e-5);
        EXPECT_NEAR(c.g, v, 1e-5);
        EXPECT_NEAR(c.b, v, 1e-5);
    }
    // A single sample is a constant spectrum.
    auto one = PiecewiseLinearSpectrum::FromInterleaved({550, 0.3}, nullptr);
    ASSERT_TRUE(one);
    EXPECT_NEAR(SpectrumToRgb(*one, SpectrumType::Unbounded).b, 0.3, 1e-5);
}

TEST(Color, RgbPassthroughInParameters) {
    SceneDescription s = ParseSceneString(
        "WorldBegin\nAreaLightSource \"diffuse\" \"rgb L\" [ 1 1 1 ]\nMaterial \"diffuse\" \"rgb "
        "reflectance\" [ 0.1 0.7 0.3 ]\nLightSource \"point\" \"rgb I\" [ 3 2 1 ]\n",
        "c.pbrt");
    RGB l = s.areaLights[0].parameters.GetOneRGB("L", RGB(0.f), SpectrumType::Illuminant);
    EXPECT_EQ(l, RGB(1, 1, 1));  // an "rgb L [1 1 1]" light stays (1,1,1)
    RGB r = s.materials[1].parameters.GetOneRGB("reflectance", RGB(0.f), SpectrumType::Albedo);
    EXPECT_EQ(r, RGB(0.1f, 0.7f, 0.3f));
    EXPECT_EQ(s.lights[0].parameters.GetOneRGB("I", RGB(0.f), SpectrumType::Illuminant), RGB(3, 2, 1));
}

TEST(Color, BlackbodyChromaticityAndNormalisation) {
    // 6500 K is close to D65 white: roughly equal channels.
    RGB w = BlackbodyToRgb(6500, SpectrumType::Illuminant);
    EXPECT_NEAR(Luminance(w), 1.f, 1e-5f);
    EXPECT_NEAR(w.r, 1, 0.08);
    EXPECT_NEAR(w.g, 1, 0.08);
    EXPECT_NEAR(w.b, 1, 0.08);
    // Low temperatures are red, high are blue; luminance always 1 for illuminants.
    RGB warm = BlackbodyToRgb(2700, SpectrumType::Illuminant);
    RGB cool = BlackbodyToRgb(12000, SpectrumType::Illuminant);
    EXPECT_GT(warm.r, warm.g);
    EXPECT_GT(warm.g, warm.b);
    EXPECT_GT(cool.b, cool.r);
    EXPECT_NEAR(Luminance(warm), 1.f, 1e-5f);
    EXPECT_NEAR(Luminance(cool), 1.f, 1e-5f);
    // Planck's law at the Wien peak: for 5778 K, lambda_max = 501.5 nm.
    double lmax = 2.8977721e-3 / 5778 * 1e9;
    EXPECT_NEAR(lmax, 501.5, 0.1);
    EXPECT_GT(PlanckRadiance(lmax, 5778), PlanckRadiance(lmax - 20, 5778));
    EXPECT_GT(PlanckRadiance(lmax, 5778), PlanckRadiance(lmax + 20, 5778));
    EXPECT_EQ(PlanckRadiance(500, 0), 0.0);
    // Non-illuminant blackbody: normalised to peak 1, so a 6500 K "albedo" is below 1 and >0.
    RGB a = BlackbodyToRgb(6500, SpectrumType::Unbounded);
    EXPECT_GT(a.g, 0.5f);
    EXPECT_LE(a.g, 1.0f);
}

TEST(Color, IlluminantSpectraNormalisedToLuminanceOne) {
    auto flat = PiecewiseLinearSpectrum::FromInterleaved({300, 7, 800, 7}, nullptr);
    RGB e = SpectrumToRgb(*flat, SpectrumType::Illuminant);
    EXPECT_NEAR(Luminance(e), 1.f, 1e-5f);
    EXPECT_GT(e.r, e.b);  // illuminant E is pinkish relative to D65
    auto d65 = NamedSpectrum("stdillum-D65");
    ASSERT_TRUE(d65);
    RGB w = SpectrumToRgb(*d65, SpectrumType::Illuminant);
    EXPECT_NEAR(w.r, 1, 1e-5);
    EXPECT_NEAR(w.g, 1, 1e-5);
    EXPECT_NEAR(w.b, 1, 1e-5);
    // Scaling an illuminant spectrum does not change the result (scale is applied by the light).
    auto dbl = PiecewiseLinearSpectrum::FromInterleaved({400, 2, 500, 16, 600, 31.2, 700, 36.8}, nullptr);
    auto one = PiecewiseLinearSpectrum::FromInterleaved({400, 1, 500, 8, 600, 15.6, 700, 18.4}, nullptr);
    RGB a = SpectrumToRgb(*dbl, SpectrumType::Illuminant), b = SpectrumToRgb(*one, SpectrumType::Illuminant);
    EXPECT_NEAR(a.r, b.r, 1e-5);
    EXPECT_NEAR(a.b, b.b, 1e-5);
    // Illuminant A (2856 K) is close to a 2856 K blackbody.
    RGB ia = SpectrumToRgb(*NamedSpectrum("stdillum-A"), SpectrumType::Illuminant);
    RGB bb = BlackbodyToRgb(2856, SpectrumType::Illuminant);
    EXPECT_NEAR(ia.r, bb.r, 0.02);
    EXPECT_NEAR(ia.b, bb.b, 0.02);
}

TEST(Color, NamedSpectra) {
    auto bk7 = NamedSpectrum("glass-BK7");
    ASSERT_TRUE(bk7);
    EXPECT_NEAR((*bk7)(587.6), 1.5168, 2e-4);  // n_d of N-BK7
    RGB eta = SpectrumToRgb(*bk7, SpectrumType::Unbounded);
    EXPECT_NEAR(eta.g, 1.5168, 0.005);
    EXPECT_GT(eta.b, eta.r);  // normal dispersion
    EXPECT_FALSE(NamedSpectrum("metal-Au-eta"));
    EXPECT_EQ(NamedSpectrumNames().size(), 3u);
}

TEST(Color, SampledSpectrumValidation) {
    std::string why;
    EXPECT_FALSE(PiecewiseLinearSpectrum::FromInterleaved({}, &why));
    EXPECT_FALSE(PiecewiseLinearSpectrum::FromInterleaved({400, 1, 500}, &why));
    EXPECT_FALSE(PiecewiseLinearSpectrum::FromInterleaved({500, 1, 400, 1}, &why));
    EXPECT_NE(why.find("strictly increasing"), std::string::npos);
    EXPECT_FALSE(PiecewiseLinearSpectrum::FromInterleaved({-5, 1, 400, 1}, &why));
    EXPECT_FALSE(PiecewiseLinearSpectrum::FromInterleaved({400, NAN, 500, 1}, &why));
    auto s = PiecewiseLinearSpectrum::FromInterleaved({400, 0, 500, 1}, &why);
    ASSERT_TRUE(s);
    EXPECT_NEAR((*s)(450), 0.5, 1e-12);
    EXPECT_EQ((*s)(380), 0.0);   // extended with the end value (0)
    EXPECT_EQ((*s)(800), 1.0);   // extended with the end value (1)
}

// Environment maps (dms_pbrt/envmap.h): the two sphere parameterisations, lookups, importance
// sampling (pdf normalisation, sample/pdf consistency, chi-square) and the mean radiance.
#include <dms_pbrt/envmap.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "shared_data.h"

using namespace dms;
using namespace dms::pbrt;

namespace {

constexpr double kPi = std::numbers::pi;

// Integral over the unit sphere of g by the midpoint rule in (theta, phi) -- independent of
// both mappings under test.
double IntegrateSphere(const std::function<double(Vec3f)> &g, int nTheta = 800) {
    const int nPhi = 2 * nTheta;
    const double dt = kPi / nTheta, dp = 2 * kPi / nPhi;
    double sum = 0;
    for (int i = 0; i < nTheta; ++i) {
        double theta = (i + 0.5) * dt, st = std::sin(theta), ct = std::cos(theta);
        double row = 0;
        for (int j = 0; j < nPhi; ++j) {
            double phi = (j + 0.5) * dp;
            row += g(Vec3f(float(st * std::cos(phi)), float(st * std::sin(phi)), float(ct)));
        }
        sum += row * st * dt * dp;
    }
    return sum;
}

// A smooth positive image with a bright blob and a black patch.
Image TestMap(int w, int h) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float fx = (x + 0.5f) / w, fy = (y + 0.5f) / h;
            RGB c(0.2f + 0.1f * std::sin(6.f * fx), 0.3f + 0.2f * fy, 0.5f);
            float d2 = (fx - 0.7f) * (fx - 0.7f) + (fy - 0.3f) * (fy - 0.3f);
            c += RGB(40.f, 30.f, 10.f) * std::exp(-d2 / 0.004f);
            if (fx < 0.15f && fy > 0.6f) c = RGB(0);
            img.At(x, y) = c;
        }
    return img;
}

float RelDiff(float a, float b) { return std::abs(a - b) / std::max(std::abs(b), 1e-12f); }

}  // namespace

TEST(EqualAreaMapping, RoundtripAndOrientation) {
    const int g = 200;
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            float u = (i + 0.5f) / g, v = (j + 0.5f) / g;
            Vec3f d = EqualAreaSquareToSphere(u, v);
            ASSERT_NEAR(Length(d), 1.f, 1e-5f);
            auto p = EqualAreaSphereToSquare(d);
            ASSERT_NEAR(p[0], u, 2e-5f) << u << "," << v;
            ASSERT_NEAR(p[1], v, 2e-5f) << u << "," << v;
        }
    auto near = [](Vec3f a, Vec3f b) { return Length(a - b) < 1e-5f; };
    EXPECT_TRUE(near(EqualAreaSquareToSphere(0.5f, 0.5f), Vec3f(0, 0, 1)));
    EXPECT_TRUE(near(EqualAreaSquareToSphere(1.f, 0.5f), Vec3f(1, 0, 0)));
    EXPECT_TRUE(near(EqualAreaSquareToSphere(0.f, 0.5f), Vec3f(-1, 0, 0)));
    EXPECT_TRUE(near(EqualAreaSquareToSphere(0.5f, 1.f), Vec3f(0, 1, 0)));
    EXPECT_TRUE(near(EqualAreaSquareToSphere(0.f, 0.f), Vec3f(0, 0, -1)));
    EXPECT_TRUE(near(EqualAreaSquareToSphere(1.f, 1.f), Vec3f(0, 0, -1)));
    // Sphere -> square -> sphere for arbitrary directions (including the poles and axes).
    std::mt19937 rng(3);
    std::normal_distribution<float> N;
    for (int k = 0; k < 20000; ++k) {
        Vec3f d = Normalize(Vec3f(N(rng), N(rng), N(rng)));
        auto p = EqualAreaSphereToSquare(d);
        ASSERT_LT(Length(EqualAreaSquareToSphere(p[0], p[1]) - d), 2e-5f);
    }
    for (Vec3f d : {Vec3f(0, 0, 1), Vec3f(0, 0, -1), Vec3f(1, 0, 0), Vec3f(0, -1, 0)}) {
        auto p = EqualAreaSphereToSquare(d);
        EXPECT_LT(Length(EqualAreaSquareToSphere(p[0], p[1]) - d), 1e-5f);
    }
}

TEST(EqualAreaMapping, UniformSquareGivesUniformDirections) {
    const int g = 400;
    double m[3] = {0, 0, 0}, mm[3][3] = {}, cap = 0;
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            Vec3f d = EqualAreaSquareToSphere((i + 0.5f) / g, (j + 0.5f) / g);
            for (int a = 0; a < 3; ++a) {
                m[a] += d[a];
                for (int b = 0; b < 3; ++b) mm[a][b] += double(d[a]) * d[b];
            }
            cap += d.z > 0.5f;
        }
    const double n = double(g) * g;
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(m[a] / n, 0.0, 1e-4);
        for (int b = 0; b < 3; ++b) EXPECT_NEAR(mm[a][b] / n, a == b ? 1.0 / 3 : 0.0, 1e-4);
    }
    EXPECT_NEAR(cap / n, 0.25, 1e-3);  // the cap z > 1/2 is a quarter of the sphere
}

TEST(EqualAreaMapping, WrapContinuesAcrossEdges) {
    const float e = 1e-3f;
    for (float t : {0.1f, 0.3f, 0.5f, 0.77f, 0.95f}) {
        struct Case { std::array<float, 2> out, edge; };
        for (Case c : {Case{{-e, t}, {0, t}}, Case{{1 + e, t}, {1, t}}, Case{{t, -e}, {t, 0}},
                       Case{{t, 1 + e}, {t, 1}}}) {
            auto w = WrapEqualAreaSquare(c.out);
            ASSERT_GE(w[0], 0.f);
            ASSERT_LE(w[0], 1.f);
            ASSERT_GE(w[1], 0.f);
            ASSERT_LE(w[1], 1.f);
            Vec3f a = EqualAreaSquareToSphere(w[0], w[1]);
            Vec3f b = EqualAreaSquareToSphere(c.edge[0], c.edge[1]);
            EXPECT_LT(Length(a - b), 10 * e) << c.out[0] << "," << c.out[1];
        }
    }
}

TEST(EquirectMapping, ConventionAndRoundtrip) {
    auto near = [](Vec3f a, Vec3f b) { return Length(a - b) < 1e-5f; };
    EXPECT_TRUE(near(EquirectToDirection(0.3f, 0.f), Vec3f(0, 0, 1)));   // top row: +z
    EXPECT_TRUE(near(EquirectToDirection(0.3f, 1.f), Vec3f(0, 0, -1)));  // bottom row: -z
    EXPECT_TRUE(near(EquirectToDirection(0.f, 0.5f), Vec3f(1, 0, 0)));
    EXPECT_TRUE(near(EquirectToDirection(0.25f, 0.5f), Vec3f(0, 1, 0)));
    EXPECT_TRUE(near(EquirectToDirection(0.5f, 0.5f), Vec3f(-1, 0, 0)));
    auto p = DirectionToEquirect(Vec3f(0, -1, 0));
    EXPECT_NEAR(p[0], 0.75f, 1e-6f);
    EXPECT_NEAR(p[1], 0.5f, 1e-6f);
    for (int j = 1; j < 100; ++j)
        for (int i = 0; i < 200; ++i) {
            float u = (i + 0.5f) / 200, v = j / 100.f;
            auto q = DirectionToEquirect(EquirectToDirection(u, v));
            ASSERT_NEAR(q[0], u, 1e-5f);
            ASSERT_NEAR(q[1], v, 1e-5f);
        }
}

TEST(EnvironmentMap, DetectMappingAndRefusals) {
    EXPECT_EQ(EnvironmentMap::DetectMapping(Image(32, 32)), EnvMapping::EqualAreaOctahedral);
    EXPECT_EQ(EnvironmentMap::DetectMapping(Image(64, 32)), EnvMapping::Equirectangular);
    try {
        EnvironmentMap::DetectMapping(Image(30, 20), "sky.exr");
        ADD_FAILURE();
    } catch (const ImageError &e) {
        EXPECT_EQ(e.File(), "sky.exr");
        EXPECT_NE(e.Message().find("must be square (equal-area) or 2:1 (equirectangular)"),
                  std::string::npos) << e.what();
    }
    EXPECT_THROW(EnvironmentMap(Image(30, 20, RGB(1))), ImageError);
    EXPECT_THROW(EnvironmentMap(Image(64, 32, RGB(1)), EnvMapping::EqualAreaOctahedral),
                 ImageError);
    EXPECT_THROW(EnvironmentMap(Image(), EnvMapping::Equirectangular), ImageError);
    Image nan(8, 8, RGB(1));
    nan.At(2, 2).b = NAN;
    EXPECT_THROW(EnvironmentMap(nan, "nan.exr"), ImageError);
    Image neg(8, 8, RGB(1));
    neg.At(1, 1).r = -0.5f;
    neg.At(1, 2).g = -0.5f;
    EnvironmentMap m(neg);
    EXPECT_EQ(m.ClampedNegative(), 2);
    EXPECT_EQ(m.GetImage().At(1, 1), RGB(0, 1, 1));
    EXPECT_STREQ(ToString(m.Mapping()), "equal-area octahedral");
}

class EnvMapBoth : public ::testing::TestWithParam<EnvMapping> {
  protected:
    int W() const { return GetParam() == EnvMapping::Equirectangular ? 64 : 32; }
    int H() const { return 32; }
};

TEST_P(EnvMapBoth, ConstantMap) {
    const RGB c(0.5f, 2.f, 3.f);
    EnvironmentMap m(Image(W(), H(), c), GetParam());
    EXPECT_EQ(m.Mapping(), GetParam());
    std::mt19937 rng(5);
    std::normal_distribution<float> N;
    for (int k = 0; k < 5000; ++k) {
        Vec3f d(N(rng), N(rng), N(rng));
        if (k < 6) {  // the axes: poles, seams and octahedral corners
            d = Vec3f(0, 0, 0);
            d[k % 3] = k < 3 ? 1.f : -1.f;
        }
        RGB l = m.Lookup(d);
        ASSERT_NEAR(l.r, c.r, 1e-5f);
        ASSERT_NEAR(l.g, c.g, 1e-5f);
        ASSERT_NEAR(l.b, c.b, 1e-5f);
    }
    EXPECT_NEAR(m.AverageRadiance().r, c.r, 1e-5f);
    EXPECT_NEAR(m.AverageRadiance().g, c.g, 1e-5f);
    EXPECT_NEAR(m.AverageRadiance().b, c.b, 2e-5f);
    EXPECT_NEAR(m.IntegralOverSphere().g, 4 * kPi * c.g, 1e-4);
    double integral = IntegrateSphere([&](Vec3f w) { return m.Pdf(w); }, 400);
    EXPECT_NEAR(integral, 1.0, 2e-3);
    if (GetParam() == EnvMapping::EqualAreaOctahedral) {
        // Constant + equal-area: exactly uniform.
        float pdf = 0;
        m.Sample(0.3f, 0.8f, &pdf);
        EXPECT_NEAR(pdf, 1 / (4 * kPi), 1e-6);
        EXPECT_NEAR(m.Pdf(Vec3f(0.2f, -0.3f, 0.9f)), 1 / (4 * kPi), 1e-6);
    } else {
        // sin(theta)-weighted rows: uniform on the sphere up to the row discretisation.
        // (the density is constant in (u, v) within a row, so it follows sin(theta) only
        // row by row: 1% at h = 32).
        EXPECT_NEAR(m.Pdf(Vec3f(0.2f, -0.3f, 0.4f)), 1 / (4 * kPi), 1e-2 / (4 * kPi));
    }
    EXPECT_EQ(m.Lookup(Vec3f(0, 0, 0)), RGB(0));
    EXPECT_EQ(m.Pdf(Vec3f(0, 0, 0)), 0.f);
}

TEST_P(EnvMapBoth, LookupInterpolatesPixelCentres) {
    EnvironmentMap m(TestMap(W(), H()), GetParam());
    for (int y = 0; y < H(); ++y)
        for (int x = 0; x < W(); ++x) {
            Vec3f d = m.UVToDirection((x + 0.5f) / W(), (y + 0.5f) / H());
            RGB l = m.Lookup(d), p = m.GetImage().At(x, y);
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(l[c], p[c], 2e-3f * (1 + p[c])) << x << "," << y;
        }
}

TEST_P(EnvMapBoth, LookupIsContinuousAcrossSeams) {
    // Pixel noise in [0, 1]: a wrong wrap at the square's edges (octahedral) or at phi = 0
    // (equirect) would show jumps of order 0.3 between directions 1e-3 rad apart.
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    Image img(GetParam() == EnvMapping::Equirectangular ? 32 : 16, 16);
    for (RGB &c : img.pixels) c = RGB(U(rng), U(rng), U(rng));
    EnvironmentMap m(img, GetParam());
    std::normal_distribution<float> N;
    float worst = 0;
    int n = 0;
    for (int k = 0; k < 400; ++k) {
        float t = 0.01f + 0.98f * (k + 0.5f) / 400;
        std::vector<std::array<float, 2>> seam = {{0.f, t}};
        if (GetParam() == EnvMapping::EqualAreaOctahedral)
            seam = {{0.f, t}, {1.f, t}, {t, 0.f}, {t, 1.f}};
        for (auto uv : seam) {
            Vec3f d = m.UVToDirection(uv[0], uv[1]);
            for (int j = 0; j < 4; ++j) {
                Vec3f e = Normalize(d + Normalize(Vec3f(N(rng), N(rng), N(rng))) * 1e-3f);
                RGB a = m.Lookup(d), b = m.Lookup(e);
                for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a[c] - b[c]));
                ++n;
            }
        }
    }
    EXPECT_GT(n, 1000);
    EXPECT_LT(worst, 0.1f);
}

TEST_P(EnvMapBoth, AverageRadianceMatchesQuadrature) {
    EnvironmentMap m(TestMap(W(), H()), GetParam());
    for (int c = 0; c < 3; ++c) {
        double q = IntegrateSphere([&](Vec3f w) { return m.Lookup(w)[c]; }, 600) / (4 * kPi);
        EXPECT_NEAR(m.AverageRadiance()[c], q, 2e-3 * q) << "channel " << c;
    }
}

TEST_P(EnvMapBoth, PdfIntegratesToOneAndIsPositiveWhereLightIs) {
    EnvironmentMap m(TestMap(W(), H()), GetParam());
    double integral = IntegrateSphere([&](Vec3f w) { return m.Pdf(w); }, 800);
    EXPECT_NEAR(integral, 1.0, 3e-3);
    // Wherever Lookup > 0 the pdf is > 0 (so importance sampling is unbiased).
    std::mt19937 rng(9);
    std::normal_distribution<float> N;
    int bad = 0;
    for (int k = 0; k < 50000; ++k) {
        Vec3f d(N(rng), N(rng), N(rng));
        if (Luminance(m.Lookup(d)) > 1e-6f && !(m.Pdf(d) > 0)) ++bad;
    }
    EXPECT_EQ(bad, 0);
}

TEST_P(EnvMapBoth, SamplesFollowPdf) {
    EnvironmentMap m(TestMap(W(), H()), GetParam());
    // Sample's pdf is Pdf at the returned direction.
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    const int nb = 16, mb = 8;  // histogram bins in (phi, cos theta): equal solid angle
    std::vector<double> counts(nb * mb, 0);
    const int n = 200000;
    int mismatch = 0;
    double estimate = 0;
    for (int k = 0; k < n; ++k) {
        float pdf = 0;
        Vec3f d = m.Sample(U(rng), U(rng), &pdf);
        ASSERT_NEAR(Length(d), 1.f, 1e-4f);
        if (!(pdf > 0)) continue;
        if (RelDiff(pdf, m.Pdf(d)) > 1e-3f) ++mismatch;
        estimate += Luminance(m.Lookup(d)) / pdf;
        double phi = std::atan2(d.y, d.x);
        if (phi < 0) phi += 2 * kPi;
        int bi = std::min(int(phi / (2 * kPi) * nb), nb - 1);
        int bj = std::min(int((1 - d.z) / 2 * mb), mb - 1);
        counts[size_t(bj * nb + bi)] += 1;
    }
    EXPECT_LT(mismatch, n / 1000) << "samples whose pdf differs from Pdf()";
    // Importance-sampled estimate of the luminance integral.
    EXPECT_NEAR(estimate / n, Luminance(m.IntegralOverSphere()),
                0.01 * Luminance(m.IntegralOverSphere()));
    // Expected bin probabilities by quadrature of Pdf.
    std::vector<double> expected(nb * mb, 0);
    const int sub = 60;
    for (int bj = 0; bj < mb; ++bj)
        for (int bi = 0; bi < nb; ++bi) {
            double s = 0;
            for (int j = 0; j < sub; ++j)
                for (int i = 0; i < sub; ++i) {
                    double z = 1 - 2 * (bj + (j + 0.5) / sub) / mb;
                    double phi = 2 * kPi * (bi + (i + 0.5) / sub) / nb;
                    double r = std::sqrt(std::max(0.0, 1 - z * z));
                    s += m.Pdf(Vec3f(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)));
                }
            expected[size_t(bj * nb + bi)] = s / (sub * sub) * (4 * kPi / (nb * mb));
        }
    double chi2 = 0, total = 0;
    int dof = -1;
    for (size_t b = 0; b < counts.size(); ++b) {
        total += expected[b];
        double e = expected[b] * n;
        if (e < 5) continue;
        chi2 += (counts[b] - e) * (counts[b] - e) / e;
        ++dof;
    }
    EXPECT_NEAR(total, 1.0, 3e-3);
    // Mean dof, sd sqrt(2 dof); quadrature error of `expected` adds a little.
    EXPECT_LT(chi2, dof + 6 * std::sqrt(2.0 * dof)) << "chi2 " << chi2 << " dof " << dof;
}

TEST_P(EnvMapBoth, BlackMapSamplesUniformly) {
    EnvironmentMap m(Image(W(), H()), GetParam());
    EXPECT_EQ(m.AverageRadiance(), RGB(0));
    float pdf = 0;
    Vec3f d = m.Sample(0.4f, 0.6f, &pdf);
    EXPECT_GT(pdf, 0.f);
    EXPECT_NEAR(pdf, m.Pdf(d), 1e-3f * pdf);
    EXPECT_NEAR(IntegrateSphere([&](Vec3f w) { return m.Pdf(w); }, 300), 1.0, 3e-3);
}

INSTANTIATE_TEST_SUITE_P(Mappings, EnvMapBoth,
                         ::testing::Values(EnvMapping::EqualAreaOctahedral,
                                           EnvMapping::Equirectangular),
                         [](const ::testing::TestParamInfo<EnvMapping> &p) {
                             return p.param == EnvMapping::Equirectangular ? "Equirect"
                                                                           : "Octahedral";
                         });

TEST(EnvironmentMap, SharedHdrMapSamplesItsIntegral) {
    namespace fs = std::filesystem;
    const fs::path f = dms_test::SharedData("envmaps/pedestrian_overpass_1k.hdr");
    if (f.empty()) GTEST_SKIP() << dms_test::SharedDataMissing("envmaps/pedestrian_overpass_1k.hdr");
    EnvironmentMap m(ReadImage(f.string()), f.string());
    EXPECT_EQ(m.Mapping(), EnvMapping::Equirectangular);
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    const int n = 100000;
    double est = 0;
    for (int k = 0; k < n; ++k) {
        float pdf = 0;
        Vec3f d = m.Sample(U(rng), U(rng), &pdf);
        if (pdf > 0) est += Luminance(m.Lookup(d)) / pdf;
    }
    const double ref = Luminance(m.IntegralOverSphere());
    EXPECT_NEAR(est / n, ref, 0.02 * ref);
    // The sun makes the pdf very peaked: integrate it on sub-pixel points aligned with the
    // map's pixels (dOmega = 2 pi^2 sin(theta) du dv), 2 x 2 per pixel.
    const int w = m.Width(), h = m.Height(), s = 2;
    double integral = 0;
    for (int y = 0; y < h * s; ++y) {
        double v = (y + 0.5) / (h * s), jac = 2 * kPi * kPi * std::sin(kPi * v);
        double row = 0;
        for (int x = 0; x < w * s; ++x)
            row += m.Pdf(m.UVToDirection(float((x + 0.5) / (w * s)), float(v)));
        integral += row * jac / (double(w) * h * s * s);
    }
    EXPECT_NEAR(integral, 1.0, 2e-3);
}

// Piecewise-constant distributions and warps (dms_pbrt/sampling.h): sample/pdf/invert
// consistency and closed-form moments.
#include <dms_pbrt/sampling.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

using namespace dms;
using namespace dms::pbrt;

namespace {
constexpr double kPi = std::numbers::pi;
}

TEST(PiecewiseConstant1D, PdfMatchesFunctionAndSkipsZeroBins) {
    std::vector<float> f = {1, 0, 3, 2, 0};
    PiecewiseConstant1D d(f, -2.f, 3.f);  // bin width 1
    EXPECT_FLOAT_EQ(d.Integral(), 6.f);
    std::vector<int> counts(f.size(), 0);
    const int n = 60000;
    for (int i = 0; i < n; ++i) {
        float u = (float(i) + 0.5f) / float(n), pdf = -1;
        int o = -1;
        float x = d.Sample(u, &pdf, &o);
        ASSERT_GE(x, -2.f);
        ASSERT_LT(x, 3.f);
        ASSERT_EQ(o, int(std::floor(x + 2.f)));
        ASSERT_GT(f[size_t(o)], 0.f) << "sampled a zero bin at u=" << u;
        ASSERT_FLOAT_EQ(pdf, f[size_t(o)] / 6.f);
        ASSERT_FLOAT_EQ(d.Pdf(x), pdf);
        auto inv = d.Invert(x);
        ASSERT_TRUE(inv.has_value());
        ASSERT_NEAR(*inv, u, 2e-6f);
        counts[size_t(o)]++;
    }
    for (size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(double(counts[i]) / n, f[i] / 6.0, 1e-4);
    // The ends of [0,1) never land in zero bins.
    PiecewiseConstant1D z(std::vector<float>{0, 0, 1, 0}, 0.f, 1.f);
    int o = -1;
    z.Sample(0.f, nullptr, &o);
    EXPECT_EQ(o, 2);
    z.Sample(kOneMinusEpsilon, nullptr, &o);
    EXPECT_EQ(o, 2);
    EXPECT_EQ(d.Pdf(3.f), 0.f);
    EXPECT_EQ(d.Pdf(-2.5f), 0.f);
    EXPECT_FALSE(d.Invert(4.f).has_value());
}

TEST(PiecewiseConstant1D, AllZeroIsUniformAndBadInputThrows) {
    PiecewiseConstant1D d(std::vector<float>{0, 0, 0, 0});
    EXPECT_EQ(d.Integral(), 0.f);
    float pdf = 0;
    float x = d.Sample(0.6f, &pdf);
    EXPECT_NEAR(x, 0.6f, 1e-6f);
    EXPECT_FLOAT_EQ(pdf, 1.f);
    EXPECT_THROW(PiecewiseConstant1D(std::vector<float>{}), std::invalid_argument);
    EXPECT_THROW(PiecewiseConstant1D(std::vector<float>{1, -1}), std::invalid_argument);
    EXPECT_THROW(PiecewiseConstant1D(std::vector<float>{1, NAN}), std::invalid_argument);
    EXPECT_THROW(PiecewiseConstant1D(std::vector<float>{1, INFINITY}), std::invalid_argument);
    EXPECT_THROW(PiecewiseConstant1D(std::vector<float>{1}, 1.f, 1.f), std::invalid_argument);
}

TEST(PiecewiseConstant2D, SampleDistributionPdfAndInvert) {
    const int nu = 7, nv = 5;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    std::vector<float> f(nu * nv);
    double sum = 0;
    for (size_t i = 0; i < f.size(); ++i) {
        f[i] = (i % 6 == 0) ? 0.f : 0.1f + 5 * U(rng);
        sum += f[i];
    }
    for (int u = 0; u < nu; ++u) f[size_t(2 * nu + u)] = 0;  // a whole zero row
    sum = 0;
    for (float v : f) sum += v;
    PiecewiseConstant2D d(f, nu, nv);
    EXPECT_NEAR(d.Integral(), sum / (nu * nv), 1e-5 * sum);

    const int g = 400;  // stratified grid of (u0, u1)
    std::vector<int> counts(f.size(), 0);
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            float u0 = (i + 0.5f) / g, u1 = (j + 0.5f) / g, pdf = 0;
            std::array<int, 2> off{};
            auto p = d.Sample(u0, u1, &pdf, &off);
            ASSERT_EQ(off[0], int(p[0] * nu));
            ASSERT_EQ(off[1], int(p[1] * nv));
            size_t cell = size_t(off[1] * nu + off[0]);
            ASSERT_GT(f[cell], 0.f);
            ASSERT_NEAR(pdf, f[cell] / (sum / (nu * nv)), 1e-4 * pdf);
            ASSERT_FLOAT_EQ(d.Pdf(p), pdf);
            auto inv = d.Invert(p);
            ASSERT_TRUE(inv.has_value());
            ASSERT_NEAR((*inv)[0], u0, 1e-5f);
            ASSERT_NEAR((*inv)[1], u1, 1e-5f);
            counts[cell]++;
        }
    for (size_t c = 0; c < f.size(); ++c)
        EXPECT_NEAR(double(counts[c]) / (g * g), f[c] / sum, 2.5e-3) << "cell " << c;
    // Pdf integrates to 1 (midpoint rule on a grid finer than the cells).
    double integral = 0;
    const int m = 350;
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) integral += d.Pdf({(i + 0.5f) / m, (j + 0.5f) / m});
    EXPECT_NEAR(integral / (m * m), 1.0, 1e-4);
    EXPECT_THROW(PiecewiseConstant2D(f, nu, nv + 1), std::invalid_argument);
}

TEST(Sampling, Discrete) {
    std::vector<float> w = {0, 2, 0, 1, 1};
    float pmf = 0, ur = 0;
    EXPECT_EQ(SampleDiscrete(w, 0.f, &pmf, &ur), 1);
    EXPECT_FLOAT_EQ(pmf, 0.5f);
    EXPECT_FLOAT_EQ(ur, 0.f);
    EXPECT_EQ(SampleDiscrete(w, 0.25f, &pmf, &ur), 1);
    EXPECT_FLOAT_EQ(ur, 0.5f);
    EXPECT_EQ(SampleDiscrete(w, 0.6f, &pmf, &ur), 3);
    EXPECT_FLOAT_EQ(pmf, 0.25f);
    EXPECT_NEAR(ur, 0.4f, 1e-6f);
    EXPECT_EQ(SampleDiscrete(w, kOneMinusEpsilon, &pmf), 4);
    EXPECT_EQ(SampleDiscrete(std::vector<float>{0, 0}, 0.5f, &pmf), -1);
    EXPECT_EQ(SampleDiscrete(std::vector<float>{}, 0.5f), -1);
}

TEST(Sampling, DisksAreUniformAndInvertible) {
    const int g = 300;
    int inner = 0;
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            float u0 = (i + 0.5f) / g, u1 = (j + 0.5f) / g;
            auto p = SampleUniformDiskConcentric(u0, u1);
            float r2 = p[0] * p[0] + p[1] * p[1];
            ASSERT_LE(r2, 1.f + 1e-6f);
            inner += r2 < 0.25f;
            auto inv = InvertUniformDiskConcentric(p);
            ASSERT_NEAR(inv[0], u0, 2e-5f);
            ASSERT_NEAR(inv[1], u1, 2e-5f);
            auto q = SampleUniformDiskPolar(u0, u1);
            ASSERT_LE(q[0] * q[0] + q[1] * q[1], 1.f + 1e-6f);
        }
    EXPECT_NEAR(double(inner) / (g * g), 0.25, 2e-3);  // area fraction of r < 1/2
    EXPECT_FLOAT_EQ(UniformDiskPdf(), float(1 / kPi));
}

TEST(Sampling, SphereHemisphereConeMoments) {
    const int g = 300;
    double sphereMean[3] = {0, 0, 0}, sphereZ2 = 0, hemiZ = 0, cosZ = 0, cosZ2 = 0, coneZ = 0;
    const float cosMax = 0.6f;
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            float u0 = (i + 0.5f) / g, u1 = (j + 0.5f) / g;
            Vec3f s = SampleUniformSphere(u0, u1);
            ASSERT_NEAR(Length(s), 1.f, 1e-5f);
            for (int k = 0; k < 3; ++k) sphereMean[k] += s[k];
            sphereZ2 += s.z * s.z;
            auto is = InvertUniformSphere(s);
            ASSERT_NEAR(is[0], u0, 1e-5f);
            ASSERT_NEAR(is[1], u1, 1e-5f);
            Vec3f h = SampleUniformHemisphere(u0, u1);
            ASSERT_GE(h.z, 0.f);
            hemiZ += h.z;
            Vec3f c = SampleCosineHemisphere(u0, u1);
            ASSERT_NEAR(Length(c), 1.f, 1e-5f);
            ASSERT_GE(c.z, 0.f);
            cosZ += c.z;
            cosZ2 += c.z * c.z;
            auto ic = InvertCosineHemisphere(c);
            ASSERT_NEAR(ic[0], u0, 2e-5f);
            ASSERT_NEAR(ic[1], u1, 2e-5f);
            Vec3f k = SampleUniformCone(u0, u1, cosMax);
            ASSERT_GE(k.z, cosMax - 1e-6f);
            coneZ += k.z;
        }
    const double n = double(g) * g;
    for (double m : sphereMean) EXPECT_NEAR(m / n, 0.0, 1e-3);
    EXPECT_NEAR(sphereZ2 / n, 1.0 / 3, 1e-4);
    EXPECT_NEAR(hemiZ / n, 0.5, 1e-4);
    EXPECT_NEAR(cosZ / n, 2.0 / 3, 1e-3);  // E[cos] under cos/pi
    EXPECT_NEAR(cosZ2 / n, 0.5, 1e-3);
    EXPECT_NEAR(coneZ / n, (1 + cosMax) / 2, 1e-4);
    EXPECT_FLOAT_EQ(UniformSpherePdf(), float(1 / (4 * kPi)));
    EXPECT_FLOAT_EQ(UniformHemispherePdf(), float(1 / (2 * kPi)));
    EXPECT_FLOAT_EQ(CosineHemispherePdf(0.5f), float(0.5 / kPi));
    EXPECT_EQ(CosineHemispherePdf(-0.1f), 0.f);
    EXPECT_FLOAT_EQ(UniformConePdf(cosMax), float(1 / (2 * kPi * (1 - cosMax))));
}

TEST(Sampling, TriangleBarycentricsAreUniform) {
    const int g = 300;
    double mean[3] = {0, 0, 0};
    int corner = 0;
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            auto b = SampleUniformTriangle((i + 0.5f) / g, (j + 0.5f) / g);
            for (int k = 0; k < 3; ++k) {
                ASSERT_GE(b[k], -1e-6f);
                mean[k] += b[k];
            }
            ASSERT_NEAR(b[0] + b[1] + b[2], 1.f, 1e-6f);
            corner += b[0] > 0.5f;  // sub-triangle with a quarter of the area
        }
    const double n = double(g) * g;
    for (double m : mean) EXPECT_NEAR(m / n, 1.0 / 3, 1e-3);
    EXPECT_NEAR(corner / n, 0.25, 2e-3);
}

TEST(Sampling, StratifiedAndLowDiscrepancy) {
    EXPECT_FLOAT_EQ(Stratified1D(3, 4, 0.5f), 0.875f);
    EXPECT_LT(Stratified1D(3, 4, 1.f), 1.f);
    auto s = Stratified2D(5, 4, 2, 0.f, 0.5f);  // ix = 1, iy = 1
    EXPECT_FLOAT_EQ(s[0], 0.25f);
    EXPECT_FLOAT_EQ(s[1], 0.75f);
    EXPECT_EQ(RadicalInverse2(0), 0.f);
    EXPECT_EQ(RadicalInverse2(1), 0.5f);
    EXPECT_EQ(RadicalInverse2(2), 0.25f);
    EXPECT_EQ(RadicalInverse2(3), 0.75f);
    EXPECT_EQ(RadicalInverse2(6), 0.375f);
    EXPECT_LT(RadicalInverse2(0xffffffffu), 1.f);
    auto h = Hammersley2D(3, 8);
    EXPECT_FLOAT_EQ(h[0], 3.5f / 8);
    EXPECT_FLOAT_EQ(h[1], 0.75f);
}

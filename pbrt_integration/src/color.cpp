#include <dms_pbrt/color.h>

#include <algorithm>
#include <cmath>

namespace dms::pbrt {
namespace {

constexpr double kLambdaMin = 360, kLambdaMax = 830;

// Piecewise Gaussian with different widths left and right of the mean (WSS 2013, eq. 1).
double G(double x, double mu, double s1, double s2) {
    double t = (x - mu) / (x < mu ? s1 : s2);
    return std::exp(-0.5 * t * t);
}

// CIE standard illuminant D65, relative SPD, 300-830 nm every 10 nm (CIE 15 table).
constexpr double kD65[] = {
    0.0341,  3.2945,  20.236,  37.0535, 39.9488, 44.9117, 46.6383, 52.0891, 49.9755, 54.6482,
    82.7549, 91.486,  93.4318, 86.6823, 104.865, 117.008, 117.812, 114.861, 115.923, 108.811,
    109.354, 107.802, 104.79,  107.689, 104.405, 104.046, 100.0,   96.3342, 95.788,  88.6856,
    90.0062, 89.5991, 87.6987, 83.2886, 83.6992, 80.0268, 80.2146, 82.2778, 78.2842, 69.7213,
    71.6091, 74.349,  61.604,  69.8856, 75.087,  63.5927, 46.4182, 66.8054, 63.3828, 64.304,
    59.4519, 51.959,  57.4406, 60.3125};
constexpr int kD65Count = sizeof(kD65) / sizeof(kD65[0]);

double D65(double lambda) {
    double t = (lambda - 300) / 10;
    if (t < 0 || t > kD65Count - 1) return 0;
    int i = std::min(int(t), kD65Count - 2);
    double f = t - i;
    return kD65[i] * (1 - f) + kD65[i + 1] * f;
}

template <typename F>
std::array<double, 3> IntegrateXyz(F s) {
    std::array<double, 3> xyz{0, 0, 0};
    for (int l = int(kLambdaMin); l <= int(kLambdaMax); ++l) {
        double w = (l == int(kLambdaMin) || l == int(kLambdaMax)) ? 0.5 : 1.0;
        std::array<double, 3> c = CieCmf(l);
        double v = s(double(l)) * w;
        for (int k = 0; k < 3; ++k) xyz[k] += c[k] * v;
    }
    return xyz;
}

struct WhiteData {
    double yD65;           // int ybar * D65
    std::array<double, 3> inv;  // 1 / computed sRGB of D65 (Y = 1)
};

const WhiteData &White() {
    static const WhiteData w = [] {
        WhiteData d;
        std::array<double, 3> xyz = IntegrateXyz(D65);
        d.yD65 = xyz[1];
        for (double &v : xyz) v /= d.yD65;  // d.yD65 is a copy: safe
        RGB rgb = XyzToLinearSrgb(xyz);
        for (int c = 0; c < 3; ++c) d.inv[c] = 1.0 / rgb[c];
        return d;
    }();
    return w;
}

RGB WhiteBalanced(const std::array<double, 3> &xyz) {
    RGB rgb = XyzToLinearSrgb(xyz);
    const WhiteData &w = White();
    return RGB(float(rgb.r * w.inv[0]), float(rgb.g * w.inv[1]), float(rgb.b * w.inv[2]));
}

template <typename F>
RGB ToRgb(F s, SpectrumType type) {
    if (type == SpectrumType::Illuminant) {
        std::array<double, 3> xyz = IntegrateXyz(s);
        const double y = xyz[1];
        if (!(y > 0)) return RGB(0.f);
        for (double &v : xyz) v /= y;
        RGB rgb = WhiteBalanced(xyz);
        float lum = Luminance(rgb);
        return lum > 0 ? rgb / lum : rgb;
    }
    std::array<double, 3> xyz = IntegrateXyz([&](double l) { return s(l) * D65(l); });
    for (double &v : xyz) v /= White().yD65;
    return WhiteBalanced(xyz);
}

}  // namespace

std::array<double, 3> CieCmf(double l) {
    double x = 1.056 * G(l, 599.8, 37.9, 31.0) + 0.362 * G(l, 442.0, 16.0, 26.7) -
               0.065 * G(l, 501.1, 20.4, 26.2);
    double y = 0.821 * G(l, 568.8, 46.9, 40.5) + 0.286 * G(l, 530.9, 16.3, 31.1);
    double z = 1.217 * G(l, 437.0, 11.8, 36.0) + 0.681 * G(l, 459.0, 26.0, 13.8);
    return {x, y, z};
}

RGB XyzToLinearSrgb(const std::array<double, 3> &c) {
    return RGB(float(3.2404542 * c[0] - 1.5371385 * c[1] - 0.4985314 * c[2]),
               float(-0.9692660 * c[0] + 1.8760108 * c[1] + 0.0415560 * c[2]),
               float(0.0556434 * c[0] - 0.2040259 * c[1] + 1.0572252 * c[2]));
}

std::array<double, 3> LinearSrgbToXyz(RGB c) {
    return {0.4124564 * c.r + 0.3575761 * c.g + 0.1804375 * c.b,
            0.2126729 * c.r + 0.7151522 * c.g + 0.0721750 * c.b,
            0.0193339 * c.r + 0.1191920 * c.g + 0.9503041 * c.b};
}

double PlanckRadiance(double lambdaNm, double T) {
    if (!(T > 0) || !(lambdaNm > 0)) return 0;
    constexpr double h = 6.62606957e-34, c = 299792458.0, kb = 1.3806488e-23;
    double l = lambdaNm * 1e-9;
    double e = std::exp((h * c) / (l * kb * T));
    if (!std::isfinite(e)) return 0;
    return (2 * h * c * c) / (std::pow(l, 5) * (e - 1));
}

double PiecewiseLinearSpectrum::operator()(double l) const {
    if (lambda.empty() || l < lambda.front() || l > lambda.back()) return 0;
    auto it = std::upper_bound(lambda.begin(), lambda.end(), l);
    if (it == lambda.end()) return value.back();
    size_t i = size_t(it - lambda.begin());
    if (i == 0) return value.front();
    double t = (l - lambda[i - 1]) / (lambda[i] - lambda[i - 1]);
    return value[i - 1] * (1 - t) + value[i] * t;
}

std::optional<PiecewiseLinearSpectrum> PiecewiseLinearSpectrum::FromInterleaved(
    const std::vector<double> &pairs, std::string *why) {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return std::nullopt;
    };
    if (pairs.empty() || pairs.size() % 2 != 0)
        return fail("a sampled spectrum needs (wavelength, value) pairs");
    PiecewiseLinearSpectrum s;
    for (size_t i = 0; i < pairs.size(); i += 2) {
        if (!std::isfinite(pairs[i]) || !std::isfinite(pairs[i + 1]))
            return fail("spectrum values must be finite");
        if (!(pairs[i] > 0)) return fail("wavelengths must be positive (nanometres)");
        if (!s.lambda.empty() && !(pairs[i] > s.lambda.back()))
            return fail("wavelengths must be strictly increasing");
        s.lambda.push_back(pairs[i]);
        s.value.push_back(pairs[i + 1]);
    }
    if (s.lambda.size() == 1) {  // a single sample: constant spectrum
        s.lambda = {kLambdaMin, kLambdaMax};
        s.value = {s.value[0], s.value[0]};
    }
    // Beyond the given range pbrt-v4 extends nothing (zero); scenes usually give 400-700 nm.
    // We extend the end values (clamp), which keeps a flat 400..700 spectrum flat.
    if (s.lambda.front() > kLambdaMin) {
        s.lambda.insert(s.lambda.begin(), kLambdaMin);
        s.value.insert(s.value.begin(), s.value.front());
    }
    if (s.lambda.back() < kLambdaMax) {
        s.lambda.push_back(kLambdaMax);
        s.value.push_back(s.value.back());
    }
    return s;
}

RGB SpectrumToRgb(const PiecewiseLinearSpectrum &s, SpectrumType type) {
    return ToRgb([&](double l) { return s(l); }, type);
}

RGB BlackbodyToRgb(double T, SpectrumType type) {
    if (!(T > 0)) return RGB(0.f);
    double lambdaMax = 2.8977721e-3 / T * 1e9;  // Wien's displacement law, nm
    double peak = PlanckRadiance(lambdaMax, T);
    if (!(peak > 0)) return RGB(0.f);
    return ToRgb([&](double l) { return PlanckRadiance(l, T) / peak; }, type);
}

std::optional<PiecewiseLinearSpectrum> NamedSpectrum(const std::string &name) {
    PiecewiseLinearSpectrum s;
    if (name == "stdillum-D65") {
        for (int i = 0; i < kD65Count; ++i) {
            s.lambda.push_back(300 + 10 * i);
            s.value.push_back(kD65[i]);
        }
        return s;
    }
    if (name == "stdillum-A") {
        // CIE illuminant A by its defining formula (c2 = 1.435e7 nm K, T = 2848 K).
        for (int l = 300; l <= 830; l += 5) {
            double num = std::exp(1.435e7 / (2848.0 * 560.0)) - 1;
            double den = std::exp(1.435e7 / (2848.0 * l)) - 1;
            s.lambda.push_back(l);
            s.value.push_back(100 * std::pow(560.0 / l, 5) * num / den);
        }
        return s;
    }
    if (name == "glass-BK7") {
        // Schott N-BK7 Sellmeier coefficients (lambda in micrometres).
        const double B[3] = {1.03961212, 0.231792344, 1.01046945};
        const double C[3] = {0.00600069867, 0.0200179144, 103.560653};
        for (int l = 300; l <= 830; l += 10) {
            double um2 = (l * 1e-3) * (l * 1e-3);
            double n2 = 1;
            for (int k = 0; k < 3; ++k) n2 += B[k] * um2 / (um2 - C[k]);
            s.lambda.push_back(l);
            s.value.push_back(std::sqrt(n2));
        }
        return s;
    }
    return std::nullopt;
}

std::vector<std::string> NamedSpectrumNames() { return {"stdillum-D65", "stdillum-A", "glass-BK7"}; }

}  // namespace dms::pbrt

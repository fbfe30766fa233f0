#include <dms_pbrt/sampling.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dms::pbrt {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float ClampBelowOne(float x) { return std::min(std::max(x, 0.f), kOneMinusEpsilon); }

void CheckWeights(std::span<const float> f, const char *who) {
    for (size_t i = 0; i < f.size(); ++i)
        if (!(f[i] >= 0) || !std::isfinite(f[i]))
            throw std::invalid_argument(std::string(who) + ": entry " + std::to_string(i) +
                                        " is negative or not finite (" + std::to_string(f[i]) +
                                        ")");
}

}  // namespace

// ---------------------------------------------------------------- PiecewiseConstant1D

PiecewiseConstant1D::PiecewiseConstant1D(std::span<const float> f, float min, float max)
    : func_(f.begin(), f.end()), min_(min), max_(max) {
    if (f.empty()) throw std::invalid_argument("PiecewiseConstant1D: no values");
    if (!(min < max) || !std::isfinite(min) || !std::isfinite(max))
        throw std::invalid_argument("PiecewiseConstant1D: need finite min < max");
    CheckWeights(f, "PiecewiseConstant1D");
    const size_t n = func_.size();
    const double width = (double(max) - double(min)) / double(n);
    double sum = 0;
    for (float v : func_) sum += v;
    funcInt_ = float(sum * width);
    if (sum == 0) {  // uniform: sample with unit weights
        std::fill(func_.begin(), func_.end(), 1.f);
        sum = double(n);
    }
    sampleInt_ = float(sum * width);
    cdf_.resize(n + 1);
    cdf_[0] = 0;
    double acc = 0;
    for (size_t i = 0; i < n; ++i) {
        acc += func_[i];
        cdf_[i + 1] = float(acc / sum);
    }
    cdf_[n] = 1;
}

float PiecewiseConstant1D::Sample(float u, float *pdf, int *offset) const {
    const int n = int(func_.size());
    u = ClampBelowOne(u);
    // Largest o with cdf_[o] <= u: skips zero-width (zero-probability) bins.
    auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
    int o = std::clamp(int(it - cdf_.begin()) - 1, 0, n - 1);
    float width = cdf_[size_t(o) + 1] - cdf_[size_t(o)];
    float du = u - cdf_[size_t(o)];
    if (width > 0) du /= width;
    du = std::clamp(du, 0.f, 1.f);
    if (pdf) *pdf = func_[size_t(o)] / sampleInt_;
    if (offset) *offset = o;
    float t = (float(o) + du) / float(n);
    float x = min_ + t * (max_ - min_);
    return std::min(x, std::nextafter(max_, min_));
}

float PiecewiseConstant1D::Pdf(float x) const {
    if (!(x >= min_ && x < max_)) return 0;
    const int n = int(func_.size());
    int o = std::clamp(int((x - min_) / (max_ - min_) * float(n)), 0, n - 1);
    return func_[size_t(o)] / sampleInt_;
}

std::optional<float> PiecewiseConstant1D::Invert(float x) const {
    if (!(x >= min_ && x <= max_)) return std::nullopt;
    const int n = int(func_.size());
    float t = (x - min_) / (max_ - min_) * float(n);
    int o = std::clamp(int(t), 0, n - 1);
    float delta = std::clamp(t - float(o), 0.f, 1.f);
    return cdf_[size_t(o)] + delta * (cdf_[size_t(o) + 1] - cdf_[size_t(o)]);
}

// ---------------------------------------------------------------- PiecewiseConstant2D

PiecewiseConstant2D::PiecewiseConstant2D(std::span<const float> f, int nu, int nv)
    : nu_(nu), nv_(nv) {
    if (nu < 1 || nv < 1 || f.size() != size_t(nu) * size_t(nv))
        throw std::invalid_argument("PiecewiseConstant2D: need nu, nv >= 1 and nu * nv values");
    CheckWeights(f, "PiecewiseConstant2D");
    conditional_.reserve(size_t(nv));
    std::vector<float> rowIntegrals(static_cast<size_t>(nv));
    for (int v = 0; v < nv; ++v) {
        conditional_.emplace_back(f.subspan(size_t(v) * size_t(nu), size_t(nu)), 0.f, 1.f);
        rowIntegrals[size_t(v)] = conditional_.back().Integral();
    }
    marginal_ = PiecewiseConstant1D(rowIntegrals, 0.f, 1.f);
}

std::array<float, 2> PiecewiseConstant2D::Sample(float u0, float u1, float *pdf,
                                                 std::array<int, 2> *offset) const {
    float pdfV = 0, pdfU = 0;
    int iv = 0, iu = 0;
    float v = marginal_.Sample(u1, &pdfV, &iv);
    float u = conditional_[size_t(iv)].Sample(u0, &pdfU, &iu);
    if (pdf) *pdf = pdfU * pdfV;
    if (offset) *offset = {iu, iv};
    return {u, v};
}

float PiecewiseConstant2D::Pdf(std::array<float, 2> p) const {
    if (!(p[0] >= 0 && p[0] < 1 && p[1] >= 0 && p[1] < 1)) return 0;
    int iv = std::clamp(int(p[1] * float(nv_)), 0, nv_ - 1);
    return marginal_.Pdf(p[1]) * conditional_[size_t(iv)].Pdf(p[0]);
}

std::optional<std::array<float, 2>> PiecewiseConstant2D::Invert(std::array<float, 2> p) const {
    auto uv = marginal_.Invert(p[1]);
    if (!uv) return std::nullopt;
    int iv = std::clamp(int(p[1] * float(nv_)), 0, nv_ - 1);
    auto uu = conditional_[size_t(iv)].Invert(p[0]);
    if (!uu) return std::nullopt;
    return std::array<float, 2>{*uu, *uv};
}

// ---------------------------------------------------------------- discrete

int SampleDiscrete(std::span<const float> w, float u, float *pmf, float *uRemapped) {
    double sum = 0;
    for (float x : w) sum += std::max(x, 0.f);
    if (w.empty() || !(sum > 0)) {
        if (pmf) *pmf = 0;
        return -1;
    }
    double up = double(ClampBelowOne(u)) * sum, acc = 0;
    int last = -1;
    for (size_t i = 0; i < w.size(); ++i) {
        double wi = std::max(w[i], 0.f);
        if (wi <= 0) continue;
        last = int(i);
        if (up < acc + wi || i + 1 == w.size()) break;
        acc += wi;
    }
    double wi = std::max(w[size_t(last)], 0.f);
    if (pmf) *pmf = float(wi / sum);
    if (uRemapped) *uRemapped = ClampBelowOne(float((up - acc) / wi));
    return last;
}

// ---------------------------------------------------------------- disks

std::array<float, 2> SampleUniformDiskConcentric(float u0, float u1) {
    float ox = 2 * u0 - 1, oy = 2 * u1 - 1;
    if (ox == 0 && oy == 0) return {0, 0};
    float r, theta;
    if (std::abs(ox) > std::abs(oy)) {
        r = ox;
        theta = kPi / 4 * (oy / ox);
    } else {
        r = oy;
        theta = kPi / 2 - kPi / 4 * (ox / oy);
    }
    return {r * std::cos(theta), r * std::sin(theta)};
}

std::array<float, 2> InvertUniformDiskConcentric(std::array<float, 2> p) {
    float x = p[0], y = p[1];
    float R = std::sqrt(x * x + y * y);
    if (R == 0) return {0.5f, 0.5f};
    float phi = std::atan2(y, x);  // [-pi, pi]
    float ox, oy;
    if (std::abs(x) >= std::abs(y)) {
        float theta = phi;
        if (x < 0) theta = phi > 0 ? phi - kPi : phi + kPi;
        ox = x >= 0 ? R : -R;
        oy = theta * 4 / kPi * ox;
    } else {
        float theta = phi;
        if (y < 0) theta = phi + kPi;
        oy = y >= 0 ? R : -R;
        ox = (kPi / 2 - theta) * 4 / kPi * oy;
    }
    return {ClampBelowOne((ox + 1) / 2), ClampBelowOne((oy + 1) / 2)};
}

std::array<float, 2> SampleUniformDiskPolar(float u0, float u1) {
    float r = std::sqrt(u0), phi = 2 * kPi * u1;
    return {r * std::cos(phi), r * std::sin(phi)};
}

// ---------------------------------------------------------------- spheres

Vec3f SampleUniformSphere(float u0, float u1) {
    float z = 1 - 2 * u0;
    float r = std::sqrt(std::max(0.f, 1 - z * z));
    float phi = 2 * kPi * u1;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

std::array<float, 2> InvertUniformSphere(Vec3f w) {
    float phi = std::atan2(w.y, w.x);
    if (phi < 0) phi += 2 * kPi;
    return {ClampBelowOne((1 - w.z) / 2), ClampBelowOne(phi / (2 * kPi))};
}

Vec3f SampleUniformHemisphere(float u0, float u1) {
    float z = u0;
    float r = std::sqrt(std::max(0.f, 1 - z * z));
    float phi = 2 * kPi * u1;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3f SampleCosineHemisphere(float u0, float u1) {
    auto d = SampleUniformDiskConcentric(u0, u1);
    float z = std::sqrt(std::max(0.f, 1 - d[0] * d[0] - d[1] * d[1]));
    return {d[0], d[1], z};
}

std::array<float, 2> InvertCosineHemisphere(Vec3f w) {
    return InvertUniformDiskConcentric({w.x, w.y});
}

Vec3f SampleUniformCone(float u0, float u1, float cosThetaMax) {
    float cosTheta = (1 - u0) + u0 * cosThetaMax;
    float sinTheta = std::sqrt(std::max(0.f, 1 - cosTheta * cosTheta));
    float phi = 2 * kPi * u1;
    return {sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
}

float UniformConePdf(float cosThetaMax) { return 1 / (2 * kPi * (1 - cosThetaMax)); }

// ---------------------------------------------------------------- triangles

std::array<float, 3> SampleUniformTriangle(float u0, float u1) {
    // Heitz 2019, "A low-distortion map between triangle and square".
    float b0, b1;
    if (u0 < u1) {
        b0 = u0 / 2;
        b1 = u1 - b0;
    } else {
        b1 = u1 / 2;
        b0 = u0 - b1;
    }
    return {b0, b1, 1 - b0 - b1};
}

// ---------------------------------------------------------------- stratification

float Stratified1D(int index, int count, float jitter) {
    return ClampBelowOne((float(index) + jitter) / float(count));
}

std::array<float, 2> Stratified2D(int index, int nx, int ny, float ju, float jv) {
    int ix = index % nx, iy = index / nx;
    return {Stratified1D(ix, nx, ju), Stratified1D(iy, ny, jv)};
}

float RadicalInverse2(uint32_t i) {
    i = (i << 16) | (i >> 16);
    i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
    i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
    i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
    i = ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
    return ClampBelowOne(float(double(i) * 0x1p-32));
}

std::array<float, 2> Hammersley2D(uint32_t i, uint32_t n) {
    return {ClampBelowOne((float(i) + 0.5f) / float(n)), RadicalInverse2(i)};
}

}  // namespace dms::pbrt

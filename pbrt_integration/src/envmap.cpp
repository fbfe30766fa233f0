// envmap.cpp: sphere parameterisations and the importance-sampled environment map.
#include <dms_pbrt/envmap.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace dms::pbrt {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float SafeSqrt(float x) { return std::sqrt(std::max(x, 0.f)); }
float Clamp01(float x) { return std::min(std::max(x, 0.f), 1.f); }

}  // namespace

// ---------------------------------------------------------------- mappings

Vec3f EqualAreaSquareToSphere(float u, float v) {
    // Clarberg's octahedral equal-area map, as pbrt-v4's EqualAreaSquareToSphere.
    float a = 2 * u - 1, b = 2 * v - 1;
    float au = std::abs(a), av = std::abs(b);
    float signedDistance = 1 - (au + av);  // > 0 in the +z hemisphere (inner diamond)
    float r = 1 - std::abs(signedDistance);
    float phi = (r == 0 ? 1 : (av - au) / r + 1) * kPi / 4;
    float z = std::copysign(1 - r * r, signedDistance);
    float cosPhi = std::copysign(std::cos(phi), a), sinPhi = std::copysign(std::sin(phi), b);
    float s = r * SafeSqrt(2 - r * r);
    return {cosPhi * s, sinPhi * s, z};
}

std::array<float, 2> EqualAreaSphereToSquare(Vec3f d) {
    float len = Length(d);
    if (!(len > 0)) return {0.5f, 0.5f};
    d = d / len;
    float x = std::abs(d.x), y = std::abs(d.y), z = std::min(std::abs(d.z), 1.f);
    float r = SafeSqrt(1 - z);
    float a = std::max(x, y), b = std::min(x, y);
    float phi = a == 0 ? 0 : std::atan(b / a) * (2 / kPi);  // in [0, 1/2]
    if (x < y) phi = 1 - phi;
    float v = phi * r, u = r - v;
    if (d.z < 0) {
        std::swap(u, v);
        u = 1 - u;
        v = 1 - v;
    }
    u = std::copysign(u, d.x);
    v = std::copysign(v, d.y);
    return {Clamp01((u + 1) / 2), Clamp01((v + 1) / 2)};
}

std::array<float, 2> WrapEqualAreaSquare(std::array<float, 2> p) {
    if (p[0] < 0) {
        p[0] = -p[0];
        p[1] = 1 - p[1];
    } else if (p[0] > 1) {
        p[0] = 2 - p[0];
        p[1] = 1 - p[1];
    }
    if (p[1] < 0) {
        p[0] = 1 - p[0];
        p[1] = -p[1];
    } else if (p[1] > 1) {
        p[0] = 1 - p[0];
        p[1] = 2 - p[1];
    }
    return p;
}

Vec3f EquirectToDirection(float u, float v) {
    float theta = v * kPi, phi = u * 2 * kPi;
    float sinTheta = std::sin(theta);
    return {sinTheta * std::cos(phi), sinTheta * std::sin(phi), std::cos(theta)};
}

std::array<float, 2> DirectionToEquirect(Vec3f d) {
    float theta = std::atan2(std::sqrt(d.x * d.x + d.y * d.y), d.z);  // [0, pi]
    float phi = std::atan2(d.y, d.x);
    if (phi < 0) phi += 2 * kPi;
    return {Clamp01(phi / (2 * kPi)), Clamp01(theta / kPi)};
}

const char *ToString(EnvMapping m) {
    return m == EnvMapping::EqualAreaOctahedral ? "equal-area octahedral" : "equirectangular";
}

// ---------------------------------------------------------------- EnvironmentMap

EnvMapping EnvironmentMap::DetectMapping(const Image &img, const std::string &name) {
    if (img.width > 0 && img.width == img.height) return EnvMapping::EqualAreaOctahedral;
    if (img.height > 0 && img.width == 2 * img.height) return EnvMapping::Equirectangular;
    throw ImageError(name, std::to_string(img.width) + "x" + std::to_string(img.height) +
                               " environment map must be square (equal-area) or 2:1 "
                               "(equirectangular)");
}

// image_ is declared (so initialised) before mapping_.
EnvironmentMap::EnvironmentMap(Image img, const std::string &name)
    : image_(std::move(img)), mapping_(DetectMapping(image_, name)) {
    Init(name);
}

EnvironmentMap::EnvironmentMap(Image img, EnvMapping mapping, const std::string &name)
    : image_(std::move(img)), mapping_(mapping) {
    Init(name);
}

void EnvironmentMap::Init(const std::string &name) {
    const int w = image_.width, h = image_.height;
    if (w <= 0 || h <= 0 || image_.pixels.size() != size_t(w) * size_t(h))
        throw ImageError(name, "empty or inconsistent environment map image");
    if (mapping_ == EnvMapping::EqualAreaOctahedral && w != h)
        throw ImageError(name, std::to_string(w) + "x" + std::to_string(h) +
                                   " environment map must be square for the equal-area "
                                   "octahedral mapping");
    if (int64_t n = CountNonFinite(image_); n > 0)
        throw ImageError(name, "environment map has " + std::to_string(n) +
                                   " non-finite (NaN or Inf) pixels");
    for (RGB &c : image_.pixels)
        if (c.r < 0 || c.g < 0 || c.b < 0) {
            ++clampedNegative_;
            c = Max(c, RGB(0));
        }

    // Per-pixel mean of the bilinear reconstruction; its luminance times the pixel's share of
    // solid angle is the sampling weight, and the sum over pixels is the sphere integral.
    std::vector<float> weights(size_t(w) * size_t(h));
    double sum[3] = {0, 0, 0};
    for (int y = 0; y < h; ++y) {
        // Solid angle of row y per unit du (exact for equirect: 2 pi (cos theta0 - cos theta1)).
        double rowOmega = mapping_ == EnvMapping::EqualAreaOctahedral
                              ? 4.0 * std::numbers::pi / h
                              : 2.0 * std::numbers::pi * (std::cos(std::numbers::pi * y / h) -
                                                          std::cos(std::numbers::pi * (y + 1) / h));
        for (int x = 0; x < w; ++x) {
            RGB avg = CellAverage(x, y);
            weights[size_t(y) * size_t(w) + size_t(x)] = float(Luminance(avg) * rowOmega);
            for (int c = 0; c < 3; ++c) sum[c] += double(avg[c]) * rowOmega / w;
        }
    }
    const double inv4Pi = 1.0 / (4.0 * std::numbers::pi);
    average_ = RGB(float(sum[0] * inv4Pi), float(sum[1] * inv4Pi), float(sum[2] * inv4Pi));
    distribution_ = PiecewiseConstant2D(weights, w, h);
}

RGB EnvironmentMap::Texel(int x, int y) const {
    const int w = image_.width, h = image_.height;
    if (mapping_ == EnvMapping::Equirectangular) {
        x %= w;
        if (x < 0) x += w;
        y = std::clamp(y, 0, h - 1);
    } else {
        // Fold across the square's edges (continuous u -> -u, v -> 1 - v, etc.).
        if (x < 0) {
            x = -x - 1;
            y = h - 1 - y;
        } else if (x >= w) {
            x = 2 * w - 1 - x;
            y = h - 1 - y;
        }
        if (y < 0) {
            x = w - 1 - x;
            y = -y - 1;
        } else if (y >= h) {
            x = w - 1 - x;
            y = 2 * h - 1 - y;
        }
        x = std::clamp(x, 0, w - 1);
        y = std::clamp(y, 0, h - 1);
    }
    return image_.At(x, y);
}

RGB EnvironmentMap::CellAverage(int x, int y) const {
    // The bilinear hat of a pixel integrates to 3/4 over its own cell and 1/8 over each
    // neighbour's, per axis.
    constexpr float wt[3] = {0.125f, 0.75f, 0.125f};
    RGB s(0);
    for (int j = -1; j <= 1; ++j)
        for (int i = -1; i <= 1; ++i) s += Texel(x + i, y + j) * (wt[i + 1] * wt[j + 1]);
    return s;
}

float EnvironmentMap::Jacobian(float v) const {
    if (mapping_ == EnvMapping::EqualAreaOctahedral) return 4 * kPi;
    return 2 * kPi * kPi * std::sin(kPi * v);
}

std::array<float, 2> EnvironmentMap::DirectionToUV(Vec3f w) const {
    return mapping_ == EnvMapping::EqualAreaOctahedral ? EqualAreaSphereToSquare(w)
                                                       : DirectionToEquirect(w);
}

Vec3f EnvironmentMap::UVToDirection(float u, float v) const {
    return mapping_ == EnvMapping::EqualAreaOctahedral ? EqualAreaSquareToSphere(u, v)
                                                       : EquirectToDirection(u, v);
}

RGB EnvironmentMap::Lookup(Vec3f wLight) const {
    if (!(LengthSquared(wLight) > 0)) return RGB(0);
    auto [u, v] = DirectionToUV(wLight);
    float px = u * float(image_.width) - 0.5f, py = v * float(image_.height) - 0.5f;
    float fx = std::floor(px), fy = std::floor(py);
    int x0 = int(fx), y0 = int(fy);
    float dx = px - fx, dy = py - fy;
    return (Texel(x0, y0) * (1 - dx) + Texel(x0 + 1, y0) * dx) * (1 - dy) +
           (Texel(x0, y0 + 1) * (1 - dx) + Texel(x0 + 1, y0 + 1) * dx) * dy;
}

Vec3f EnvironmentMap::Sample(float u0, float u1, float *pdf) const {
    float pdfUV = 0;
    auto uv = distribution_.Sample(u0, u1, &pdfUV);
    float jac = Jacobian(uv[1]);
    *pdf = jac > 0 ? pdfUV / jac : 0.f;
    return Normalize(UVToDirection(uv[0], uv[1]));
}

float EnvironmentMap::Pdf(Vec3f wLight) const {
    if (!(LengthSquared(wLight) > 0)) return 0;
    auto uv = DirectionToUV(wLight);
    uv[0] = std::min(uv[0], kOneMinusEpsilon);
    uv[1] = std::min(uv[1], kOneMinusEpsilon);
    float jac = Jacobian(uv[1]);
    return jac > 0 ? distribution_.Pdf(uv) / jac : 0.f;
}

}  // namespace dms::pbrt

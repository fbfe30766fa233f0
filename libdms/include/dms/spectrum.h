// dms/spectrum.h: RGB triples. libdms is an RGB renderer (linear sRGB primaries); spectral inputs
// are converted by the host.
#pragma once

#include <algorithm>
#include <cmath>

namespace dms {

struct RGB {
    float r = 0, g = 0, b = 0;

    constexpr RGB() = default;
    constexpr explicit RGB(float v) : r(v), g(v), b(v) {}
    constexpr RGB(float r_, float g_, float b_) : r(r_), g(g_), b(b_) {}

    constexpr float operator[](int i) const { return i == 0 ? r : (i == 1 ? g : b); }
    constexpr float &operator[](int i) { return i == 0 ? r : (i == 1 ? g : b); }

    constexpr RGB operator+(RGB o) const { return {r + o.r, g + o.g, b + o.b}; }
    constexpr RGB operator-(RGB o) const { return {r - o.r, g - o.g, b - o.b}; }
    constexpr RGB operator*(RGB o) const { return {r * o.r, g * o.g, b * o.b}; }
    constexpr RGB operator/(RGB o) const { return {r / o.r, g / o.g, b / o.b}; }
    constexpr RGB operator*(float s) const { return {r * s, g * s, b * s}; }
    constexpr RGB operator/(float s) const { return {r / s, g / s, b / s}; }
    constexpr RGB &operator+=(RGB o) { r += o.r; g += o.g; b += o.b; return *this; }
    constexpr RGB &operator*=(RGB o) { r *= o.r; g *= o.g; b *= o.b; return *this; }
    constexpr RGB &operator*=(float s) { r *= s; g *= s; b *= s; return *this; }
    constexpr bool operator==(const RGB &) const = default;
};

constexpr RGB operator*(float s, RGB c) { return c * s; }
/// Largest channel: what every error *bound* in libdms compares against a threshold.
constexpr float MaxComponent(RGB c) { return std::max(c.r, std::max(c.g, c.b)); }
/// Rec. 709 luminance: what *weights* (representative positions, importance) use.
constexpr float Luminance(RGB c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }
constexpr float Average(RGB c) { return (c.r + c.g + c.b) / 3.f; }
constexpr RGB Max(RGB a, RGB b) { return {std::max(a.r, b.r), std::max(a.g, b.g), std::max(a.b, b.b)}; }
constexpr RGB Min(RGB a, RGB b) { return {std::min(a.r, b.r), std::min(a.g, b.g), std::min(a.b, b.b)}; }
inline bool IsFinite(RGB c) { return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b); }
constexpr bool IsBlack(RGB c) { return c.r == 0 && c.g == 0 && c.b == 0; }

}  // namespace dms

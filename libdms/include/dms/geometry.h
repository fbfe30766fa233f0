// dms/geometry.h: the small vector and bounding-box types libdms exchanges with its host.
//
// Conventions: right-handed world space, in the host's scene units. Directions are unit vectors
// pointing *away* from the surface point they belong to (as pbrt's wo/wi). Everything is float:
// positions in scenes of any scale keep ~7 digits, which the diffusion gathers need (they work on
// distances of a few mean free paths, not on absolute coordinates).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace dms {

struct Vec3f {
    float x = 0, y = 0, z = 0;

    constexpr Vec3f() = default;
    constexpr Vec3f(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}

    constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr float &operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }

    constexpr Vec3f operator+(Vec3f b) const { return {x + b.x, y + b.y, z + b.z}; }
    constexpr Vec3f operator-(Vec3f b) const { return {x - b.x, y - b.y, z - b.z}; }
    constexpr Vec3f operator-() const { return {-x, -y, -z}; }
    constexpr Vec3f operator*(float s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3f operator/(float s) const { return {x / s, y / s, z / s}; }
    constexpr Vec3f &operator+=(Vec3f b) { x += b.x; y += b.y; z += b.z; return *this; }
    constexpr Vec3f &operator-=(Vec3f b) { x -= b.x; y -= b.y; z -= b.z; return *this; }
    constexpr Vec3f &operator*=(float s) { x *= s; y *= s; z *= s; return *this; }
    constexpr bool operator==(const Vec3f &) const = default;
};

constexpr Vec3f operator*(float s, Vec3f v) { return v * s; }
constexpr float Dot(Vec3f a, Vec3f b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3f Cross(Vec3f a, Vec3f b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr float LengthSquared(Vec3f v) { return Dot(v, v); }
inline float Length(Vec3f v) { return std::sqrt(LengthSquared(v)); }
inline float Distance(Vec3f a, Vec3f b) { return Length(a - b); }
constexpr float DistanceSquared(Vec3f a, Vec3f b) { return LengthSquared(a - b); }
/// Unit vector along v; v must not be zero.
inline Vec3f Normalize(Vec3f v) { return v / Length(v); }
constexpr Vec3f Min(Vec3f a, Vec3f b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
constexpr Vec3f Max(Vec3f a, Vec3f b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
constexpr float MaxComponent(Vec3f v) { return std::max(v.x, std::max(v.y, v.z)); }
inline bool IsFinite(Vec3f v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

/// Axis-aligned box. A default-constructed box is empty (pMin > pMax) and unions correctly.
struct Bounds3f {
    Vec3f pMin{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
               std::numeric_limits<float>::max()};
    Vec3f pMax{std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
               std::numeric_limits<float>::lowest()};

    constexpr Bounds3f() = default;
    constexpr explicit Bounds3f(Vec3f p) : pMin(p), pMax(p) {}
    constexpr Bounds3f(Vec3f a, Vec3f b) : pMin(Min(a, b)), pMax(Max(a, b)) {}

    constexpr bool IsEmpty() const { return pMin.x > pMax.x || pMin.y > pMax.y || pMin.z > pMax.z; }
    constexpr Vec3f Diagonal() const { return pMax - pMin; }
    constexpr Vec3f Centroid() const { return (pMin + pMax) * 0.5f; }
    /// Index (0, 1, 2) of the longest axis.
    constexpr int MaxDimension() const {
        Vec3f d = Diagonal();
        return (d.x > d.y && d.x > d.z) ? 0 : (d.y > d.z ? 1 : 2);
    }
    constexpr bool Inside(Vec3f p) const {
        return p.x >= pMin.x && p.x <= pMax.x && p.y >= pMin.y && p.y <= pMax.y &&
               p.z >= pMin.z && p.z <= pMax.z;
    }
    constexpr Bounds3f &Extend(Vec3f p) { pMin = Min(pMin, p); pMax = Max(pMax, p); return *this; }
    constexpr Bounds3f &Extend(const Bounds3f &b) {
        pMin = Min(pMin, b.pMin); pMax = Max(pMax, b.pMax); return *this;
    }
};

constexpr Bounds3f Union(Bounds3f a, const Bounds3f &b) { return a.Extend(b); }

/// Squared distance from p to the closest point of b (0 if p is inside).
constexpr float DistanceSquared(Vec3f p, const Bounds3f &b) {
    float d2 = 0;
    for (int i = 0; i < 3; ++i) {
        float d = std::max(std::max(b.pMin[i] - p[i], 0.f), p[i] - b.pMax[i]);
        d2 += d * d;
    }
    return d2;
}

/// Squared shortest distance between two boxes (0 if they overlap).
constexpr float DistanceSquared(const Bounds3f &a, const Bounds3f &b) {
    float d2 = 0;
    for (int i = 0; i < 3; ++i) {
        float d = std::max(std::max(a.pMin[i] - b.pMax[i], 0.f), b.pMin[i] - a.pMax[i]);
        d2 += d * d;
    }
    return d2;
}

}  // namespace dms

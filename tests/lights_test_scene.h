// Test-only scenes for the light-clustering tests: receivers on a bumpy floor, random VPLs of all
// three types, and a Visibility that intersects rays with a few spheres.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <dms/geometry.h>
#include <dms/lights/light_clusters.h>
#include <dms/light_samples.h>
#include <dms/scene_input.h>
#include <dms/spectrum.h>

namespace lightstest {

using namespace dms;

struct Sphere {
    Vec3f c;
    float r;
};

/// True if the segment o + t d, t in [tMin, tMax], hits the sphere.
inline bool HitsSphere(const ShadowRay &ray, const Sphere &s) {
    Vec3f oc = ray.o - s.c;
    double b = Dot(oc, ray.d), c = double(Dot(oc, oc)) - double(s.r) * s.r;
    double disc = b * b - c;
    if (disc < 0) return false;
    double q = std::sqrt(disc);
    double t0 = -b - q, t1 = -b + q;
    return (t0 >= ray.tMin && t0 <= ray.tMax) || (t1 >= ray.tMin && t1 <= ray.tMax);
}

class SphereVisibility : public Visibility {
  public:
    explicit SphereVisibility(std::vector<Sphere> s) : spheres(std::move(s)) {}
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occluded) const override {
        for (size_t i = 0; i < rays.size(); ++i) {
            occluded[i] = 0;
            for (const Sphere &s : spheres)
                if (HitsSphere(rays[i], s)) occluded[i] = 1;
        }
    }
    std::vector<Sphere> spheres;
};

/// Receivers on a gently curved floor z = h(x, y) over [0, 1]^2, generated slice by slice:
/// a g x g grid of slices with k x k receivers each (so slices are contiguous index ranges).
struct Receivers {
    std::vector<Vec3f> p, n;
    std::vector<float> eta;
    std::vector<Slice> slices;
    ReceiverSet Set() const { return ReceiverSet{p, n, eta}; }
};

inline Receivers MakeFloor(int g, int k, float eta, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    Receivers r;
    for (int sy = 0; sy < g; ++sy)
        for (int sx = 0; sx < g; ++sx) {
            uint32_t begin = uint32_t(r.p.size());
            for (int i = 0; i < k * k; ++i) {
                float x = (sx + u(rng)) / g, y = (sy + u(rng)) / g;
                // h = 0.1 sin(3x) cos(2y): normal from the gradient.
                float z = 0.1f * std::sin(3 * x) * std::cos(2 * y);
                float hx = 0.3f * std::cos(3 * x) * std::cos(2 * y);
                float hy = -0.2f * std::sin(3 * x) * std::sin(2 * y);
                r.p.push_back({x, y, z});
                r.n.push_back(Normalize(Vec3f(-hx, -hy, 1)));
                r.eta.push_back(eta);
            }
            r.slices.push_back({begin, uint32_t(r.p.size())});
        }
    return r;
}

/// `count` random VPLs: 50% oriented (above the floor, facing down-ish), 12.5% omni, 12.5% spot,
/// 25% directional (some below the horizon: they light nothing). Grey if !coloured.
inline std::vector<Vpl> MakeLights(int count, bool coloured, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<Vpl> lights;
    for (int i = 0; i < count; ++i) {
        Vpl l;
        float t = u(rng);
        float a = 0.2f + u(rng);
        RGB c = coloured ? RGB(a * (0.3f + u(rng)), a * (0.3f + u(rng)), a * (0.3f + u(rng))) : RGB(a);
        if (t < 0.5f) {
            l.type = VplType::Oriented;
            l.p = {-0.5f + 2 * u(rng), -0.5f + 2 * u(rng), 0.3f + 1.2f * u(rng)};
            l.n = Normalize(Vec3f(u(rng) - 0.5f, u(rng) - 0.5f, -1.f));
            l.intensity = c * 0.05f;
        } else if (t < 0.625f) {
            l.type = VplType::Omni;
            l.p = {-0.5f + 2 * u(rng), -0.5f + 2 * u(rng), 0.3f + 1.2f * u(rng)};
            l.intensity = c * 0.05f;
        } else if (t < 0.75f) {
            l.type = VplType::Spot;  // 30-40 degree cone, pointing down-ish
            l.p = {-0.5f + 2 * u(rng), -0.5f + 2 * u(rng), 0.3f + 1.2f * u(rng)};
            l.n = Normalize(Vec3f(u(rng) - 0.5f, u(rng) - 0.5f, -1.f));
            l.cosFalloffStart = 0.866f;
            l.cosFalloffEnd = 0.766f;
            l.intensity = c * 0.1f;
        } else {
            l.type = VplType::Directional;
            float z = 2 * u(rng) - 0.8f, phi = 6.2831853f * u(rng);
            float s = std::sqrt(std::max(0.f, 1 - z * z));
            l.p = {s * std::cos(phi), s * std::sin(phi), z};
            l.intensity = c * 0.02f;
        }
        lights.push_back(l);
    }
    return lights;
}

/// A sphere hovering over the floor's centre (casts a soft shadow from the many VPLs).
inline SphereVisibility MakeOccluder() { return SphereVisibility({{{0.5f, 0.5f, 0.35f}, 0.15f}}); }

/// Test-side Fresnel entry transmittance (unpolarized dielectric), independent of libdms.
inline double FresnelEntry(double eta, double cosI) {
    double sin2T = (1 - cosI * cosI) / (eta * eta);
    if (sin2T >= 1) return 0;
    double cosT = std::sqrt(1 - sin2T);
    double rs = (cosI - eta * cosT) / (cosI + eta * cosT);
    double rp = (eta * cosI - cosT) / (eta * cosI + cosT);
    return 1 - 0.5 * (rs * rs + rp * rp);
}

/// Exact irradiance by a direct loop over the lights, independent of libdms' batching.
inline RGB DirectIrradiance(Vec3f p, Vec3f n, float eta, std::span<const Vpl> lights,
                            const SphereVisibility &vis, float clamp2, float eps) {
    double sum[3] = {0, 0, 0};
    for (const Vpl &l : lights) {
        ShadowRay ray;
        RGB e = VplIrradiance(l, p, n, clamp2, eps, &ray);
        if (IsBlack(e)) continue;
        bool blocked = false;
        for (const Sphere &s : vis.spheres) blocked |= HitsSphere(ray, s);
        if (blocked) continue;
        double ft = FresnelEntry(eta, Dot(n, ray.d));
        for (int c = 0; c < 3; ++c) sum[c] += ft * e[c];
    }
    return RGB(float(sum[0]), float(sum[1]), float(sum[2]));
}

}  // namespace lightstest

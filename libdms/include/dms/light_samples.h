// dms/light_samples.h: virtual point lights (VPLs), the columns of the Light-to-Surface matrix.
//
// The host discretises its emitters into VPLs (paper Sec. 3; e.g. directional VPLs from an
// environment map, oriented VPLs on area lights, indirect VPLs from photon hits). libdms treats
// every light sample the same way, in every method, through VplIrradiance().
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <dms/geometry.h>
#include <dms/scene_input.h>
#include <dms/spectrum.h>

namespace dms {

enum class VplType : uint8_t {
    Directional,  ///< at infinity; `p` is the unit direction *towards* the light
    Oriented,     ///< point with a cosine lobe around `n` (area-light samples, indirect VPLs)
    Omni,         ///< isotropic point light
    Spot,         ///< point light with pbrt-v4's spot falloff about `n` (see SpotFalloff)
};

/// One light sample. `intensity` is radiant intensity (W/sr) for Oriented (along `n`), Spot (inside
/// the inner cone) and Omni
/// lights, and irradiance at normal incidence (W/m^2) for Directional ones.
struct Vpl {
    VplType type = VplType::Omni;
    Vec3f p;  ///< position, or direction towards the light for Directional
    Vec3f n;  ///< emission normal (Oriented), or spot axis (Spot)
    RGB intensity;
    /// Spot only: cosines of the angles where the falloff starts (full intensity inside) and
    /// ends (zero outside); pbrt-v4: cos(coneangle - conedelta) and cos(coneangle).
    float cosFalloffStart = 1, cosFalloffEnd = 1;
};

/// pbrt-v4's spot falloff: smoothstep of cosTheta from cosFalloffEnd (0) to cosFalloffStart (1).
/// Always in [0, 1].
inline float SpotFalloff(const Vpl &l, float cosTheta) {
    if (l.cosFalloffStart <= l.cosFalloffEnd) return cosTheta >= l.cosFalloffStart ? 1.f : 0.f;
    float t = std::clamp((cosTheta - l.cosFalloffEnd) / (l.cosFalloffStart - l.cosFalloffEnd), 0.f, 1.f);
    return t * t * (3 - 2 * t);
}

/// Offset of a shadow ray's end at the point q, along the ray: the host's `rayEpsilon` (a floor,
/// SceneInput::rayEpsilon) or 2^-16 max |q_i|, whichever is larger. A surface point carries a
/// rounding error of a few float ulps of its coordinates (2^-24 relative each), so the surface
/// it lies on is re-hit within that error / cos(incidence) of it: 2^-16 (~256 ulps) covers every
/// incidence down to cos ~ 1/16. It scales with the point, not with the scene: a neighbour
/// 0.05 away of a 0.2-sized object stays visible in a scene 2000 wide.
inline float RayOffset(Vec3f q, float rayEpsilon) {
    const float m = std::max(std::abs(q.x), std::max(std::abs(q.y), std::abs(q.z)));
    return std::max(rayEpsilon, 0x1p-16f * m);
}

/// The unoccluded contribution of a VPL to the irradiance at a surface point (p, n), and the
/// shadow ray that decides its visibility. `clampDistance2` is the squared distance clamp of the
/// 1/d^2 singularity (0: no clamp). Returns black (and a zero-length ray) when the light is behind
/// either surface; the caller then need not trace the ray. The ray's start and end are offset by
/// RayOffset(p or the light's position, rayEpsilon) against self-intersection (the end also by
/// 1e-4 of the distance).
inline RGB VplIrradiance(const Vpl &l, Vec3f p, Vec3f n, float clampDistance2, float rayEpsilon,
                         ShadowRay *ray) {
    *ray = ShadowRay{p, n, 0.f, 0.f};
    if (l.type == VplType::Directional) {
        float cosS = Dot(n, l.p);
        if (cosS <= 0) return RGB();
        *ray = ShadowRay{p, l.p, RayOffset(p, rayEpsilon), std::numeric_limits<float>::infinity()};
        return l.intensity * cosS;
    }
    Vec3f toLight = l.p - p;
    float d2 = LengthSquared(toLight);
    if (!(d2 > 0)) return RGB();
    float d = std::sqrt(d2);
    Vec3f w = toLight / d;
    float cosS = Dot(n, w);
    if (cosS <= 0) return RGB();
    float cosL = l.type == VplType::Oriented ? -Dot(l.n, w)
                 : l.type == VplType::Spot   ? SpotFalloff(l, -Dot(l.n, w))
                                             : 1.f;
    if (cosL <= 0) return RGB();
    *ray = ShadowRay{p, w, RayOffset(p, rayEpsilon), d * (1.f - 1e-4f) - RayOffset(l.p, rayEpsilon)};
    if (ray->tMax <= ray->tMin) ray->tMax = ray->tMin;  // nearly touching: treat as visible
    return l.intensity * (cosS * cosL / std::max(d2, clampDistance2));
}

}  // namespace dms

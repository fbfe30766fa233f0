// Test-only synthetic scenes for the DMS / JB tests and the DMS benchmark: an icosphere of a
// better-dipole medium, VPLs, camera samples placed on the mesh, and a tiny Visibility (sphere
// occluders; the icosphere is convex, so its self-shadowing is exactly the back-facing test that
// VplIrradiance already does).
#pragma once

#include <dms/methods/gather_kernel.h>
#include <dms/multiple_scattering.h>
#include <dms/diffusion/profile.h>
#include <dms/sampling/surface_samples.h>
#include <dms/scene_input.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

namespace dms_test {

using namespace dms;

struct Mesh {
    std::vector<Vec3f> positions;
    std::vector<uint32_t> indices;
};

/// Icosphere of radius r centred at c, `subdiv` midpoint subdivisions (20 * 4^subdiv triangles),
/// counter-clockwise seen from outside.
inline Mesh Icosphere(int subdiv, float r = 1.f, Vec3f c = {}) {
    const float t = (1.f + std::sqrt(5.f)) / 2.f;
    std::vector<Vec3f> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                            {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<uint32_t> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                               11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                               3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    for (auto &p : v) p = Normalize(p);
    for (int s = 0; s < subdiv; ++s) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            auto key = std::make_pair(std::min(a, b), std::max(a, b));
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back(Normalize((v[a] + v[b]) * 0.5f));
            return mid[key] = uint32_t(v.size() - 1);
        };
        std::vector<uint32_t> g;
        for (size_t i = 0; i < f.size(); i += 3) {
            uint32_t a = f[i], b = f[i + 1], cc = f[i + 2];
            uint32_t ab = midpoint(a, b), bc = midpoint(b, cc), ca = midpoint(cc, a);
            g.insert(g.end(), {a, ab, ca, b, bc, ab, cc, ca, bc, ab, bc, ca});
        }
        f.swap(g);
    }
    Mesh m;
    for (auto &p : v) m.positions.push_back(p * r + c);
    m.indices = f;
    return m;
}

/// Occlusion by a list of spheres (centre, radius). Thread-safe, never throws.
class SphereVisibility final : public Visibility {
  public:
    struct Sphere {
        Vec3f c;
        float r;
    };
    std::vector<Sphere> spheres;
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occ) const override {
        for (size_t i = 0; i < rays.size(); ++i) {
            occ[i] = 0;
            const ShadowRay &ray = rays[i];
            for (const Sphere &s : spheres) {
                Vec3f oc = ray.o - s.c;
                float b = Dot(oc, ray.d), cc = Dot(oc, oc) - s.r * s.r;
                float disc = b * b - cc;
                if (disc < 0) continue;
                float sq = std::sqrt(disc);
                float t0 = -b - sq, t1 = -b + sq;
                if ((t0 >= ray.tMin && t0 <= ray.tMax) || (t1 >= ray.tMin && t1 <= ray.tMax)) {
                    occ[i] = 1;
                    break;
                }
            }
        }
    }
};

/// A medium with mean free path ~mfp scene units (better dipole, eta 1.3, marble-like albedo).
inline DiffusionProfile TestMedium(float mfp) {
    MediumCoefficients c;
    float st = 1.f / mfp;
    c.sigma_a = RGB(0.002f, 0.005f, 0.012f) * st;
    c.sigma_s_prime = RGB(st) - c.sigma_a;
    c.eta = 1.3f;
    return DiffusionProfile::Create(ProfileModel::BetterDipole, c);
}

/// `n` random points on the mesh's triangles whose normal satisfies Dot(n, dir) >= minCos,
/// viewed head-on (wo = n, as an orthographic camera along -dir would roughly see them).
inline std::vector<CameraSample> CameraSamplesOnMesh(const Mesh &m, int n, Vec3f dir, float minCos,
                                                     uint32_t seed, uint32_t object = 0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<uint32_t> tris;
    for (uint32_t t = 0; t < m.indices.size() / 3; ++t) {
        Vec3f a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
              c = m.positions[m.indices[3 * t + 2]];
        Vec3f nn = Normalize(Cross(b - a, c - a));
        if (Dot(nn, dir) >= minCos) tris.push_back(t);
    }
    std::vector<CameraSample> out;
    if (tris.empty()) return out;
    for (int i = 0; i < n; ++i) {
        uint32_t t = tris[std::min<size_t>(tris.size() - 1, size_t(u(rng) * tris.size()))];
        Vec3f a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
              c = m.positions[m.indices[3 * t + 2]];
        float s1 = std::sqrt(u(rng)), s2 = u(rng);
        CameraSample cs;
        cs.p = a * (1 - s1) + b * (s1 * (1 - s2)) + c * (s1 * s2);
        cs.n = Normalize(Cross(b - a, c - a));
        Vec3f w = Normalize(cs.n * 0.8f + dir * 0.6f);
        cs.wo = Dot(w, cs.n) > 0.05f ? w : cs.n;
        cs.object = object;
        out.push_back(cs);
    }
    return out;
}

/// `nDir` directional VPLs inside a cone of half-angle acos(minCos) around `dir`, plus `nPoint`
/// omni VPLs on a shell of radius `shell` in the same cone; total power per kind ~`power`.
inline std::vector<Vpl> ConeLights(int nDir, int nPoint, Vec3f dir, float minCos, float shell,
                                   float power, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    auto direction = [&]() {
        for (;;) {
            Vec3f d{u(rng), u(rng), u(rng)};
            float l2 = LengthSquared(d);
            if (l2 > 1 || l2 < 1e-4f) continue;
            d = d / std::sqrt(l2);
            if (Dot(d, dir) >= minCos) return d;
        }
    };
    std::vector<Vpl> out;
    for (int i = 0; i < nDir; ++i) {
        Vpl l;
        l.type = VplType::Directional;
        l.p = direction();
        float h = 0.5f + 0.5f * (u(rng) + 1.f) / 2.f;
        l.intensity = RGB(h, 0.9f * h, 0.8f) * (power / float(std::max(1, nDir)));
        out.push_back(l);
    }
    for (int i = 0; i < nPoint; ++i) {
        Vpl l;
        l.type = VplType::Omni;
        l.p = direction() * shell;
        l.intensity = RGB(0.7f, 0.8f, 1.f) * (power * shell * shell / float(std::max(1, nPoint)));
        out.push_back(l);
    }
    return out;
}

/// Holds everything a SceneInput points to.
struct TestScene {
    Mesh mesh;
    std::vector<TranslucentObject> objects;
    std::vector<DiffusionProfile> media;
    std::vector<Vpl> lights;
    std::vector<CameraSample> cameraSamples;
    SphereVisibility visibility;
    SceneInput Input() const {
        SceneInput in;
        in.objects = objects;
        in.media = media;
        in.lights = lights;
        in.cameraSamples = cameraSamples;
        in.visibility = &visibility;
        in.sceneRadius = 4;
        in.rayEpsilon = 1e-4f;
        return in;
    }
};

/// The icosphere test scene: unit sphere, lights from the +z cone, camera samples on the part
/// facing `camDir` with Dot(n, camDir) >= camMinCos, an occluder sphere between some lights and
/// the object if `occluder`.
inline TestScene MakeSphereScene(int subdiv, float mfp, int nDirLights, int nPointLights,
                                 float lightMinCos, int nCamera, Vec3f camDir, float camMinCos,
                                 bool occluder, uint32_t seed = 1) {
    TestScene s;
    s.mesh = Icosphere(subdiv);
    TranslucentObject o;
    o.mesh.positions = s.mesh.positions;
    o.mesh.indices = s.mesh.indices;
    o.medium = 0;
    s.objects.push_back(o);
    s.media.push_back(TestMedium(mfp));
    s.lights = ConeLights(nDirLights, nPointLights, Vec3f(0, 0, 1), lightMinCos, 3.f, 1.f, seed);
    s.cameraSamples = CameraSamplesOnMesh(s.mesh, nCamera, camDir, camMinCos, seed + 7);
    if (occluder) s.visibility.spheres.push_back({Vec3f(0.6f, 0.f, 1.6f), 0.35f});
    return s;
}

/// Root-mean-square error of a against b over the max... per channel, and mean of b.
inline double Rmse(const std::vector<RGB> &a, const std::vector<RGB> &b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) s += double(a[i][c] - b[i][c]) * double(a[i][c] - b[i][c]);
    return std::sqrt(s / double(3 * std::max<size_t>(1, a.size())));
}
inline double Mean(const std::vector<RGB> &a) {
    double s = 0;
    for (const RGB &c : a) s += double(c.r) + c.g + c.b;
    return s / double(3 * std::max<size_t>(1, a.size()));
}
inline double MaxRelDiff(const std::vector<RGB> &a, const std::vector<RGB> &b) {
    double mx = 0, ref = 0;
    for (const RGB &c : b) ref = std::max(ref, double(MaxComponent(c)));
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            double d = std::abs(double(a[i][c]) - b[i][c]);
            double den = std::max(std::abs(double(b[i][c])), 1e-3 * ref);
            mx = std::max(mx, d / den);
        }
    return mx;
}

// Independent brute force on the same samples: E_j = sum_k Ft * VplIrradiance * V (double),
// L = ExitFactor * sum_j K E_j A_j over the camera sample's object, K the kernel of
// common.kernelGeometry (DiffusionProfile::Kernel, the methods' kernel).
inline std::vector<RGB> BruteForce(const SceneInput &scene, const CommonOptions &common,
                            const SurfaceSampleSet &set) {
    std::vector<std::array<double, 3>> E(set.size(), {0, 0, 0});
    const float clamp2 = common.vplClampDistance * common.vplClampDistance;
    for (size_t j = 0; j < set.size(); ++j) {
        const SurfaceSample &s = set.samples[j];
        const DiffusionProfile &prof = scene.media[scene.objects[s.object].medium];
        for (const Vpl &l : scene.lights) {
            ShadowRay ray;
            RGB e = VplIrradiance(l, s.p, s.n, clamp2, scene.rayEpsilon, &ray);
            if (IsBlack(e)) continue;
            uint8_t occ = 0;
            scene.visibility->Occluded(std::span<const ShadowRay>(&ray, 1), std::span<uint8_t>(&occ, 1));
            if (occ) continue;
            float ft = EntryTransmittance(prof.Eta(), Dot(s.n, ray.d));
            for (int c = 0; c < 3; ++c) E[j][c] += double(ft) * e[c];
        }
    }
    std::vector<RGB> out(scene.cameraSamples.size());
    // The kernel every method uses (R_d with the samples' footprint).
    const std::vector<DiffusionProfile> kernels = GatherKernels(scene, set, common);
    for (size_t i = 0; i < out.size(); ++i) {
        const CameraSample &cs = scene.cameraSamples[i];
        const DiffusionProfile prof =
            scene.media[scene.objects[cs.object].medium].WithGeometry(common.kernelGeometry);
        double acc[3] = {0, 0, 0};
        for (size_t j = 0; j < set.size(); ++j) {
            const SurfaceSample &s = set.samples[j];
            if (s.object != cs.object) continue;
            RGB rd = kernels[cs.object].Kernel(cs.p - s.p, s.n, cs.n);
            for (int c = 0; c < 3; ++c) acc[c] += double(rd[c]) * E[j][c] * s.area;
        }
        float k = ExitFactor(prof, Dot(cs.n, cs.wo), common.exitNormalization);
        out[i] = RGB(float(acc[0] * k), float(acc[1] * k), float(acc[2] * k));
    }
    return out;
}

}  // namespace dms_test

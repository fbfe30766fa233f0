// VPL generation: direct samples of every emitter and instant-radiosity photon paths (vpls.h).
#include <dms_pbrt/vpls.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include <dms/diffusion/fresnel.h>
#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/sampling.h>

#include "host_rng.h"

namespace dms::pbrt {

namespace {
using detail::HostRng;
using detail::RngStream;
constexpr float kPi = std::numbers::pi_v<float>;


/// Point i of an n-point Hammersley set rotated (Cranley-Patterson) by (r0, r1).
std::array<float, 2> RotatedHammersley(uint32_t i, uint32_t n, float r0, float r1) {
    std::array<float, 2> h = Hammersley2D(i, n);
    float a = h[0] + r0, b = h[1] + r1;
    a -= std::floor(a);
    b -= std::floor(b);
    return {std::min(a, kOneMinusEpsilon), std::min(b, kOneMinusEpsilon)};
}

/// Splits `total` over weights (largest remainder), at least one each when total >= count.
std::vector<int> Apportion(int total, const std::vector<float> &w) {
    std::vector<int> out(w.size(), 0);
    if (w.empty() || total <= 0) return out;
    double sum = 0;
    for (float x : w) sum += std::max(x, 0.f);
    int base = total >= int(w.size()) ? 1 : 0;
    int rest = total - base * int(w.size());
    std::vector<std::pair<double, size_t>> rem;
    int given = 0;
    for (size_t i = 0; i < w.size(); ++i) {
        double share = sum > 0 ? rest * std::max(w[i], 0.f) / sum : double(rest) / w.size();
        int fl = int(std::floor(share));
        out[i] = base + fl;
        given += fl;
        rem.push_back({share - fl, i});
    }
    std::stable_sort(rem.begin(), rem.end(), [](auto &a, auto &b) { return a.first > b.first; });
    for (int k = 0; k < rest - given && k < int(rem.size()); ++k) out[rem[k].second]++;
    return out;
}

/// A photon leaving a light: ray and flux weight alpha (before division by N_paths).
struct Photon {
    Ray ray;
    RGB alpha;
    bool valid = false;
};

Photon EmitPhoton(const LightSet &L, const std::vector<float> &lum, Vec3f center, float radius,
                  Rng &rng) {
    Photon ph;
    float pmf = 0, u = rng.UniformFloat();
    int k = SampleDiscrete(lum, u, &pmf);
    if (k < 0 || !(pmf > 0)) return ph;
    float u0 = rng.UniformFloat(), u1 = rng.UniformFloat(), u2 = rng.UniformFloat(), u3 = rng.UniformFloat();
    size_t i = size_t(k);
    auto diskOrigin = [&](Vec3f w) {  // a point on the bounding disk facing w, outside the scene
        std::array<float, 2> d = SampleUniformDiskConcentric(u2, u3);
        Vec3f s, t;
        CoordinateFrame(w, &s, &t);
        return center + w * (2 * radius) + (s * d[0] + t * d[1]) * radius;
    };
    float diskArea = kPi * radius * radius;
    if (i < L.points.size()) {
        const PointLight &l = L.points[i];
        ph.ray = Ray{l.p, SampleUniformSphere(u0, u1), 0.f, INFINITY};
        ph.alpha = l.I * (4 * kPi / pmf);
    } else if ((i -= L.points.size()) < L.spots.size()) {
        const SpotLight &l = L.spots[i];
        Vec3f wl = SampleUniformCone(u0, u1, l.cosFalloffEnd);
        Vec3f w = FrameToWorld(wl, l.axis);
        ph.ray = Ray{l.p, w, 0.f, INFINITY};
        ph.alpha = l.Intensity(w) / (UniformConePdf(l.cosFalloffEnd) * pmf);
    } else if ((i -= L.spots.size()) < L.distant.size()) {
        const DistantLight &l = L.distant[i];
        ph.ray = Ray{diskOrigin(l.w), -l.w, 0.f, INFINITY};
        ph.alpha = l.E * (diskArea / pmf);
    } else if ((i -= L.distant.size()) < L.infinite.size()) {
        const InfiniteLight &l = L.infinite[i];
        float pdf = 0;
        Vec3f w = l.Sample(u0, u1, &pdf);
        if (!(pdf > 0)) return ph;
        ph.ray = Ray{diskOrigin(w), -w, 0.f, INFINITY};
        ph.alpha = l.Le(w) * (diskArea / (pdf * pmf));
    } else {
        i -= L.infinite.size();
        const DiffuseAreaLight &l = L.areas[i];
        float uSide = rng.UniformFloat();
        const EmitterTriangle &t = l.triangles[size_t(l.SampleTriangle(u0))];
        std::array<float, 3> b = SampleUniformTriangle(u2, u3);
        Vec3f p = t.p0 * b[0] + t.p1 * b[1] + t.p2 * b[2];
        Vec3f n = (l.twoSided && uSide < 0.5f) ? -t.n : t.n;
        Vec3f w = FrameToWorld(SampleCosineHemisphere(u1, rng.UniformFloat()), n);
        // Off the emitter by p's own rounding (the triangle's vertices), not a scene length.
        const float pError = kPointErrorRel * std::max({MaxAbsComponent(t.p0), MaxAbsComponent(t.p1),
                                                        MaxAbsComponent(t.p2)});
        ph.ray = Ray{OffsetRayOrigin(p, pError, n, w), w, 0.f, INFINITY};
        // L cos / (pdf_area * cos/pi * side pdf) = L pi A (x2 two-sided)
        ph.alpha = l.L * (kPi * l.area * (l.twoSided ? 2.f : 1.f) / pmf);
    }
    ph.valid = !IsBlack(ph.alpha) && IsFinite(ph.alpha);
    return ph;
}

/// What translucent surfaces need during photon tracing (vpls.h): one radial sampler per medium
/// (empty where no object uses it), the exit convention, on/off.
struct TranslucentContext {
    bool enabled = false;
    int split = 1;  ///< exits stored per translucent hit
    ExitNormalization norm = ExitNormalization::Jensen;
    std::vector<std::optional<RadialSampler>> samplers;  ///< indexed like HostScene::Media()
    /// The media with the render's kernel geometry (VplOptions::kernelGeometry), indexed alike:
    /// the exits are weighted with the kernel the gathers use.
    std::vector<DiffusionProfile> kernels;
    bool specular = false;  ///< VplOptions::specularBranches
};

/// A sampled diffusion exit of a photon that arrived at a translucent surface.
struct TranslucentExit {
    Vec3f p;      ///< exit point on the same object
    Vec3f n;      ///< outward geometric normal at p (on the side the photon arrived from)
    float pError; ///< p's float error bound (SurfaceHit::pError)
    RGB weight;   ///< exiting flux per unit arriving flux, the exit energy fraction K included
};

/// Samples the exit of a photon arriving along `dIn` at `hit` on object `obj` (vpls.h): entry
/// Fresnel, radial distance, probe ray, uniform choice among the probe's hits on the object,
/// weight F_t Kernel(x_o - x_i, n_i, n_o) n_hits K / q (prof carries the render's kernel
/// geometry; the probe density q is the planar profile's, which the oriented kernel equals on a
/// plane). False if nothing leaves (total reflection, probe missed).
bool SampleTranslucentExit(const HostScene &scene, const RadialSampler &rs, const DiffusionProfile &prof,
                           float K, const SurfaceHit &hit, Vec3f dIn, int obj, Rng &rng,
                           TranslucentExit *ex) {
    const float side = Dot(hit.ng, dIn) < 0 ? 1.f : -1.f;  // +1: arrived from outside
    const float Ft = EntryTransmittance(prof.Eta(), Dot(hit.ns, dIn));
    if (!(Ft > 0)) return false;
    int valid[3], nValid = 0;
    for (int c = 0; c < 3; ++c)
        if (rs.Valid(c)) valid[nValid++] = c;
    const float rMax = rs.RMax();
    if (nValid == 0 || !(rMax > 0)) return false;
    // The probe frame: entry shading normal (arrival side) and two tangents.
    Vec3f axes[3];
    axes[0] = hit.ns * side;
    CoordinateFrame(axes[0], &axes[1], &axes[2]);
    constexpr float axisProb[3] = {0.5f, 0.25f, 0.25f};
    const float ua = rng.UniformFloat();
    const int a = ua < 0.5f ? 0 : ua < 0.75f ? 1 : 2;
    const int c = valid[std::min(int(rng.UniformFloat() * float(nValid)), nValid - 1)];
    const float r = rs.Sample(c, rng.UniformFloat());
    const float phi = 2 * kPi * rng.UniformFloat();
    if (!(r < rMax)) return false;
    const Vec3f vz = axes[a], vx = axes[(a + 1) % 3], vy = axes[(a + 2) % 3];
    const float half = std::sqrt(std::max(0.f, rMax * rMax - r * r));
    Ray probe{hit.p + (vx * std::cos(phi) + vy * std::sin(phi)) * r - vz * half, vz, 0.f, 2 * half};
    constexpr int kMaxHits = 16;
    SurfaceHit hits[kMaxHits];
    int n = 0;
    // Each crossing is stepped past by a length of the probe's own scale, not RayEpsilon(): that
    // grows with the scene (1e-4 of its radius) and can exceed the probe itself (a small object
    // in a large scene: 0.14 against a probe chord of 0.25 in test_vpls's small sphere), which
    // dropped the probe's later crossings of the object, undercounted n and darkened the exits
    // by ~11% there. The step also covers the float resolution at the probe's coordinates; a
    // triangle reported again just past the step (a line crosses a triangle once) is skipped.
    const Vec3f o = probe.o;
    const float coord = std::max(std::abs(o.x), std::max(std::abs(o.y), std::abs(o.z)));
    const float step = std::max(1e-5f * rMax, 1e-6f * coord);
    const SurfaceHit *last = nullptr;
    SurfaceHit other;  // the last crossing of another object
    for (int guard = 0; guard < 4 * kMaxHits && n < kMaxHits && probe.tMin < probe.tMax; ++guard) {
        SurfaceHit h;
        if (!scene.Geometry().Intersect(probe, &h)) break;
        probe.tMin = h.t + step;
        if (last && h.instance == last->instance && h.mesh == last->mesh && h.primitive == last->primitive)
            continue;
        if (scene.ObjectIndex(h) == obj) {
            hits[n] = h;
            last = &hits[n++];
        } else {
            other = h;
            last = &other;
        }
    }
    if (n == 0) return false;
    const SurfaceHit &h = hits[std::min(int(rng.UniformFloat() * float(n)), n - 1)];
    // q: expected probe hits per unit area at the exit, over every axis and channel.
    const Vec3f d = h.p - hit.p;
    const float dist2 = LengthSquared(d);
    float q = 0;
    for (int k = 0; k < 3; ++k) {
        float cosA = std::abs(Dot(h.ng, axes[k]));
        if (!(cosA > 0)) continue;
        float along = Dot(d, axes[k]);
        float rp = std::sqrt(std::max(0.f, dist2 - along * along));
        float pc = 0;
        for (int j = 0; j < nValid; ++j) pc += rs.Pdf(valid[j], rp);
        q += axisProb[k] * (pc / float(nValid)) * cosA / (2 * kPi * std::max(rp, 1e-7f * rMax));
    }
    if (!(q > 0)) return false;
    ex->p = h.p;
    ex->n = h.ng * side;
    ex->pError = h.pError;
    // The kernel's normals point out of the medium: the entry's shading normal on the arrival
    // side, the exit's shading normal turned to the side of its outward geometric normal.
    const Vec3f nExit = Dot(h.ns, ex->n) < 0 ? -h.ns : h.ns;
    ex->weight = prof.Kernel(d, axes[0], nExit) * (Ft * float(n) * K / q);
    return IsFinite(ex->weight) && !IsBlack(ex->weight);
}

/// What one photon path stored.
struct PathCounts {
    int budget = 0;  ///< towards "indirectvpls": diffuse VPLs + translucent hits that stored exits
    int exits = 0;   ///< translucent exit VPLs
    int hits = 0;    ///< translucent hits that stored exits
};

/// A specular branch of a photon path waiting to be traced (vpls.h, "caustics").
struct PendingBranch {
    Ray ray;
    RGB alpha;
    int depth;
};

Vec3f Reflect(Vec3f d, Vec3f n) { return d - n * (2 * Dot(d, n)); }

/// Specular events of one branch's refracted part inside an object (internal reflections).
constexpr int kMaxInternal = 8;
/// The reflected branch is spawned with probability min(1, kBranchBoost F), weight F / that:
/// more, dimmer branch VPLs than with probability F (one full-weight VPL near a surface was a
/// visible blotch on the benchmark scene "massive").
constexpr float kBranchBoost = 4;

/// The specular branches of a photon arriving along `d` at translucent `hit` (vpls.h): the
/// Fresnel reflection with probability F (weight alpha), the unscattered transmission with
/// probability 1 - F (weight alpha exp(-sigma_t T) / p by roulette on the transmittance, the
/// exit Fresnel and internal reflections by their probabilities). Every choice draws from
/// `brng`, the path's branch generator, never from the path's own.
void SpawnSpecularBranches(const HostScene &scene, const SurfaceHit &hit, Vec3f d, RGB alpha, int depth,
                           Rng &brng, std::vector<PendingBranch> *pending) {
    const Material &m = scene.MaterialOf(hit);
    const int obj = scene.ObjectIndex(hit);
    if (obj < 0) return;
    const DiffusionProfile &prof = scene.Media()[size_t(m.medium)];
    const float eta = prof.Eta();
    const Vec3f wo = -d;
    const Vec3f n = Dot(hit.ns, wo) > 0 ? hit.ns : -hit.ns;
    const Vec3f ngO = Dot(hit.ng, wo) > 0 ? hit.ng : -hit.ng;
    const float cosO = std::min(Dot(n, wo), 1.f);
    if (!(cosO > 0)) return;
    const float F = float(FrDielectric(double(cosO), double(eta)));
    const float qr = std::min(1.f, kBranchBoost * F);
    if (qr > 0 && brng.UniformFloat() < qr) {
        const Vec3f r = Normalize(Reflect(d, n));
        if (Dot(ngO, r) > 0)
            pending->push_back(
                {Ray{OffsetRayOrigin(hit.p, hit.pError, ngO, r), r, 0.f, INFINITY}, alpha * (F / qr), depth + 1});
    }
    const ScatteringCoefficients *sc = prof.Scattering();
    if (!sc || !(F < 1)) return;
    const float sin2 = (1 - cosO * cosO) / (eta * eta);
    if (!(sin2 < 1)) return;
    const float cosT = std::sqrt(1 - sin2);
    Vec3f dir = Normalize(-wo / eta + n * (cosO / eta - cosT));
    Ray ray{OffsetRayOrigin(hit.p, hit.pError, -ngO, dir), dir, 0.f, INFINITY};
    Vec3f entry = hit.p;
    RGB a = alpha * (1 - F);
    const RGB st = sc->SigmaT();
    for (int k = 0; k < kMaxInternal; ++k) {
        SurfaceHit h;
        if (!scene.Geometry().Intersect(ray, &h)) return;
        if (scene.ObjectIndex(h) != obj || scene.MaterialOf(h).kind != MaterialKind::Subsurface) return;
        const float T = Length(h.p - entry);
        RGB tr;
        for (int c = 0; c < 3; ++c) tr[c] = std::exp(-st[c] * T);
        const float q = std::min(1.f, std::max({tr.r, tr.g, tr.b}));
        if (!(q > 0) || !(brng.UniformFloat() < q)) return;
        a = a * tr / q;
        const Vec3f nOut = Dot(h.ns, ray.d) > 0 ? h.ns : -h.ns;
        const float cosIn = std::min(Dot(nOut, ray.d), 1.f);
        if (!(cosIn > 0)) return;
        const float Fr = float(FrDielectric(double(cosIn), 1.0 / double(eta)));
        if (brng.UniformFloat() < Fr) {  // internal reflection (1 under total internal reflection)
            dir = Normalize(Reflect(ray.d, nOut));
            const Vec3f ngIn = Dot(h.ng, dir) > 0 ? h.ng : -h.ng;
            ray = Ray{OffsetRayOrigin(h.p, h.pError, ngIn, dir), dir, 0.f, INFINITY};
            entry = h.p;
            continue;
        }
        const float sin2Out = eta * eta * (1 - cosIn * cosIn);
        if (!(sin2Out < 1)) return;
        const float cosOut = std::sqrt(1 - sin2Out);
        dir = Normalize(ray.d * eta + nOut * (cosOut - eta * cosIn));
        const Vec3f ng = Dot(h.ng, dir) > 0 ? h.ng : -h.ng;
        pending->push_back({Ray{OffsetRayOrigin(h.p, h.pError, ng, dir), dir, 0.f, INFINITY}, a, depth + 1});
        return;
    }
}

/// Traces a photon path (or one of its specular branches, `branch`) from `ray` with flux weight
/// alpha after `depth` bounces; appends unnormalised VPLs (intensity alpha * rho / pi, or the
/// translucent exits') to `out` and, per VPL, to `isExit` bit 0 if it is a translucent exit,
/// bit 1 if `branch`. With `pending` (tc.specular) the specular branches of its translucent hits are queued there.
void TraceFrom(const HostScene &scene, int maxDepth, const TranslucentContext &tc, Rng &rng, Rng *brng,
               Ray ray, RGB alpha, int depth, bool branch, std::vector<Vpl> *out,
               std::vector<uint8_t> *isExit, PathCounts *counts, std::vector<PendingBranch> *pending) {
    const uint8_t flag = branch ? 2 : 0;  // isExit: bit 0 translucent exit, bit 1 specular branch
    for (; depth < maxDepth; ++depth) {
        SurfaceHit hit;
        if (!scene.Geometry().Intersect(ray, &hit)) return;
        const Material &m = scene.MaterialOf(hit);
        if (m.kind == MaterialKind::Subsurface) {
            if (pending && brng && depth + 1 < maxDepth)
                SpawnSpecularBranches(scene, hit, ray.d, alpha, depth, *brng, pending);
            int obj = scene.ObjectIndex(hit);
            if (!tc.enabled || obj < 0) return;
            uint32_t medium = scene.Objects()[size_t(obj)].medium;
            if (medium >= tc.samplers.size() || !tc.samplers[medium]) return;
            const DiffusionProfile &prof = tc.kernels[medium];
            const float exitNorm = prof.ExitNormalizationConstant();
            const float K = tc.norm == ExitNormalization::Jensen ? exitNorm : 1.f;
            if (!(exitNorm > 0)) return;
            // "translucentsplit" exits, each storing 1/split of its estimate; the path goes on
            // from one of them, picked uniformly beforehand, with its whole estimate.
            const int pick = std::min(int(rng.UniformFloat() * float(tc.split)), tc.split - 1);
            TranslucentExit ex;
            bool picked = false;
            const size_t before = out->size();
            for (int j = 0; j < tc.split; ++j) {
                TranslucentExit e;
                if (!SampleTranslucentExit(scene, *tc.samplers[medium], prof, K, hit, ray.d, obj, rng, &e))
                    continue;
                out->push_back(Vpl{VplType::Oriented, e.p, e.n, alpha * e.weight / (kPi * float(tc.split))});
                if (j == pick) {
                    ex = e;
                    picked = true;
                }
            }
            isExit->resize(out->size(), uint8_t(1 | flag));
            if (!branch) {
                counts->exits += int(out->size() - before);
                if (out->size() > before) {
                    counts->budget++;
                    counts->hits++;
                }
            }
            if (!picked) return;
            // Continue from the exit: cosine sampling, exit Fresnel, Russian roulette.
            float q = std::min(1.f, Luminance(ex.weight));
            if (!(rng.UniformFloat() < q)) return;
            Vec3f wl = SampleCosineHemisphere(rng.UniformFloat(), rng.UniformFloat());
            float FtO = EntryTransmittance(prof.Eta(), wl.z);
            alpha = alpha * ex.weight * (FtO / (exitNorm * q));
            if (IsBlack(alpha)) return;
            // Continued rays leave their point by its own error bound (OffsetRayOrigin), not by
            // RayEpsilon(): that grows with the scene and, in a large one, jumped over geometry
            // near a small object (a sliver 0.05 above a 0.2 sphere got 4% of its light).
            const Vec3f wo = FrameToWorld(wl, ex.n);
            ray = Ray{OffsetRayOrigin(ex.p, ex.pError, ex.n, wo), wo, 0.f, INFINITY};
            continue;
        }
        if (m.kind != MaterialKind::Diffuse) return;
        RGB rho = scene.Reflectance(hit);  // textures evaluated at the hit
        if (IsBlack(rho)) return;
        Vec3f n = Dot(hit.ns, ray.d) > 0 ? -hit.ns : hit.ns;  // side the photon arrives from
        Vpl v;
        v.type = VplType::Oriented;
        v.p = hit.p;
        v.n = n;
        v.intensity = alpha * rho / kPi;
        out->push_back(v);
        isExit->push_back(flag);
        if (!branch) counts->budget++;
        // Continue: cosine sampling about n, throughput rho, Russian roulette.
        float q = std::min(1.f, Luminance(rho));
        if (rng.UniformFloat() >= q) return;
        alpha = alpha * rho / q;
        Vec3f w = FrameToWorld(SampleCosineHemisphere(rng.UniformFloat(), rng.UniformFloat()), n);
        Vec3f ng = Dot(hit.ng, w) > 0 ? hit.ng : -hit.ng;
        if (Dot(ng, w) <= 0) return;
        ray = Ray{OffsetRayOrigin(hit.p, hit.pError, ng, w), w, 0.f, INFINITY};
    }
}

/// Traces photon path `index`: the path itself with its generator `rng`, then (tc.specular) its
/// specular branches, depth first, from the path's branch generator; the branches' VPLs follow
/// the path's own, which are those of the path without branches, draw for draw.
PathCounts TracePhotonPath(const HostScene &scene, const std::vector<float> &lum, int maxDepth,
                           const TranslucentContext &tc, uint64_t seed, uint64_t index, Rng &rng,
                           std::vector<Vpl> *out, std::vector<uint8_t> *isExit) {
    PathCounts counts;
    Photon ph = EmitPhoton(scene.Lights(), lum, scene.SceneCenter(), scene.SceneRadius(), rng);
    if (!ph.valid) return counts;
    if (!tc.specular) {
        TraceFrom(scene, maxDepth, tc, rng, nullptr, ph.ray, ph.alpha, 0, false, out, isExit, &counts, nullptr);
        return counts;
    }
    Rng brng = HostRng(seed, RngStream::PhotonBranch, index);
    std::vector<PendingBranch> pending;
    TraceFrom(scene, maxDepth, tc, rng, &brng, ph.ray, ph.alpha, 0, false, out, isExit, &counts, &pending);
    for (int guard = 0; !pending.empty() && guard < 64; ++guard) {
        PendingBranch b = pending.back();
        pending.pop_back();
        TraceFrom(scene, maxDepth, tc, brng, &brng, b.ray, b.alpha, b.depth, true, out, isExit, &counts, &pending);
    }
    return counts;
}

TranslucentContext MakeTranslucentContext(const HostScene &scene, const VplOptions &o) {
    TranslucentContext tc;
    tc.enabled = o.translucentLight;
    tc.split = o.translucentSplit;
    tc.norm = o.exitNormalization;
    tc.specular = o.specularBranches && !scene.Objects().empty();
    if (!tc.enabled) return tc;
    tc.samplers.resize(scene.Media().size());
    for (const DiffusionProfile &m : scene.Media()) tc.kernels.push_back(m.WithGeometry(o.kernelGeometry));
    for (const TranslucentObject &obj : scene.Objects())
        if (obj.medium < tc.samplers.size() && !tc.samplers[obj.medium])
            tc.samplers[obj.medium].emplace(scene.Media()[obj.medium]);
    return tc;
}

void IndirectVpls(const HostScene &scene, const VplOptions &o, VplSet *set) {
    const LightSet &L = scene.Lights();
    float r = scene.SceneRadius();
    std::vector<float> lum;
    for (const auto &l : L.points) lum.push_back(Luminance(l.Power()));
    for (const auto &l : L.spots) lum.push_back(Luminance(l.Power()));
    for (const auto &l : L.distant) lum.push_back(Luminance(l.Power(r)));
    for (const auto &l : L.infinite) lum.push_back(Luminance(l.Power(r)));
    for (const auto &l : L.areas) lum.push_back(Luminance(l.Power()));
    double total = 0;
    for (float x : lum) total += x;
    if (!(total > 0)) return;
    const int64_t batch = 1024;
    const int64_t maxPaths = 64 * int64_t(o.indirectVpls) + 100000;
    const TranslucentContext tc = MakeTranslucentContext(scene, o);
    const bool anyTranslucent = tc.enabled && !scene.Objects().empty();
    const int64_t minHits = anyTranslucent ? int64_t(o.translucentHits) : 0;
    // Phase 1 (until "indirectvpls" is met): every VPL of the first N1 paths. Phase 2 (until
    // "translucenthits" translucent hits, at most maxPaths paths in all): only the exits of
    // further paths. Diffuse VPLs are normalised by N1, exits by all N paths traced: each class
    // is the mean of i.i.d. per-path contributions.
    std::vector<Vpl> diffuse, exitVpls;
    int64_t paths = 0, diffusePaths = 0, exits = 0, hits = 0, budget = 0, branchVpls = 0;
    while ((budget < o.indirectVpls || hits < minHits) && paths < maxPaths) {
        std::vector<std::vector<Vpl>> per(static_cast<size_t>(batch));
        std::vector<std::vector<uint8_t>> perExit(static_cast<size_t>(batch));
        std::vector<PathCounts> perCounts(static_cast<size_t>(batch));
        tbb::parallel_for(int64_t(0), batch, [&](int64_t k) {
            Rng rng = HostRng(o.seed, RngStream::Photon, uint64_t(paths + k));
            perCounts[size_t(k)] = TracePhotonPath(scene, lum, o.maxDepth, tc, o.seed, uint64_t(paths + k), rng,
                                                   &per[size_t(k)], &perExit[size_t(k)]);
        });
        for (int64_t k = 0; k < batch && (budget < o.indirectVpls || hits < minHits); ++k) {
            const bool phase1 = budget < o.indirectVpls;
            const std::vector<Vpl> &pv = per[size_t(k)];
            for (size_t j = 0; j < pv.size(); ++j) {
                const uint8_t f = perExit[size_t(k)][j];
                if (f & 1) exitVpls.push_back(pv[j]);
                else if (phase1) diffuse.push_back(pv[j]);
                else continue;
                if (f & 2) ++branchVpls;
            }
            exits += perCounts[size_t(k)].exits;
            hits += perCounts[size_t(k)].hits;
            if (phase1) {
                budget += perCounts[size_t(k)].budget;
                ++diffusePaths;
            }
            ++paths;
        }
    }
    for (Vpl &v : diffuse) v.intensity = v.intensity / float(diffusePaths);
    for (Vpl &v : exitVpls) v.intensity = v.intensity / float(paths);
    set->counts.indirect = int64_t(diffuse.size() + exitVpls.size());
    set->counts.photonPaths = paths;
    set->counts.diffusePhotonPaths = diffusePaths;
    set->counts.translucent = exits;
    set->counts.specularBranch = branchVpls;
    set->counts.translucentHits = hits;
    set->vpls.insert(set->vpls.end(), diffuse.begin(), diffuse.end());
    set->vpls.insert(set->vpls.end(), exitVpls.begin(), exitVpls.end());
}

void AreaVpls(const HostScene &scene, const VplOptions &o, VplSet *set) {
    const auto &areas = scene.Lights().areas;
    std::vector<float> w;
    for (const auto &a : areas) w.push_back(Luminance(a.Power()));
    std::vector<int> n = Apportion(o.areaVpls, w);
    for (size_t li = 0; li < areas.size(); ++li) {
        const DiffuseAreaLight &l = areas[li];
        int samples = l.twoSided ? std::max(n[li] / 2, n[li] > 0 ? 1 : 0) : n[li];
        if (samples <= 0) continue;
        Rng rng = HostRng(o.seed, RngStream::AreaVpl, li);
        float r0 = rng.UniformFloat(), r1 = rng.UniformFloat();
        RGB I = l.L * (l.area / float(samples));
        for (int i = 0; i < samples; ++i) {
            std::array<float, 2> u = RotatedHammersley(uint32_t(i), uint32_t(samples), r0, r1);
            // Pick the triangle with u[0] and reuse its remapped position inside the interval.
            int t = l.SampleTriangle(u[0]);
            float lo = l.triangleCdf[size_t(t)], hi = l.triangleCdf[size_t(t) + 1];
            float ur = hi > lo ? std::clamp((u[0] - lo) / (hi - lo), 0.f, kOneMinusEpsilon) : 0.5f;
            const EmitterTriangle &tri = l.triangles[size_t(t)];
            std::array<float, 3> b = SampleUniformTriangle(ur, u[1]);
            Vec3f p = tri.p0 * b[0] + tri.p1 * b[1] + tri.p2 * b[2];
            set->vpls.push_back(Vpl{VplType::Oriented, p, tri.n, I});
            if (l.twoSided) set->vpls.push_back(Vpl{VplType::Oriented, p, -tri.n, I});
            set->counts.area += l.twoSided ? 2 : 1;
        }
    }
}

void EnvironmentVpls(const HostScene &scene, const VplOptions &o, VplSet *set) {
    const auto &env = scene.Lights().infinite;
    int n = o.envVpls;
    if (n <= 0) return;
    for (size_t li = 0; li < env.size(); ++li) {
        Rng rng = HostRng(o.seed, RngStream::EnvVpl, li);
        float r0 = rng.UniformFloat(), r1 = rng.UniformFloat();
        for (int i = 0; i < n; ++i) {
            std::array<float, 2> u = RotatedHammersley(uint32_t(i), uint32_t(n), r0, r1);
            Vec3f w;
            RGB E;
            if (o.envImportance && !env[li].IsConstant()) {
                float pdf = 0;
                w = env[li].Sample(u[0], u[1], &pdf);
                if (!(pdf > 0)) continue;
                E = env[li].Le(w) / (pdf * float(n));
            } else {
                w = SampleUniformSphere(u[0], u[1]);
                E = env[li].Le(w) * (4 * kPi / float(n));
            }
            if (IsBlack(E)) continue;
            set->vpls.push_back(Vpl{VplType::Directional, w, Vec3f(), E});
            set->counts.environment++;
        }
    }
}

}  // namespace

bool VplOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (envVpls < 0 || areaVpls < 0 || indirectVpls < 0) return fail("VPL counts must be >= 0");
    if (envVpls > 10'000'000 || areaVpls > 10'000'000 || indirectVpls > 10'000'000)
        return fail("VPL counts above 1e7 are refused");
    if (maxDepth < 1 || maxDepth > 100) return fail("vpldepth must be in [1, 100]");
    if (!std::isfinite(vplClamp) || vplClamp < 0 || vplClamp > 1) return fail("vplclamp must be in [0, 1]");
    if (translucentSplit < 1 || translucentSplit > 64) return fail("translucentsplit must be in [1, 64]");
    if (translucentHits < 0 || translucentHits > 1'000'000) return fail("translucenthits must be in [0, 1e6]");
    return true;
}

VplOptions VplOptionsFromParameters(const ParameterDictionary &pd) {
    VplOptions o;
    o.envVpls = pd.GetIntInRange("envvpls", o.envVpls, 0, 10'000'000);
    o.areaVpls = pd.GetIntInRange("areavpls", o.areaVpls, 0, 10'000'000);
    o.indirectVpls = pd.GetIntInRange("indirectvpls", o.indirectVpls, 0, 10'000'000);
    o.maxDepth = pd.GetIntInRange("vpldepth", o.maxDepth, 1, 100);
    o.vplClamp = pd.GetFloatInRange("vplclamp", o.vplClamp, 0.f, 1.f);
    o.translucentLight = pd.GetOneBool("translucentlight", o.translucentLight);
    o.translucentSplit = pd.GetIntInRange("translucentsplit", o.translucentSplit, 1, 64);
    o.translucentHits = pd.GetIntInRange("translucenthits", o.translucentHits, 0, 1'000'000);
    o.specularBranches = pd.GetOneBool("specularvpls", true);  // the integrator ANDs "caustics"
    std::string s = pd.GetOneString("envsampling", "uniform");
    if (s == "importance") o.envImportance = true;
    else if (s != "uniform")
        throw SceneError(pd.Loc("envsampling"), "\"envsampling\" must be \"uniform\" or \"importance\"");
    return o;
}

VplSet GenerateVpls(const HostScene &scene, const VplOptions &o) {
    std::string why;
    if (!o.IsValid(&why)) throw std::invalid_argument("VplOptions: " + why);
    VplSet set;
    set.clampDistance = o.vplClamp * scene.SceneRadius();
    const LightSet &L = scene.Lights();
    EnvironmentVpls(scene, o, &set);
    for (const DistantLight &l : L.distant) {
        set.vpls.push_back(Vpl{VplType::Directional, l.w, Vec3f(), l.E});
        set.counts.distant++;
    }
    for (const PointLight &l : L.points) {
        set.vpls.push_back(Vpl{VplType::Omni, l.p, Vec3f(), l.I});
        set.counts.point++;
    }
    for (const SpotLight &l : L.spots) {
        Vpl v{VplType::Spot, l.p, l.axis, l.I};
        v.cosFalloffStart = l.cosFalloffStart;
        v.cosFalloffEnd = l.cosFalloffEnd;
        set.vpls.push_back(v);
        set.counts.spot++;
    }
    AreaVpls(scene, o, &set);
    if (o.indirectVpls > 0) IndirectVpls(scene, o, &set);
    return set;
}

RadialSampler::RadialSampler(const DiffusionProfile &profile, float relEps) {
    float rMax = profile.MaxRadius(relEps);
    if (!(rMax > 0) || !std::isfinite(rMax)) return;
    rMax_ = rMax;
    auto node = [&](int k) { return double(rMax) * (double(k) / kBins) * (double(k) / kBins); };
    auto f = [&](double r) {
        std::array<double, 3> rd = profile.RdDouble(r);
        for (double &x : rd) x *= 2 * std::numbers::pi * r;
        return rd;
    };
    std::array<std::vector<double>, 3> mass;
    for (auto &m : mass) m.resize(kBins);
    std::array<double, 3> fa = f(0);
    for (int k = 0; k < kBins; ++k) {
        double a = node(k), b = node(k + 1);
        std::array<double, 3> fm = f(0.5 * (a + b)), fb = f(b);
        for (int c = 0; c < 3; ++c) mass[c][size_t(k)] = (b - a) / 6 * (fa[c] + 4 * fm[c] + fb[c]);
        fa = fb;
    }
    for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (double m : mass[c]) sum += m;
        if (!(sum > 0) || !std::isfinite(sum)) continue;
        total_[c] = sum;
        cdf_[c].resize(kBins + 1);
        double acc = 0;
        cdf_[c][0] = 0;
        for (int k = 0; k < kBins; ++k) {
            acc += mass[c][size_t(k)];
            cdf_[c][size_t(k) + 1] = acc / sum;
        }
        cdf_[c][kBins] = 1;
    }
}

float RadialSampler::Sample(int c, float u) const {
    const std::vector<double> &cdf = cdf_[size_t(c)];
    double uu = std::clamp(double(u), 0.0, 1.0);
    size_t k = size_t(std::upper_bound(cdf.begin(), cdf.end(), uu) - cdf.begin());
    k = std::clamp<size_t>(k, 1, kBins) - 1;  // cdf[k] <= u < cdf[k + 1]
    double a = double(rMax_) * double(k) * double(k) / (double(kBins) * kBins);
    double b = double(rMax_) * double(k + 1) * double(k + 1) / (double(kBins) * kBins);
    double w = cdf[k + 1] - cdf[k];
    double t = w > 0 ? std::clamp((uu - cdf[k]) / w, 0.0, 1.0) : 0.5;
    return std::min(float(a + t * (b - a)), std::nextafter(rMax_, 0.f));
}

float RadialSampler::Pdf(int c, float r) const {
    if (c < 0 || c > 2 || !Valid(c) || !(r >= 0) || !(r < rMax_)) return 0;
    const std::vector<double> &cdf = cdf_[size_t(c)];
    auto node = [&](int k) { return double(rMax_) * double(k) * double(k) / (double(kBins) * kBins); };
    int k = std::clamp(int(kBins * std::sqrt(double(r) / double(rMax_))), 0, kBins - 1);
    while (k > 0 && double(r) < node(k)) --k;
    while (k < kBins - 1 && double(r) >= node(k + 1)) ++k;
    return float((cdf[size_t(k) + 1] - cdf[size_t(k)]) / (node(k + 1) - node(k)));
}

RGB VplPower(const Vpl &v) {
    switch (v.type) {
    case VplType::Omni: return v.intensity * (4 * kPi);
    case VplType::Oriented: return v.intensity * kPi;
    case VplType::Spot:
        return v.intensity * (2 * kPi * ((1 - v.cosFalloffStart) + (v.cosFalloffStart - v.cosFalloffEnd) / 2));
    case VplType::Directional: return v.intensity;
    }
    return RGB();
}

}  // namespace dms::pbrt

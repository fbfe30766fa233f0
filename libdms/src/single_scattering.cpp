// The single-scattering stage (dms/single_scattering.h).
#include <dms/single_scattering.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <dms/light_samples.h>
#include <dms/profile.h>

#include "light_clustering_internal.h"
#include "render_common_internal.h"
#include "single_scattering_internal.h"

namespace dms {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
/// Floor of each cosine in the light-selection weights (see the header).
constexpr float kCosineFloor = 0.05f;
/// Camera samples per parallel work item, and per progress report.
constexpr size_t kBlock = 64;
constexpr size_t kChunk = 8192;
/// Stream tag of the single-scattering random numbers.
constexpr uint64_t kStream = 0x53494e474c45ull;

/// Cosine of the refracted direction for light arriving at cosine cosI (> 0) from outside a
/// medium of relative index eta; 0 under total internal reflection (eta < 1).
float CosRefracted(float cosI, float eta) {
    float s2 = (1 - cosI * cosI) / (eta * eta);
    return s2 < 1 ? std::sqrt(1 - s2) : 0.f;
}

/// Refracted propagation direction inside for light propagating along `i` (Dot(i, n) = -cosI < 0)
/// through a boundary with outward normal n.
Vec3f RefractInto(Vec3f i, Vec3f n, float cosI, float cosT, float eta) {
    return i / eta + n * (cosI / eta - cosT);
}

/// The part of a light-selection weight that depends on the light alone (0 for lights that
/// cannot contribute or are not finite).
float LightPower(const Vpl &l) {
    if (!(IsFinite(l.intensity) && IsFinite(l.p) && IsFinite(l.n))) return 0;
    float s = std::max(l.intensity.r, 0.f) + std::max(l.intensity.g, 0.f) + std::max(l.intensity.b, 0.f);
    return std::isfinite(s) ? s : 0.f;
}

/// Light-selection weight of light l for a camera sample at (p, n) (see the header).
float SelectionWeight(const Vpl &l, float power, Vec3f p, Vec3f n, float minDistance2) {
    if (!(power > 0)) return 0;
    if (l.type == VplType::Directional) return power * (std::max(Dot(n, l.p), 0.f) + kCosineFloor);
    Vec3f v = l.p - p;
    float d2 = LengthSquared(v);
    if (!(d2 > 0) || !std::isfinite(d2)) return 0;
    Vec3f w = v / std::sqrt(d2);
    float cosL = l.type == VplType::Oriented ? -Dot(l.n, w)
                 : l.type == VplType::Spot   ? SpotFalloff(l, -Dot(l.n, w))
                                             : 1.f;
    float wgt = power * (std::max(Dot(n, w), 0.f) + kCosineFloor) * (std::max(cosL, 0.f) + kCosineFloor) /
                std::max(d2, minDistance2);
    return std::isfinite(wgt) ? wgt : 0.f;
}

/// What the stage needs of one camera sample.
struct EyeRay {
    bool active = false;
    Vec3f dIn;        ///< refracted eye ray (propagating into the medium)
    float cosIn = 0;  ///< cosine of dIn with the inward normal
    float exitFactor = 0;  ///< F_t(eta, w_o) / eta^2
    float eta = 1;
    const ScatteringCoefficients *sc = nullptr;
    float T = kInf;   ///< distance to the first surface along dIn
};

/// One light connection of a camera sample.
struct Connection {
    uint32_t sample = 0;  ///< index within the block
    uint32_t light = 0;
    float t = 0;          ///< depth along the eye ray
    float weight = 0;     ///< 1 / (K P(light) pdf(t))
    float distance = kInf;  ///< from x_t to the light (directional: +inf)
};

struct Context {
    const SceneInput &scene;
    const CommonOptions &common;
    std::vector<float> power;  ///< LightPower per light
    float clamp2 = 0;
    float minDistance2 = 0;  ///< squared distance floor of the selection weights
    int K = 1;
};

struct BlockCounts {
    int64_t queries = 0, skipped = 0, nonfinite = 0;
};

EyeRay SetUpEyeRay(const Context &ctx, const CameraSample &c) {
    EyeRay e;
    const DiffusionProfile &prof = ctx.scene.media[ctx.scene.objects[c.object].medium];
    e.sc = prof.Scattering();
    e.eta = prof.Eta();
    float cosO = Dot(c.n, c.wo);
    if (!e.sc || !(cosO > 0) || !IsFinite(c.p) || !IsFinite(c.n) || !IsFinite(c.wo)) return e;
    float cosT = CosRefracted(std::min(cosO, 1.f), e.eta);
    if (!(cosT > 0)) return e;
    Vec3f d = RefractInto(-c.wo, c.n, cosO, cosT, e.eta);
    float len = Length(d);
    if (!(len > 0) || !std::isfinite(len)) return e;
    e.dIn = d / len;
    e.cosIn = cosT;
    e.exitFactor = EntryTransmittance(e.eta, cosO) / (e.eta * e.eta);
    e.active = e.exitFactor > 0;
    return e;
}

/// Chooses the K lights and depths of one camera sample; appends their connections and rays.
void Connect(const Context &ctx, const CameraSample &c, const EyeRay &e, uint32_t local,
             uint64_t sampleIndex, std::vector<double> &cdf, std::vector<Connection> *conns,
             std::vector<ExitRay> *rays) {
    const std::span<const Vpl> lights = ctx.scene.lights;
    const size_t N = lights.size();
    cdf.resize(N + 1);
    cdf[0] = 0;
    for (size_t j = 0; j < N; ++j)
        cdf[j + 1] = cdf[j] + SelectionWeight(lights[j], ctx.power[j], c.p, c.n, ctx.minDistance2);
    const double W = cdf[N];
    if (!(W > 0) || !std::isfinite(W)) return;
    lightclustering::Rng rng(ctx.common.seed, sampleIndex, kStream);
    const double shift = rng.Uniform();
    const RGB sigma_t = e.sc->SigmaT();
    size_t j = 0;
    for (int k = 0; k < ctx.K; ++k) {
        // Systematic sampling of the light distribution.
        double u = (k + shift) / ctx.K * W;
        while (j + 1 < N && cdf[j + 1] <= u) ++j;
        while (j < N && !(cdf[j + 1] > cdf[j])) ++j;  // skip zero-weight lights
        if (j >= N) break;
        const Vpl &l = lights[j];
        const double P = (cdf[j + 1] - cdf[j]) / W;
        // Depth: the flat-boundary attenuation of this light, one channel picked uniformly.
        Vec3f wl = l.type == VplType::Directional ? l.p : Normalize(l.p - c.p);
        float cosI = Dot(c.n, wl), G = 0;
        if (cosI > 0) {
            float cosT = CosRefracted(std::min(cosI, 1.f), e.eta);
            if (cosT > 0) G = e.cosIn / cosT;
        }
        float sc[3];
        for (int ch = 0; ch < 3; ++ch) sc[ch] = sigma_t[ch] * (1 + G);
        int chosen = int(rng.UniformInt(3));
        float ut = float(rng.Uniform());
        float trunc = std::isfinite(e.T) ? float(-std::expm1(-double(sc[chosen]) * e.T)) : 1.f;
        float t = float(-std::log1p(-double(ut) * trunc) / sc[chosen]);
        if (!(t >= 0) || !std::isfinite(t)) continue;
        if (std::isfinite(e.T)) t = std::min(t, e.T);
        double pdf = 0;
        for (int ch = 0; ch < 3; ++ch) {
            double tr = std::isfinite(e.T) ? -std::expm1(-double(sc[ch]) * e.T) : 1.0;
            if (tr > 0) pdf += double(sc[ch]) * std::exp(-double(sc[ch]) * t) / tr;
        }
        pdf /= 3;
        if (!(pdf > 0)) continue;
        Connection cn;
        cn.sample = local;
        cn.light = uint32_t(j);
        cn.t = t;
        cn.weight = float(1 / (double(ctx.K) * P * pdf));
        Vec3f x = c.p + e.dIn * t;
        Vec3f w;
        if (l.type == VplType::Directional) {
            w = l.p;
        } else {
            Vec3f v = l.p - x;
            float d = Length(v);
            if (!(d > 0) || !std::isfinite(d)) continue;
            w = v / d;
            cn.distance = d;
        }
        if (!std::isfinite(cn.weight)) continue;
        conns->push_back(cn);
        rays->push_back(ExitRay{x, w, 0.f, cn.distance, c.object});
    }
}

/// The contribution of one connection whose exit query returned `h`.
RGB Evaluate(const Context &ctx, const CameraSample &c, const EyeRay &e, const Connection &cn,
             const ExitRay &ray, const ExitHit &h) {
    if (!h.exited || h.occluded || !(h.t >= 0) || !std::isfinite(h.t)) return RGB();
    if (!(h.t < cn.distance)) return RGB();  // the light is inside the medium
    const Vpl &l = ctx.scene.lights[cn.light];
    Vec3f xb = ray.o + ray.d * h.t;
    ShadowRay unused;
    RGB E = VplIrradiance(l, xb, h.n, ctx.clamp2, ctx.scene.rayEpsilon, &unused);
    if (IsBlack(E)) return RGB();
    float cosB = std::min(Dot(h.n, ray.d), 1.f);
    if (!(cosB > 0)) return RGB();
    float cosT = CosRefracted(cosB, e.eta);
    if (!(cosT > 0)) return RGB();
    float Ft = EntryTransmittance(e.eta, cosB);
    float sPrime = h.t * cosB / cosT;
    Vec3f wIn = RefractInto(-ray.d, h.n, cosB, cosT, e.eta);
    float len = Length(wIn);
    if (!(len > 0)) return RGB();
    float ph = HenyeyGreenstein(Dot(wIn / len, -e.dIn), e.sc->g);
    const RGB sigma_t = e.sc->SigmaT();
    RGB f;
    for (int ch = 0; ch < 3; ++ch)
        f[ch] = e.sc->sigma_s[ch] * ph * Ft * E[ch] / cosT * std::exp(-sigma_t[ch] * (cn.t + sPrime));
    (void)c;
    return f * cn.weight;
}

/// One block of camera samples [begin, end): writes their radiance.
void RenderBlock(const Context &ctx, size_t begin, size_t end, std::span<RGB> out, BlockCounts *cnt) {
    const auto cams = ctx.scene.cameraSamples;
    const Visibility &vis = *ctx.scene.visibility;
    const size_t n = end - begin;
    std::vector<EyeRay> eye(n);
    std::vector<ExitRay> rays;
    std::vector<uint32_t> eyeOf;
    for (size_t i = 0; i < n; ++i) {
        eye[i] = SetUpEyeRay(ctx, cams[begin + i]);
        if (!eye[i].active) {
            ++cnt->skipped;
            continue;
        }
        rays.push_back(ExitRay{cams[begin + i].p, eye[i].dIn, ctx.scene.rayEpsilon, 0.f, cams[begin + i].object});
        eyeOf.push_back(uint32_t(i));
    }
    std::vector<ExitHit> hits(rays.size());
    if (!rays.empty()) vis.Exit(rays, hits);
    cnt->queries += int64_t(rays.size());
    for (size_t r = 0; r < rays.size(); ++r) eye[eyeOf[r]].T = hits[r].t > 0 ? hits[r].t : 0.f;

    std::vector<double> cdf;
    std::vector<Connection> conns;
    rays.clear();
    for (size_t i = 0; i < n; ++i)
        if (eye[i].active && eye[i].T > 0)
            Connect(ctx, cams[begin + i], eye[i], uint32_t(i), uint64_t(begin + i), cdf, &conns, &rays);
    hits.assign(rays.size(), ExitHit{});
    if (!rays.empty()) vis.Exit(rays, hits);
    cnt->queries += int64_t(rays.size());

    std::vector<RGB> sum(n);
    for (size_t q = 0; q < conns.size(); ++q) {
        const Connection &cn = conns[q];
        sum[cn.sample] += Evaluate(ctx, cams[begin + cn.sample], eye[cn.sample], cn, rays[q], hits[q]);
    }
    for (size_t i = 0; i < n; ++i) {
        RGB L = eye[i].active ? sum[i] * eye[i].exitFactor : RGB();
        if (!IsFinite(L)) {
            L = RGB();
            ++cnt->nonfinite;
        }
        out[begin + i] = L;
    }
}

/// The stage in the caller's task arena.
Result SingleScatteringInArena(const SceneInput &scene, const CommonOptions &common) {
    {
        detail::StageTimer timer;
        Result res;
        const size_t n = scene.cameraSamples.size();
        res.radiance.assign(n, RGB());
        res.stats.counts.cameraSamples = int64_t(n);
        if (!scene.visibility->SupportsExitQueries()) {
            res.stats.counts.singleScatteringSkipped = int64_t(n);
            res.stats.seconds.singleScattering = timer.Seconds();
            return res;
        }
        Context ctx{scene, common, {}, common.vplClampDistance * common.vplClampDistance, 0,
                    common.singleScatteringSamples};
        ctx.power.reserve(scene.lights.size());
        for (const Vpl &l : scene.lights) ctx.power.push_back(LightPower(l));
        // Selection weights keep 1/d^2 below (1e-3 scene radius)^-2 even without a clamp.
        float r = 1e-3f * std::max(scene.sceneRadius, 1e-20f);
        ctx.minDistance2 = std::max(ctx.clamp2, r * r);
        std::atomic<int64_t> queries{0}, skipped{0}, nonfinite{0};
        for (size_t c0 = 0; c0 < n; c0 += kChunk) {
            const size_t c1 = std::min(n, c0 + kChunk);
            const size_t blocks = (c1 - c0 + kBlock - 1) / kBlock;
            tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t> &br) {
                for (size_t b = br.begin(); b < br.end(); ++b) {
                    BlockCounts cnt;
                    size_t begin = c0 + b * kBlock;
                    RenderBlock(ctx, begin, std::min(c1, begin + kBlock), res.radiance, &cnt);
                    queries += cnt.queries;
                    skipped += cnt.skipped;
                    nonfinite += cnt.nonfinite;
                }
            });
            if (common.progress) common.progress("single scattering", int64_t(c1), int64_t(n));
        }
        res.stats.counts.singleScatteringQueries = queries.load();
        res.stats.counts.singleScatteringSkipped = skipped.load();
        res.stats.counts.nonfinite = nonfinite.load();
        res.stats.seconds.singleScattering = timer.Seconds();
        return res;
    }
}

}  // namespace

Result RenderSingleScattering(const SceneInput &scene, const CommonOptions &common) {
    detail::ValidateSceneForGather(scene, common, "RenderSingleScattering");
    return detail::RunInArena(common, [&] { return SingleScatteringInArena(scene, common); });
}

namespace detail {

void AddSingleScattering(const SceneInput &scene, const CommonOptions &common, Result *result) {
    if (!common.singleScattering) return;
    Result ss = SingleScatteringInArena(scene, common);
    if (result->radiance.size() != ss.radiance.size())
        throw std::logic_error("AddSingleScattering: radiance sizes differ");
    for (size_t i = 0; i < ss.radiance.size(); ++i) result->radiance[i] += ss.radiance[i];
    Stats &st = result->stats;
    st.seconds.singleScattering += ss.stats.seconds.singleScattering;
    st.counts.singleScatteringQueries += ss.stats.counts.singleScatteringQueries;
    st.counts.singleScatteringSkipped += ss.stats.counts.singleScatteringSkipped;
    st.counts.nonfinite += ss.stats.counts.nonfinite;
}

}  // namespace detail
}  // namespace dms

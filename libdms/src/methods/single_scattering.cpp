// The single-scattering stage (dms/methods/single_scattering.h).
#include <dms/methods/single_scattering.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <dms/light_samples.h>
#include <dms/diffusion/profile.h>

#include "lights/light_clustering_internal.h"
#include "methods/render_common_internal.h"
#include "methods/single_scattering_internal.h"

namespace dms {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
/// Floors of the light-selection weights, relative to their value at normal incidence (see the
/// header and SelectionWeight).
constexpr float kBehindFloor = 0.05f, kFrontFloor = 0.01f;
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

/// Fresnel transmittance times the beam compression of light arriving at cosI > 0 from outside,
/// with the flat-boundary depth attenuation of the eye ray folded in: the single-scatter
/// contribution of a collimated light on a flat surface, up to the phase function and sigma_s.
/// Float, no special cases beyond total internal reflection (a selection weight only).
float FlatResponse(float cosI, float eta, float cosEyeIn) {
    if (!(cosI > 0)) return 0;
    cosI = std::min(cosI, 1.f);
    float cosT = CosRefracted(cosI, eta);
    if (!(cosT > 0)) return 0;
    // Unpolarised Fresnel reflectance, n_outside = 1, n_inside = eta.
    float rs = (cosI - eta * cosT) / (cosI + eta * cosT);
    float rp = (eta * cosI - cosT) / (eta * cosI + cosT);
    float Ft = 1 - 0.5f * (rs * rs + rp * rp);
    return Ft * cosI / (cosT + cosEyeIn);  // = Ft cosI/cosT * 1/(1 + cosEyeIn/cosT)
}

/// Light-selection weight of light l for a camera sample at (p, n) with refracted eye cosine
/// cosEyeIn (see the header): power x FlatResponse (floored) x the light's emission cosine
/// (floored) / squared distance.
/// *front: the light lies in front of the tangent plane at p (its unfloored response is > 0).
float SelectionWeight(const Vpl &l, float power, Vec3f p, Vec3f n, float eta, float cosEyeIn,
                      float minDistance2, bool *front) {
    *front = false;
    if (!(power > 0)) return 0;
    // The floors are relative to the response at normal incidence, ~1/(1 + cosEyeIn): light
    // from behind the tangent plane gets kBehindFloor of it, light in front kFrontFloor on top of
    // its response (which is exact for a flat boundary, where the floor only adds variance).
    const float floorBehind = kBehindFloor / (1 + cosEyeIn), floorFront = kFrontFloor / (1 + cosEyeIn);
    auto floored = [&](float r) { return r > 0 ? r + floorFront : floorBehind; };
    if (l.type == VplType::Directional) {
        float r = FlatResponse(Dot(n, l.p), eta, cosEyeIn);
        *front = r > 0;
        return power * floored(r);
    }
    Vec3f v = l.p - p;
    float d2 = LengthSquared(v);
    if (!(d2 > 0) || !std::isfinite(d2)) return 0;
    Vec3f w = v / std::sqrt(d2);
    float cosL = l.type == VplType::Oriented ? -Dot(l.n, w)
                 : l.type == VplType::Spot   ? SpotFalloff(l, -Dot(l.n, w))
                                             : 1.f;
    float r = FlatResponse(Dot(n, w), eta, cosEyeIn);
    *front = r > 0 && cosL > 0;
    float wgt = power * floored(r) * (std::max(cosL, 0.f) + kBehindFloor) / std::max(d2, minDistance2);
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
    const DiffusionProfile &prof = CameraProfile(ctx.scene, c);  // exit point's medium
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

/// Per-thread buffers of the light selection.
struct Scratch {
    std::vector<double> cdf;
    std::vector<uint32_t> order;
    std::vector<float> weight;
    std::vector<uint8_t> isFront;
};

/// The lights of camera sample c in selection order (scratch.order: first the ones in front of
/// the tangent plane, then the others with a positive weight) and their cumulative selection
/// weights (scratch.cdf, one more entry). Returns the number of lights in front.
size_t OrderLights(const Context &ctx, const CameraSample &c, const EyeRay &e, Scratch &scratch) {
    const std::span<const Vpl> lights = ctx.scene.lights;
    const size_t N = lights.size();
    std::vector<uint32_t> &order = scratch.order;
    std::vector<float> &wgt = scratch.weight;
    wgt.resize(N);
    order.clear();
    for (size_t j = 0; j < N; ++j) {
        bool front = false;
        wgt[j] = SelectionWeight(lights[j], ctx.power[j], c.p, c.n, e.eta, e.cosIn, ctx.minDistance2, &front);
        if (front) order.push_back(uint32_t(j));
    }
    const size_t nFront = order.size();
    for (size_t j = 0; j < N; ++j) scratch.isFront[j] = 0;
    for (size_t k = 0; k < nFront; ++k) scratch.isFront[order[k]] = 1;
    for (size_t j = 0; j < N; ++j)
        if (!scratch.isFront[j] && wgt[j] > 0) order.push_back(uint32_t(j));
    const size_t M = order.size();
    scratch.cdf.resize(M + 1);
    scratch.cdf[0] = 0;
    for (size_t k = 0; k < M; ++k) scratch.cdf[k + 1] = scratch.cdf[k] + wgt[order[k]];
    return nFront;
}

/// The depth t along the refracted eye ray for a connection to light l: the flat-boundary
/// attenuation of that light, one channel picked uniformly, truncated at e.T; *pdf its density
/// (the mixture over the three channels). False if no valid depth was drawn.
bool SampleDepth(const Vpl &l, const CameraSample &c, const EyeRay &e, RGB sigma_t, Rng &rng,
                 float *tOut, double *pdfOut) {
    Vec3f wl = l.type == VplType::Directional ? l.p : Normalize(l.p - c.p);
    float cosI = Dot(c.n, wl), G = 0;
    if (cosI > 0) {
        float cosT = CosRefracted(std::min(cosI, 1.f), e.eta);
        if (cosT > 0) G = e.cosIn / cosT;
    }
    float sc[3];
    for (int ch = 0; ch < 3; ++ch) sc[ch] = sigma_t[ch] * (1 + G);
    int chosen = int(rng.UniformInt(3));
    double ut = rng.Uniform();
    float trunc = std::isfinite(e.T) ? float(-std::expm1(-double(sc[chosen]) * e.T)) : 1.f;
    float t = float(-std::log1p(-ut * trunc) / sc[chosen]);
    if (!(t >= 0) || !std::isfinite(t)) return false;
    if (std::isfinite(e.T)) t = std::min(t, e.T);
    double pdf = 0;
    for (int ch = 0; ch < 3; ++ch) {
        double tr = std::isfinite(e.T) ? -std::expm1(-double(sc[ch]) * e.T) : 1.0;
        if (tr > 0) pdf += double(sc[ch]) * std::exp(-double(sc[ch]) * t) / tr;
    }
    pdf /= 3;
    *tOut = t;
    *pdfOut = pdf;
    return pdf > 0;
}

/// Chooses the K lights and depths of one camera sample; appends their connections and rays.
void Connect(const Context &ctx, const CameraSample &c, const EyeRay &e, uint32_t local,
             uint64_t sampleIndex, Scratch &scratch, std::vector<Connection> *conns,
             std::vector<ExitRay> *rays) {
    const std::span<const Vpl> lights = ctx.scene.lights;
    // Two groups: the lights in front of the tangent plane, and the others (which reach x_t only
    // through curved parts of the boundary). Each group gets a fixed number of connections, in
    // proportion to its weight (at least one each when both exist and K >= 2), placed by
    // systematic sampling of the group's distribution: the split does not add variance.
    const size_t nFront = OrderLights(ctx, c, e, scratch);
    const std::vector<double> &cdf = scratch.cdf;
    const std::vector<uint32_t> &order = scratch.order;
    const size_t M = order.size();
    const double W = cdf[M];
    if (!(W > 0) || !std::isfinite(W)) return;
    Rng rng(ctx.common.seed, sampleIndex, kStream);
    const double shift = rng.Uniform();
    const RGB sigma_t = e.sc->SigmaT();
    struct Group {
        size_t first;       ///< first entry of `order`
        double base, width; ///< cdf range
        int count;          ///< connections
    };
    Group groups[2];
    int nGroups = 0;
    const double Wf = cdf[nFront], Wb = W - Wf;
    if (ctx.K >= 2 && Wf > 0 && Wb > 0) {
        int Kb = std::clamp(int(std::lround(ctx.K * (Wb / W))), 1, ctx.K - 1);
        groups[nGroups++] = {0, 0, Wf, ctx.K - Kb};
        groups[nGroups++] = {nFront, Wf, Wb, Kb};
    } else {
        groups[nGroups++] = {0, 0, W, ctx.K};
    }
    for (int gi = 0; gi < nGroups; ++gi) {
        const Group &grp = groups[gi];
        size_t m = grp.first;
        for (int k = 0; k < grp.count; ++k) {
            // Systematic sampling of the group's distribution.
            double u = grp.base + (k + shift) / grp.count * grp.width;
            while (m + 1 < M && cdf[m + 1] <= u) ++m;
            while (m < M && !(cdf[m + 1] > cdf[m])) ++m;  // skip zero-weight lights
            if (m >= M) break;
            const size_t j = order[m];
            const Vpl &l = lights[j];
            const double P = (cdf[m + 1] - cdf[m]) / grp.width;
            float t = 0;
            double pdf = 0;
            if (!SampleDepth(l, c, e, sigma_t, rng, &t, &pdf)) continue;
            Connection cn;
            cn.sample = local;
            cn.light = uint32_t(j);
            cn.t = t;
            cn.weight = float(1 / (double(grp.count) * P * pdf));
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
}

/// The contribution of one connection whose exit query returned `h`.
RGB Evaluate(const Context &ctx, const EyeRay &e, const Connection &cn, const ExitRay &ray,
             const ExitHit &h) {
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
        rays.push_back(ExitRay{cams[begin + i].p, eye[i].dIn, RayOffset(cams[begin + i].p, ctx.scene.rayEpsilon), 0.f,
                               cams[begin + i].object});
        eyeOf.push_back(uint32_t(i));
    }
    std::vector<ExitHit> hits(rays.size());
    if (!rays.empty()) vis.Exit(rays, hits);
    cnt->queries += int64_t(rays.size());
    for (size_t r = 0; r < rays.size(); ++r) eye[eyeOf[r]].T = hits[r].t > 0 ? hits[r].t : 0.f;

    Scratch scratch;
    scratch.isFront.resize(ctx.scene.lights.size());
    std::vector<Connection> conns;
    rays.clear();
    for (size_t i = 0; i < n; ++i)
        if (eye[i].active && eye[i].T > 0)
            Connect(ctx, cams[begin + i], eye[i], uint32_t(i), uint64_t(begin + i), scratch, &conns, &rays);
    hits.assign(rays.size(), ExitHit{});
    if (!rays.empty()) vis.Exit(rays, hits);
    cnt->queries += int64_t(rays.size());

    std::vector<RGB> sum(n);
    for (size_t q = 0; q < conns.size(); ++q) {
        const Connection &cn = conns[q];
        sum[cn.sample] += Evaluate(ctx, eye[cn.sample], cn, rays[q], hits[q]);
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
        Timer timer;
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

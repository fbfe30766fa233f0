// The image loop: eye rays, diffuse shading bands, one multiple-scattering call (render.h).
#include <dms_pbrt/render.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <dms/diffusion/fresnel.h>
#include <dms/util/timer.h>
#include <dms_pbrt/caustics.h>
#include <dms_pbrt/sampling.h>

#include "host_rng.h"

namespace dms::pbrt {

namespace {
using detail::HostRng;
using detail::RngStream;

/// A diffuse point to shade and how much of its radiance goes to its pixel.
struct WeightedPoint {
    ShadingPoint sp;
    float weight;
};

/// One (pixel, translucent object) pair: the camera sample and the object's coverage count.
struct PixelCameraSample {
    CameraSample cs;
    int count = 0;
};

struct PixelWork {
    RGB direct;  ///< emitted + environment + specular-to-environment/emitter, already weighted
    std::vector<WeightedPoint> points;
    std::vector<PixelCameraSample> cameraSamples;
    int64_t mirrorRays = 0;
    int64_t transmissionRays = 0;
};

Vec3f FaceForward(Vec3f n, Vec3f w) { return Dot(n, w) < 0 ? -n : n; }

/// Scratch buffers of one worker for a pixel's batched rays (reused across pixels).
struct RayScratch {
    std::vector<Ray> rays;
    std::vector<SurfaceHit> hits;
    std::vector<uint8_t> found;
    std::vector<float> weights;  ///< mirror rays: Fresnel * 1/spp
    std::vector<RGB> tints;      ///< per-channel factor of the ray (transmittances along the chain)
    std::vector<uint8_t> depths; ///< specular events (reflections, refractions in) before this ray
    std::vector<uint32_t> objects;  ///< transmission rays: the object entered
    std::vector<Vec3f> entries;     ///< transmission rays: the entry point

    void Clear() {
        rays.clear();
        weights.clear();
        tints.clear();
        depths.clear();
        objects.clear();
        entries.clear();
    }
    void Trace(const HostScene &scene) {
        hits.resize(rays.size());
        found.resize(rays.size());
        scene.Geometry().Intersect(rays, hits, found);
    }
};

/// Radiance along a secondary (mirror) ray of weight w, given its closest hit (or none):
/// environment/emitter go to `direct`, a diffuse hit becomes a weighted shading point; a
/// translucent hit gives nothing here (its boundary's mirror and transmission rays continue the
/// chain in ShadePixel, its multiple scattering is not evaluated).
/// `tint` multiplies every channel (a diffuse point's reflectance carries it).
/// A diffuse hit as a shading point, lifted off its surface to the viewer's side by its own
/// error bound (OffsetRayOrigin): the shadow rays from it (offset by dms::RayOffset of the
/// point's coordinates only) then cannot re-hit the surface even where p's error comes from a
/// huge triangle's vertices rather than from p's own coordinates.
ShadingPoint DiffusePoint(const SurfaceHit &hit, Vec3f wo, RGB rho) {
    return ShadingPoint{OffsetRayOrigin(hit.p, hit.pError, hit.ng, wo), FaceForward(hit.ns, wo), rho};
}

/// The caustic photon map's radiance at a diffuse hit seen along -wo (reflectance rho).
RGB CausticRadiance(const CausticMap *cm, const SurfaceHit &hit, Vec3f wo, RGB rho) {
    if (!cm || cm->Empty()) return RGB();
    return rho * cm->Irradiance(hit.p, FaceForward(hit.ng, wo)) * (1 / std::numbers::pi_v<float>);
}

void ShadeMirror(const HostScene &scene, const Ray &ray, const SurfaceHit *hit, float w,
                 RGB tint, const CausticMap *cm, PixelWork *pw) {
    if (!hit) {
        pw->direct += scene.Lights().EscapedRadiance(ray.d) * tint * w;
        return;
    }
    Vec3f wo = -ray.d;
    if (hit->areaLight >= 0)
        pw->direct += scene.Lights().areas[size_t(hit->areaLight)].Le(hit->ng, wo) * tint * w;
    const Material &m = scene.MaterialOf(*hit);
    if (m.kind != MaterialKind::Diffuse) return;
    RGB rho = scene.Reflectance(*hit) * tint;  // textures evaluated at the hit
    if (IsBlack(rho)) return;
    pw->points.push_back({DiffusePoint(*hit, wo, rho), w});
    pw->direct += CausticRadiance(cm, *hit, wo, rho) * w;
}

/// Transmittances below this (max over the channels) continue by Russian roulette.
constexpr float kTransmissionRoulette = 0.01f;

/// The unscattered light through a translucent object (render.h): the eye ray refracted at
/// entry, attenuated by exp(-sigma_t T) over the distance T to the object's far side, refracted
/// out there; appends the outgoing ray to `out` (weight w_in * F_t(out), tint the
/// transmittance). `inside` is the refracted ray from `entry`, `h` its first hit.
void ContinueTransmission(const HostScene &scene, const Ray &inside, Vec3f entry, const SurfaceHit &h,
                          uint32_t obj, float w, RGB tint, int depth, Rng &rng, RayScratch *out) {
    if (scene.ObjectIndex(h) != int(obj)) return;  // another surface inside: the medium ends
    const Material &m = scene.MaterialOf(h);
    if (m.kind != MaterialKind::Subsurface) return;
    const DiffusionProfile &prof = scene.Media()[size_t(m.medium)];
    const ScatteringCoefficients *sc = prof.Scattering();
    if (!sc) return;
    const RGB st = sc->SigmaT();
    const float T = Length(h.p - entry);  // from the entry point itself (the ray starts just inside)
    RGB tr;
    for (int c = 0; c < 3; ++c) tr[c] = std::exp(-st[c] * T);
    float tmax = std::max({tr.r, tr.g, tr.b});
    if (!(tmax > 0)) return;
    if (tmax < kTransmissionRoulette) {
        float q = tmax / kTransmissionRoulette;
        if (!(rng.UniformFloat() < q)) return;
        tr = tr / q;
    }
    const float eta = prof.Eta();
    const Vec3f nOut = Dot(h.ns, inside.d) > 0 ? h.ns : -h.ns;  // outward at the exit
    const float cosIn = std::min(Dot(nOut, inside.d), 1.f);
    if (!(cosIn > 0)) return;
    const float sin2Out = eta * eta * (1 - cosIn * cosIn);
    if (!(sin2Out < 1)) return;  // total internal reflection (not followed)
    const float cosOut = std::sqrt(1 - sin2Out);
    const float Ft = 1 - float(FrDielectric(double(cosIn), 1.0 / double(eta)));
    const Vec3f d = Normalize(inside.d * eta + nOut * (cosOut - eta * cosIn));
    const Vec3f ng = Dot(h.ng, d) > 0 ? h.ng : -h.ng;
    out->rays.push_back(Ray{OffsetRayOrigin(h.p, h.pError, ng, d), d, 0.f, INFINITY});
    out->weights.push_back(w * Ft);
    out->tints.push_back(tr * tint);
    out->depths.push_back(uint8_t(depth));
}

/// The pixel's spp eye rays (stratified x, rotated radical inverse y), traced as one batch.
void TraceEyeRays(const HostScene &scene, int x, int y, int spp, Rng &rng, RayScratch *eye) {
    const PerspectiveCamera &cam = scene.Camera();
    float rot = rng.UniformFloat();
    eye->rays.clear();
    for (int s = 0; s < spp; ++s) {
        float ox = Stratified1D(s, spp, rng.UniformFloat());
        float oy = RadicalInverse2(uint32_t(s)) + rot;
        oy = std::min(oy - std::floor(oy), kOneMinusEpsilon);
        // Filter importance sampling: the position around the pixel centre follows the pixel
        // filter (filter.h), as pbrt-v4's film does.
        std::array<float, 2> d = scene.Filter().Sample(ox, oy);
        eye->rays.push_back(cam.GenerateRay(float(x) + 0.5f + d[0], float(y) + 0.5f + d[1]));
    }
    eye->Trace(scene);
}

/// Specular events (mirror reflections and refractions into an object) a chain of secondary
/// rays follows from the eye: a ray that has undergone this many ends at the next translucent
/// surface (black there). 4 carries the eye ray through both walls of a thin shell (a cup) and
/// out, or through two objects, which the earlier one-bounce chain saw as black.
constexpr int kMaxSpecularDepth = 4;

/// A ray (weight w, tint, `depth` specular events so far) arriving along -wo at a translucent
/// surface (smooth dielectric boundary): queues the Fresnel-weighted mirror bounce in *mirror
/// and, with `transmission`, the refracted ray in *inside, both with depth + 1.
void SpawnSpecular(const HostScene &scene, const SurfaceHit &hit, Vec3f wo, const Material &m, float w,
                   RGB tint, int depth, bool transmission, RayScratch *mirror, RayScratch *inside) {
    float eta = scene.Media()[size_t(m.medium)].Eta();
    float cosO = Dot(hit.ns, wo);
    float F = float(FrDielectric(double(cosO), double(eta)));
    Vec3f n = FaceForward(hit.ns, wo);
    Vec3f r = n * (2 * Dot(wo, n)) - wo;
    Vec3f ng = FaceForward(hit.ng, r);
    if (F > 0 && Dot(ng, r) > 0) {
        const Vec3f dr = Normalize(r);
        mirror->rays.push_back(Ray{OffsetRayOrigin(hit.p, hit.pError, ng, dr), dr, 0.f, INFINITY});
        mirror->weights.push_back(F * w);
        mirror->tints.push_back(tint);
        mirror->depths.push_back(uint8_t(depth + 1));
    }
    int obj = scene.ObjectIndex(hit);
    if (obj < 0) return;
    // Unscattered transmission: the refracted ray to the far side.
    if (transmission && F < 1 && cosO > 0) {
        float sin2 = (1 - cosO * cosO) / (eta * eta);
        if (sin2 < 1) {
            float cosT = std::sqrt(1 - sin2);
            Vec3f d = Normalize(-wo / eta + n * (cosO / eta - cosT));
            Vec3f ngIn = -FaceForward(hit.ng, wo);
            inside->rays.push_back(Ray{OffsetRayOrigin(hit.p, hit.pError, ngIn, d), d, 0.f, INFINITY});
            inside->weights.push_back((1 - F) * w);
            inside->tints.push_back(tint);
            inside->depths.push_back(uint8_t(depth + 1));
            inside->objects.push_back(uint32_t(obj));
            inside->entries.push_back(hit.p);
        }
    }
}

/// An eye ray's hit on a translucent surface: its specular chain (SpawnSpecular, traced after
/// the pixel's eye rays); adds the hit to the pixel's camera sample of its object (one per pixel
/// and object, coverage counted) for multiple scattering.
void ShadeSubsurfaceHit(const HostScene &scene, const SurfaceHit &hit, Vec3f wo, const Material &m,
                        float invSpp, bool transmission, RayScratch *mirror, RayScratch *inside,
                        PixelWork *pw) {
    SpawnSpecular(scene, hit, wo, m, invSpp, RGB(1.f), 0, transmission, mirror, inside);
    int obj = scene.ObjectIndex(hit);
    if (obj < 0) return;
    // Multiple scattering: one camera sample per (pixel, object), coverage counted.
    auto it = std::find_if(pw->cameraSamples.begin(), pw->cameraSamples.end(),
                           [&](const PixelCameraSample &c) { return c.cs.object == uint32_t(obj); });
    if (it == pw->cameraSamples.end())
        pw->cameraSamples.push_back({CameraSample{hit.p, hit.ns, wo, uint32_t(obj), scene.CameraMedium(hit)}, 1});
    else
        it->count++;
}

void ShadePixel(const HostScene &scene, int x, int y, int spp, uint64_t seed, bool transmission,
                const CausticMap *cm, RayScratch *eye, RayScratch *mirror, RayScratch *inside,
                RayScratch *nextMirror, RayScratch *nextInside, PixelWork *pw) {
    const Film &film = scene.GetFilm();
    Rng rng = HostRng(seed, RngStream::Pixel, uint64_t(y) * uint64_t(film.FullWidth()) + uint64_t(x));
    const float invSpp = 1.f / float(spp);
    TraceEyeRays(scene, x, y, spp, rng, eye);
    mirror->Clear();
    inside->Clear();
    for (int s = 0; s < spp; ++s) {
        const Ray &ray = eye->rays[size_t(s)];
        if (!eye->found[size_t(s)]) {
            pw->direct += scene.Lights().EscapedRadiance(ray.d) * invSpp;
            continue;
        }
        const SurfaceHit &hit = eye->hits[size_t(s)];
        Vec3f wo = -ray.d;
        if (hit.areaLight >= 0)
            pw->direct += scene.Lights().areas[size_t(hit.areaLight)].Le(hit.ng, wo) * invSpp;
        const Material &m = scene.MaterialOf(hit);
        if (m.kind == MaterialKind::Diffuse) {
            RGB rho = scene.Reflectance(hit);  // textures evaluated at the hit
            if (!IsBlack(rho)) {
                pw->points.push_back({DiffusePoint(hit, wo, rho), invSpp});
                pw->direct += CausticRadiance(cm, hit, wo, rho) * invSpp;
            }
            continue;
        }
        if (m.kind == MaterialKind::Subsurface)
            ShadeSubsurfaceHit(scene, hit, wo, m, invSpp, transmission, mirror, inside, pw);
    }
    // The specular chain, one generation at a time: the rays inside objects reach the far side
    // and leave (appended to *mirror), then every outside ray is shaded; those that meet a
    // translucent surface spawn the next generation (its mirror and refracted rays).
    while (!mirror->rays.empty() || !inside->rays.empty()) {
        const size_t nMirror = mirror->rays.size();
        if (!inside->rays.empty()) {
            inside->Trace(scene);
            for (size_t k = 0; k < inside->rays.size(); ++k)
                if (inside->found[k])
                    ContinueTransmission(scene, inside->rays[k], inside->entries[k], inside->hits[k],
                                         inside->objects[k], inside->weights[k], inside->tints[k],
                                         inside->depths[k], rng, mirror);
            pw->transmissionRays += int64_t(inside->rays.size() + mirror->rays.size() - nMirror);
        }
        pw->mirrorRays += int64_t(nMirror);
        nextMirror->Clear();
        nextInside->Clear();
        if (!mirror->rays.empty()) {
            mirror->Trace(scene);
            for (size_t k = 0; k < mirror->rays.size(); ++k) {
                const SurfaceHit *h = mirror->found[k] ? &mirror->hits[k] : nullptr;
                ShadeMirror(scene, mirror->rays[k], h, mirror->weights[k], mirror->tints[k], cm, pw);
                if (!h || mirror->depths[k] >= kMaxSpecularDepth) continue;
                const Material &hm = scene.MaterialOf(*h);
                if (hm.kind == MaterialKind::Subsurface)
                    SpawnSpecular(scene, *h, -mirror->rays[k].d, hm, mirror->weights[k], mirror->tints[k],
                                  mirror->depths[k], transmission, nextMirror, nextInside);
            }
        }
        std::swap(*mirror, *nextMirror);
        std::swap(*inside, *nextInside);
    }
}

struct GlobalCameraSample {
    size_t pixel;
    float weight;
};

/// The diffuse shading points of one band, one shading group per pixel.
struct DiffuseBand {
    std::vector<ShadingPoint> pts;
    std::vector<float> weights;
    std::vector<uint32_t> offsets{0};
    std::vector<size_t> groupPixel;
};

/// Gathers a band's pixel work in pixel order (deterministic): direct light and ray counts into
/// *out, camera samples (and the pixel and weight each goes to) appended, the diffuse points
/// returned. `firstPixel`: the band's first pixel index.
DiffuseBand GatherBand(const std::vector<PixelWork> &work, size_t firstPixel, int spp, RenderOutput *out,
                       std::vector<CameraSample> *cameraSamples,
                       std::vector<GlobalCameraSample> *cameraTargets) {
    DiffuseBand d;
    for (size_t i = 0; i < work.size(); ++i) {
        const size_t pix = firstPixel + i;
        out->image.pixels[pix] += work[i].direct;
        out->counts.mirrorRays += work[i].mirrorRays;
        out->counts.transmissionRays += work[i].transmissionRays;
        for (const WeightedPoint &wp : work[i].points) {
            d.pts.push_back(wp.sp);
            d.weights.push_back(wp.weight);
        }
        if (!work[i].points.empty()) {
            if (d.pts.size() > UINT32_MAX)
                throw std::runtime_error("RenderImage: more than 2^32 diffuse shading points in one "
                                         "band; lower RenderSettings::bandRows or spp");
            d.offsets.push_back(uint32_t(d.pts.size()));
            d.groupPixel.push_back(pix);
        }
        for (const PixelCameraSample &c : work[i].cameraSamples) {
            cameraSamples->push_back(c.cs);
            cameraTargets->push_back({pix, float(c.count) / float(spp)});
        }
    }
    return d;
}

/// Shades a band's diffuse points (one call of `diffuse`) into their pixels.
void ShadeDiffuseBand(const HostScene &scene, const DiffuseShadingFn &diffuse, const DiffuseBand &d,
                      RenderOutput *out) {
    if (d.pts.empty()) return;
    int64_t before = scene.VisibilityService().RayCount();
    std::vector<RGB> L = diffuse(d.pts, ShadingGroups{d.offsets, d.weights});
    out->counts.diffuseShadowRays += scene.VisibilityService().RayCount() - before;
    if (L.size() != d.pts.size())
        throw std::runtime_error("DiffuseShadingFn returned " + std::to_string(L.size()) +
                                 " results for " + std::to_string(d.pts.size()) + " points");
    for (size_t g = 0; g < d.groupPixel.size(); ++g)
        for (uint32_t k = d.offsets[g]; k < d.offsets[g + 1]; ++k)
            out->image.pixels[d.groupPixel[g]] += L[k] * d.weights[k];
    out->counts.diffusePoints += int64_t(d.pts.size());
}


}  // namespace

bool RenderSettings::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (spp < 0 || spp > 65536) return fail("spp must be in [0, 65536] (0: the scene's pixelsamples)");
    if (nthreads < 0) return fail("nthreads must be >= 0");
    if (bandRows < 1) return fail("bandRows must be >= 1");
    return true;
}

DiffuseShadingFn ExactDiffuseShading(const HostScene &scene, std::span<const Vpl> vpls, float clampDistance) {
    MrcsOptions o;
    o.clampDistance2 = clampDistance * clampDistance;
    o.rayEpsilon = scene.RayEpsilon();
    const HostScene *s = &scene;
    return [s, vpls, o](std::span<const ShadingPoint> pts, const ShadingGroups &) {
        return ShadeDiffuseExact(pts, vpls, s->VisibilityService(), o);
    };
}

DiffuseShadingFn MrcsDiffuseShading(const HostScene &scene, std::span<const Vpl> vpls,
                                    float clampDistance, const MrcsOptions &options,
                                    bool interleaved) {
    MrcsOptions o = options;
    o.clampDistance2 = clampDistance * clampDistance;
    o.rayEpsilon = scene.RayEpsilon();
    const HostScene *s = &scene;
    auto calls = std::make_shared<uint64_t>(0);
    return [s, vpls, o, calls, interleaved](std::span<const ShadingPoint> pts,
                                            const ShadingGroups &groups) {
        MrcsOptions oc = o;
        oc.seed = MixSeed(o.seed, (*calls)++);
        return interleaved ? ShadeDiffuseMrcsInterleaved(pts, groups, vpls, s->VisibilityService(), oc)
                           : ShadeDiffuseMrcs(pts, vpls, s->VisibilityService(), oc);
    };
}

RenderOutput RenderImage(const HostScene &scene, std::span<const Vpl> vpls, float clampDistance,
                         const RenderSettings &settings, const MultipleScatteringFn &ms,
                         const DiffuseShadingFn &diffuseIn) {
    std::string why;
    if (!settings.IsValid(&why)) throw std::invalid_argument("RenderSettings: " + why);
    const Timer total;
    const Film &film = scene.GetFilm();
    const int W = film.Width(), H = film.Height();
    const int spp = settings.spp > 0 ? settings.spp : scene.PixelSamples();
    DiffuseShadingFn diffuse = diffuseIn ? diffuseIn : ExactDiffuseShading(scene, vpls, clampDistance);

    RenderOutput out;
    out.image = Image(W, H);
    out.counts.pixels = int64_t(W) * H;
    out.counts.eyeRays = out.counts.pixels * spp;
    std::vector<CameraSample> cameraSamples;
    std::vector<GlobalCameraSample> cameraTargets;

    tbb::task_arena arena(settings.nthreads > 0 ? settings.nthreads : tbb::task_arena::automatic);
    arena.execute([&] {
        for (int band = 0; band < H; band += settings.bandRows) {
            const int rows = std::min(settings.bandRows, H - band);
            const size_t n = size_t(rows) * size_t(W);
            std::vector<PixelWork> work(n);
            Timer stage;
            tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t> &r) {
                RayScratch eye, mirror, inside, nextMirror, nextInside;
                for (size_t i = r.begin(); i < r.end(); ++i) {
                    int x = film.x0 + int(i % size_t(W)), y = film.y0 + band + int(i / size_t(W));
                    ShadePixel(scene, x, y, spp, settings.seed, settings.transmission, settings.caustics,
                               &eye, &mirror, &inside, &nextMirror, &nextInside, &work[i]);
                }
            });
            DiffuseBand d = GatherBand(work, size_t(band) * size_t(W), spp, &out, &cameraSamples,
                                       &cameraTargets);
            work.clear();
            work.shrink_to_fit();
            out.seconds.tracing += stage.Lap();
            ShadeDiffuseBand(scene, diffuse, d, &out);
            out.seconds.diffuse += stage.Seconds();
            if (settings.progress) settings.progress("rendering", band + rows, H);
        }
        out.counts.cameraSamples = int64_t(cameraSamples.size());
        if (ms && !cameraSamples.empty()) {
            const Timer stage;
            std::vector<RGB> L = ms(cameraSamples);
            if (L.size() != cameraSamples.size())
                throw std::runtime_error("MultipleScatteringFn returned " + std::to_string(L.size()) +
                                         " results for " + std::to_string(cameraSamples.size()) +
                                         " camera samples");
            for (size_t k = 0; k < L.size(); ++k)
                out.image.pixels[cameraTargets[k].pixel] += L[k] * cameraTargets[k].weight;
            out.seconds.multipleScattering = stage.Seconds();
        }
    });
    out.counts.nonfinite = ReplaceNonFinite(out.image, 0.f);
    out.seconds.total = total.Seconds();
    return out;
}

}  // namespace dms::pbrt

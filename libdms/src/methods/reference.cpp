// The exact reference method (dms/reference.h).
#include <dms/reference.h>

#include <atomic>
#include <cmath>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <dms/lights/irradiance.h>
#include <dms/diffusion/profile.h>

#include "methods/render_common_internal.h"
#include "methods/single_scattering_internal.h"
#include "util/progress_internal.h"

namespace dms {
namespace {

/// The nonzero terms of one object's sum: positions, normals and E_j A_j, structure of arrays.
struct ObjectSources {
    std::vector<float> x, y, z;
    std::vector<Vec3f> n;
    std::vector<RGB> flux;
};

void CheckInput(const SceneInput &scene, const CommonOptions &options, const SurfaceSampleSet &samples) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    if (!scene.visibility) throw std::invalid_argument("RenderReference: SceneInput::visibility is required");
    if (samples.objects.size() != scene.objects.size())
        throw std::invalid_argument("RenderReference: the sample set has " + std::to_string(samples.objects.size()) +
                                    " objects, the scene " + std::to_string(scene.objects.size()));
    for (size_t k = 0; k < scene.objects.size(); ++k) {
        if (scene.objects[k].medium >= scene.media.size())
            throw std::invalid_argument("RenderReference: object " + std::to_string(k) + " has medium " +
                                        std::to_string(scene.objects[k].medium) + " of " +
                                        std::to_string(scene.media.size()));
        const ObjectSampleRange &o = samples.objects[k];
        if (size_t(o.first) + o.count > samples.samples.size())
            throw std::invalid_argument("RenderReference: object range outside the sample array");
        for (const SurfaceSample &s : samples.ObjectSamples(uint32_t(k)))
            if (s.object != k) throw std::invalid_argument("RenderReference: sample in the wrong object range");
    }
    for (size_t i = 0; i < scene.cameraSamples.size(); ++i)
        if (scene.cameraSamples[i].object >= scene.objects.size())
            throw std::invalid_argument("RenderReference: camera sample " + std::to_string(i) +
                                        " refers to object " + std::to_string(scene.cameraSamples[i].object));
    detail::ValidateCameraMedia(scene, "RenderReference");
}

/// sum_j K(p - x_j, n_j, np) E_j A_j over the sources, in source order, in double.
RGB GatherAll(const DiffusionProfile &profile, Vec3f p, Vec3f np, const ObjectSources &src) {
    double s[3] = {0, 0, 0};
    const size_t n = src.x.size();
    for (size_t j = 0; j < n; ++j) {
        const Vec3f d(p.x - src.x[j], p.y - src.y[j], p.z - src.z[j]);
        RGB rd = profile.Kernel(d, src.n[j], np);
        s[0] += double(rd.r) * src.flux[j].r;
        s[1] += double(rd.g) * src.flux[j].g;
        s[2] += double(rd.b) * src.flux[j].b;
    }
    return RGB(float(s[0]), float(s[1]), float(s[2]));
}

Result Render(const SceneInput &scene, const CommonOptions &options, const SurfaceSampleSet &samples,
              Result result) {
    Stats &st = result.stats;
    const size_t nObj = scene.objects.size();
    // Objects that some camera sample sees.
    std::vector<int64_t> cameraCount(nObj, 0);
    for (const CameraSample &c : scene.cameraSamples) ++cameraCount[c.object];
    std::vector<uint32_t> indices;
    for (size_t k = 0; k < nObj; ++k) {
        const ObjectSampleRange &o = samples.objects[k];
        if (o.count == 0) continue;
        if (cameraCount[k] == 0) { ++st.counts.skippedObjects; continue; }
        for (uint32_t i = o.first; i < o.first + o.count; ++i) indices.push_back(i);
    }
    std::vector<float> eta(nObj);
    for (size_t k = 0; k < nObj; ++k) eta[k] = scene.media[scene.objects[k].medium].Eta();

    // Pass 1: exact irradiance.
    Timer timer;
    IrradianceOptions io;
    io.vplClampDistance = options.vplClampDistance;
    io.rayEpsilon = scene.rayEpsilon;
    io.progress = options.progress;
    int64_t rays = 0;
    std::vector<RGB> E = ComputeIrradianceExact(samples.samples, indices, eta, scene.lights,
                                                *scene.visibility, io, &rays);
    st.counts.shadowRays += rays;
    st.rays.irradiance += rays;
    st.counts.irradianceFull = int64_t(indices.size());
    std::vector<ObjectSources> sources(nObj);
    for (size_t i = 0; i < indices.size(); ++i) {
        const SurfaceSample &s = samples.samples[indices[i]];
        RGB flux = E[i] * s.area;
        if (IsBlack(flux)) continue;
        ObjectSources &o = sources[s.object];
        o.x.push_back(s.p.x);
        o.y.push_back(s.p.y);
        o.z.push_back(s.p.z);
        o.n.push_back(s.n);
        o.flux.push_back(flux);
    }
    st.seconds.irradiance = timer.Lap();

    // Pass 2: every camera sample sums every source of its object.
    const size_t nCam = scene.cameraSamples.size();
    result.radiance.assign(nCam, RGB());
    std::atomic<int64_t> nonfinite{0}, terms{0};
    detail::ProgressTicker progress(options.progress, "rendering", int64_t(nCam));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nCam, 4), [&](const tbb::blocked_range<size_t> &r) {
        int64_t bad = 0, t = 0;
        for (size_t i = r.begin(); i < r.end(); ++i) {
            const CameraSample &c = scene.cameraSamples[i];
            const DiffusionProfile &profile = CameraProfile(scene, c);  // exit point's medium
            const ObjectSources &src = sources[c.object];
            // The exit factor as every method takes it (ExitFactor: |cos|, as pass 2): a shading
            // normal that faces slightly away from the camera (silhouettes of a tessellated body)
            // gives a small factor, not 0.
            RGB L = GatherAll(profile, c.p, c.n, src) * ExitFactor(profile, Dot(c.n, c.wo), options.exitNormalization);
            t += int64_t(src.x.size());
            if (!IsFinite(L)) { L = RGB(); ++bad; }
            result.radiance[i] = L;
        }
        nonfinite += bad;
        terms += t;
        progress.Add(int64_t(r.size()));
    });
    progress.Finish();
    st.counts.nonfinite += nonfinite.load();
    st.counts.gatherNodes += terms.load();
    st.counts.cameraSamples = int64_t(nCam);
    st.seconds.rendering = timer.Seconds();
    detail::AddSingleScattering(scene, options, &result);
    return result;
}

}  // namespace

Result RenderReference(const SceneInput &scene, const CommonOptions &options,
                       const SurfaceSampleSet &samples) {
    CheckInput(scene, options, samples);
    Result result;
    result.stats.counts.surfaceSamples = int64_t(samples.size());
    for (const ObjectSampleRange &o : samples.objects) result.stats.counts.culledObjects += o.culled;
    result.stats.counts.nonfinite += detail::CountNonFiniteLights(scene.lights);
    tbb::task_arena arena(options.nthreads > 0 ? options.nthreads : tbb::task_arena::automatic);
    return arena.execute([&] {
        detail::KernelScene kernels(scene, samples, options);
        result.stats.seconds.surfaceSamples += kernels.seconds;
        return Render(kernels.scene, options, samples, std::move(result));
    });
}

Result RenderReference(const SceneInput &scene, const CommonOptions &options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    if (!scene.visibility) throw std::invalid_argument("RenderReference: SceneInput::visibility is required");
    Stats genStats;
    SurfaceSampleSet samples = GenerateSurfaceSamples(scene, options, &genStats);
    Result r = RenderReference(scene, options, samples);
    r.stats.seconds.surfaceSamples += genStats.seconds.surfaceSamples;
    r.stats.counts.culledObjects = genStats.counts.culledObjects;
    return r;
}

}  // namespace dms

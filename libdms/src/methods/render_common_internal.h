// Internal helpers shared by the DMS and JB drivers: validation, timers, receivers, estimators.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <dms/lights/light_clusters.h>
#include <dms/multiple_scattering.h>

#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>
#include <dms/util/random.h>
#include <dms/util/timer.h>

#include "methods/single_scattering_internal.h"

namespace dms::detail {

/// Camera samples: known objects; an explicit CameraSample::medium must exist and have the eta
/// of the object's medium (the Fresnel entry factor of the surface samples uses the object's).
inline void ValidateCameraMedia(const SceneInput &scene, const char *who) {
    for (const CameraSample &c : scene.cameraSamples) {
        if (c.object >= scene.objects.size())
            throw std::invalid_argument(std::string(who) + ": camera sample on an unknown object");
        if (c.medium == kObjectMedium) continue;
        if (c.medium >= scene.media.size())
            throw std::invalid_argument(std::string(who) + ": camera sample with an unknown medium");
        const uint32_t om = scene.objects[c.object].medium;
        if (om < scene.media.size() && scene.media[c.medium].Eta() != scene.media[om].Eta())
            throw std::invalid_argument(std::string(who) +
                                        ": camera sample whose medium has another eta than its "
                                        "object's medium");
    }
}

inline void ValidateSceneForGather(const SceneInput &scene, const CommonOptions &common,
                                   const char *who) {
    std::string why;
    if (!common.IsValid(&why)) throw std::invalid_argument(std::string(who) + ": " + why);
    if (!scene.visibility) throw std::invalid_argument(std::string(who) + ": scene.visibility is null");
    for (const TranslucentObject &o : scene.objects)
        if (o.medium >= scene.media.size())
            throw std::invalid_argument(std::string(who) + ": object with an unknown medium");
    ValidateCameraMedia(scene, who);
}

/// Light samples with a non-finite intensity, position or normal. The light evaluators drop
/// every non-finite contribution (it becomes black); the methods count those lights in
/// Stats::counts.nonfinite so that the host can warn.
inline int64_t CountNonFiniteLights(std::span<const Vpl> lights) {
    int64_t n = 0;
    for (const Vpl &l : lights)
        n += !(IsFinite(l.intensity) && IsFinite(l.p) && IsFinite(l.n));
    return n;
}

/// The scene as every method's gathers see it (CommonOptions::footprintKernel and
/// kernelGeometry, DiffusionProfile::WithGeometry, applied to every medium): each object
/// with samples gets its medium with the footprint of its samples, a disk of the object's mean
/// sample area (DiffusionProfile::WithFootprint); objects without samples keep theirs. The mean
/// area's radius is rounded to a 1/64-octave grid (< 0.6%) so that objects sampled alike (instances,
/// one medium) share one table; tables are built in parallel, deterministically. Spans of
/// `scene` point into this object: keep it alive while they are used.
/// Camera samples with their own medium (CameraSample::medium) get the kernel of that medium
/// with their object's footprint, so the scene's cameraSamples are then a remapped copy.
struct KernelScene {
    std::vector<TranslucentObject> objects;
    std::vector<CameraSample> cameras;
    std::vector<DiffusionProfile> media;
    SceneInput scene;
    double seconds = 0;
    KernelScene(const SceneInput &in, const SurfaceSampleSet &samples, const CommonOptions &common);
};

/// Receivers (SoA copy of the samples, hierarchy order) with the Fresnel entry factor of each
/// sample's medium.
struct Receivers {
    std::vector<Vec3f> p, n;
    std::vector<float> eta;
    ReceiverSet set;
    Receivers(std::span<const SurfaceSample> samples, const SceneInput &scene) {
        p.resize(samples.size());
        n.resize(samples.size());
        eta.resize(samples.size());
        for (size_t k = 0; k < samples.size(); ++k) {
            if (samples[k].object >= scene.objects.size())
                throw std::invalid_argument("surface sample on an unknown object");
            p[k] = samples[k].p;
            n[k] = samples[k].n;
            eta[k] = scene.media[scene.objects[samples[k].object].medium].Eta();
        }
        set.p = p;
        set.n = n;
        set.eta = eta;
    }
};

/// Receivers of the given ranges of `samples` only, packed in range order (receiver k of range r
/// is samples[ranges[r].begin + k - packedBegin[r]]): pass-1 memory grows with the samples that
/// need light, not with the object.
struct PackedReceivers {
    std::vector<Vec3f> p, n;
    std::vector<float> eta;
    std::vector<Slice> packed;  ///< ranges[r] in the packed receivers
    ReceiverSet set;
    PackedReceivers(std::span<const SurfaceSample> samples, const SceneInput &scene,
                    std::span<const Slice> ranges) {
        size_t total = 0;
        for (const Slice &r : ranges) total += r.size();
        p.reserve(total);
        n.reserve(total);
        eta.reserve(total);
        packed.reserve(ranges.size());
        for (const Slice &r : ranges) {
            uint32_t b = uint32_t(p.size());
            for (uint32_t k = r.begin; k < r.end; ++k) {
                if (samples[k].object >= scene.objects.size())
                    throw std::invalid_argument("surface sample on an unknown object");
                p.push_back(samples[k].p);
                n.push_back(samples[k].n);
                eta.push_back(scene.media[scene.objects[samples[k].object].medium].Eta());
            }
            packed.push_back({b, uint32_t(p.size())});
        }
        set.p = p;
        set.n = n;
        set.eta = eta;
    }
};

/// Samples per slice for `n` receivers: samplesPerSlice, or less so that there are at least
/// minSlices slices (LightSlice needs enough reduced-matrix rows on small problems).
inline uint32_t SliceTarget(size_t n, int samplesPerSlice, int minSlices) {
    size_t bySlices = (n + size_t(minSlices) - 1) / size_t(minSlices);
    return uint32_t(std::max<size_t>(1, std::min<size_t>(size_t(samplesPerSlice), bySlices)));
}

/// LightSlice slices sized by the work: consecutive clusters (contiguous ranges of one receiver
/// set, in hierarchy order, so neighbours in space) are grouped into one slice until it holds at
/// least `samplesPerSlice` receivers or the object changes. sliceOf[c] receives cluster c's slice.
inline std::vector<Slice> GroupIntoSlices(std::span<const Slice> clusters,
                                          std::span<const uint32_t> object, uint32_t samplesPerSlice,
                                          std::vector<uint32_t> *sliceOf) {
    std::vector<Slice> slices;
    sliceOf->assign(clusters.size(), 0);
    for (size_t c = 0; c < clusters.size(); ++c) {
        bool extend = !slices.empty() && slices.back().size() < samplesPerSlice &&
                      slices.back().end == clusters[c].begin && object[c] == object[c - 1];
        if (extend)
            slices.back().end = clusters[c].end;
        else
            slices.push_back(clusters[c]);
        (*sliceOf)[c] = uint32_t(slices.size() - 1);
    }
    return slices;
}

/// The samples reordered by the hierarchy built over them: a private copy, or the caller's set
/// itself, moved in (no second copy of the samples exists then).
struct SamplesAndHierarchy {
    SurfaceSampleSet set;
    SampleHierarchy hierarchy;
    explicit SamplesAndHierarchy(const SurfaceSampleSet &s) : set(s) {
        hierarchy = SampleHierarchy::Build(&set, Options());
    }
    explicit SamplesAndHierarchy(SurfaceSampleSet &&s) : set(std::move(s)) {
        hierarchy = SampleHierarchy::Build(&set, Options());
    }
    /// The defaults without the permutation (no method maps samples back).
    static SampleHierarchyOptions Options() {
        SampleHierarchyOptions o;
        o.keepPermutation = false;
        return o;
    }
    /// From `*owned` (moved) if given, else a copy of `view`.
    static SamplesAndHierarchy Of(const SurfaceSampleSet &view, SurfaceSampleSet *owned) {
        return owned ? SamplesAndHierarchy(std::move(*owned)) : SamplesAndHierarchy(view);
    }
};

inline std::unique_ptr<IrradianceEstimator> MakeEstimator(bool exact, int budget, int neighbours,
                                                          float globalFraction, int repsPerSlice,
                                                          uint64_t seed, const SceneInput &scene,
                                                          const CommonOptions &common) {
    const float clamp2 = common.vplClampDistance * common.vplClampDistance;
    if (exact || scene.lights.empty()) {
        ExactIrradianceOptions o;
        o.clampDistance2 = clamp2;
        o.rayEpsilon = scene.rayEpsilon;
        return std::make_unique<ExactIrradianceEstimator>(o);
    }
    LightSliceOptions o;
    o.budget = budget;
    o.neighbours = neighbours;
    o.globalFraction = globalFraction;
    o.repsPerSlice = repsPerSlice;
    o.seed = seed;
    o.clampDistance2 = clamp2;
    o.rayEpsilon = scene.rayEpsilon;
    return std::make_unique<LightSliceEstimator>(o);
}

/// Irradiance-ordered results back to camera order is not needed (pass 2 writes per camera
/// sample); this runs `f` in an arena with common.nthreads threads.
template <class F> auto RunInArena(const CommonOptions &common, F &&f);

}  // namespace dms::detail

#include <tbb/task_arena.h>

template <class F> auto dms::detail::RunInArena(const CommonOptions &common, F &&f) {
    tbb::task_arena arena(common.nthreads > 0 ? common.nthreads : tbb::task_arena::automatic);
    return arena.execute(std::forward<F>(f));
}

namespace dms::detail {

/// The body of every entry point that generates its own surface samples: validates the options
/// and the scene, generates the samples (in the caller's arena), renders on them with
/// `renderOnSamples(std::move(samples))` (a method may take them over) and folds the sampling
/// stage into the statistics.
template <class Options, class F>
Result RenderOnOwnSamples(const SceneInput &scene, const CommonOptions &common,
                          const Options &options, const char *who, F &&renderOnSamples) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    ValidateSceneForGather(scene, common, who);
    Stats sampling;
    SurfaceSampleSet samples =
        RunInArena(common, [&] { return GenerateSurfaceSamples(scene, common, &sampling); });
    Result r = renderOnSamples(std::move(samples));
    r.stats.seconds.surfaceSamples += sampling.seconds.surfaceSamples;
    r.stats.counts.culledObjects = sampling.counts.culledObjects;
    return r;
}

}  // namespace dms::detail

namespace dms::detail {

/// The common prologue of the methods' overloads on prebuilt samples: validates the options and
/// the scene, then runs `body(result, kernelScene)` in the caller's arena with the sample,
/// camera-sample and non-finite-light counts already filled in; `kernelScene` is the scene with
/// the gather kernels (KernelScene), the one the body must use.
template <class Options, class F>
Result RenderOnSamples(const SceneInput &scene, const CommonOptions &common,
                       const Options &options, const SurfaceSampleSet &samples, const char *who,
                       F &&body) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    ValidateSceneForGather(scene, common, who);
    return RunInArena(common, [&] {
        Result res;
        res.stats.counts.surfaceSamples = int64_t(samples.size());
        res.stats.counts.cameraSamples = int64_t(scene.cameraSamples.size());
        res.stats.counts.nonfinite += CountNonFiniteLights(scene.lights);
        KernelScene kernels(scene, samples, common);
        body(res, kernels.scene);
        res.stats.seconds.surfaceSamples += kernels.seconds;
        AddSingleScattering(scene, common, &res);
        return res;
    });
}

}  // namespace dms::detail


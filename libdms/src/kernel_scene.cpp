// The per-object gather kernels shared by every method (render_common_internal.h, KernelScene).
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <utility>

#include <tbb/parallel_for.h>

#include <dms/gather_kernel.h>

#include "render_common_internal.h"

namespace dms::detail {

KernelScene::KernelScene(const SceneInput &in, const SurfaceSampleSet &samples,
                         const CommonOptions &common)
    : scene(in) {
    if (!common.footprintKernel) {
        // The media themselves, with the kernel geometry (CommonOptions::kernelGeometry).
        media.reserve(in.media.size());
        for (const DiffusionProfile &m : in.media) media.push_back(m.WithGeometry(common.kernelGeometry));
        scene.media = media;
        return;
    }
    StageTimer timer;
    objects.assign(in.objects.begin(), in.objects.end());
    // Footprint kernels: (medium, quantised log2 radius) -> index into media.
    std::map<std::pair<uint32_t, int64_t>, uint32_t> unique;
    std::vector<std::pair<uint32_t, double>> kernels;  // base medium, footprint radius
    std::vector<uint8_t> remapped(objects.size(), 0);
    std::vector<int64_t> footprint(objects.size(), 0);  // quantised radius of remapped objects
    auto kernelOf = [&](uint32_t medium, int64_t q) {
        auto [it, added] = unique.emplace(std::make_pair(medium, q), uint32_t(kernels.size()));
        if (added) kernels.emplace_back(medium, std::exp2(double(q) / 64));
        return it->second;
    };
    for (size_t k = 0; k < objects.size() && k < samples.objects.size(); ++k) {
        const ObjectSampleRange &o = samples.objects[k];
        if (o.count == 0) continue;
        double area = 0;
        for (const SurfaceSample &s : samples.ObjectSamples(uint32_t(k))) area += s.area;
        const double mean = area / o.count;
        if (!(mean > 0) || !std::isfinite(mean)) continue;
        const int64_t q = std::llround(64 * std::log2(std::sqrt(mean / std::numbers::pi)));
        objects[k].medium = kernelOf(objects[k].medium, q);
        footprint[k] = q;
        remapped[k] = 1;
    }
    // Camera samples with their own medium: that medium with their object's footprint.
    bool ownMedia = false;
    for (const CameraSample &c : in.cameraSamples) ownMedia |= c.medium != kObjectMedium;
    if (ownMedia) {
        cameras.assign(in.cameraSamples.begin(), in.cameraSamples.end());
        for (CameraSample &c : cameras)
            if (c.medium != kObjectMedium && c.object < objects.size() && remapped[c.object])
                c.medium = kernelOf(c.medium, footprint[c.object]);
    }
    std::vector<std::optional<DiffusionProfile>> built(kernels.size());
    tbb::parallel_for(size_t(0), kernels.size(), [&](size_t i) {
        built[i] = in.media[kernels[i].first].WithFootprint(float(kernels[i].second),
                                                            common.footprintSwitchTolerance);
    });
    media.reserve(kernels.size());
    for (auto &b : built) media.push_back(std::move(*b));
    // Objects without samples keep their own medium (appended after the kernels).
    std::map<uint32_t, uint32_t> kept;
    for (size_t k = 0; k < objects.size(); ++k) {
        if (remapped[k]) continue;
        const uint32_t m = in.objects[k].medium;
        auto [it, added] = kept.emplace(m, uint32_t(media.size()));
        if (added) media.push_back(in.media[m]);
        objects[k].medium = it->second;
    }
    for (CameraSample &c : cameras) {
        if (c.medium == kObjectMedium || c.object >= objects.size() || remapped[c.object]) continue;
        auto [it, added] = kept.emplace(c.medium, uint32_t(media.size()));
        if (added) media.push_back(in.media[c.medium]);
        c.medium = it->second;
    }
    for (DiffusionProfile &m : media) m = m.WithGeometry(common.kernelGeometry);
    if (ownMedia) scene.cameraSamples = cameras;
    scene.objects = objects;
    scene.media = media;
    seconds = timer.Seconds();
}

}  // namespace dms::detail

namespace dms {

std::vector<DiffusionProfile> GatherKernels(const SceneInput &scene, const SurfaceSampleSet &samples,
                                            const CommonOptions &options) {
    for (const TranslucentObject &o : scene.objects)
        if (o.medium >= scene.media.size())
            throw std::invalid_argument("GatherKernels: object with an unknown medium");
    const detail::KernelScene k(scene, samples, options);
    std::vector<DiffusionProfile> out;
    out.reserve(scene.objects.size());
    for (const TranslucentObject &o : k.scene.objects) out.push_back(k.scene.media[o.medium]);
    return out;
}

}  // namespace dms

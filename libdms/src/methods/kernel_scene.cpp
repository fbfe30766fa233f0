// The per-object gather kernels shared by every method (render_common_internal.h, KernelScene).
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <utility>

#include <tbb/parallel_for.h>

#include <dms/methods/gather_kernel.h>

#include "methods/render_common_internal.h"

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

namespace dms {

KernelPairRange KernelPairRangeOf(Vec3f xo, Vec3f no, const Bounds3f &box, const DirectionCone &normals,
                                  float thickness) {
    KernelPairRange r;
    if (box.IsEmpty() || !IsFinite(xo) || !IsFinite(no) || !IsFinite(box.pMin) || !IsFinite(box.pMax)) return r;
    // Float rounding of the inputs (x_o - x_i, the box, DistanceSquared): an absolute allowance
    // on the scale of the coordinates.
    double scale = 0;
    for (int k = 0; k < 3; ++k)
        scale = std::max({scale, std::abs(double(xo[k])), std::abs(double(box.pMin[k])), std::abs(double(box.pMax[k]))});
    const double tol = 1e-6 * scale;
    const double dist = std::sqrt(double(DistanceSquared(xo, box))) * (1 - 1e-6) - tol;
    r.dist = float(std::max(0.0, dist));
    const double pi = std::numbers::pi;
    if (!(normals.halfAngle >= 0) || !IsFinite(normals.axis)) return r;
    double c[3], e[3], v[3], n[3], ax[3];
    for (int k = 0; k < 3; ++k) {
        c[k] = 0.5 * (double(box.pMin[k]) + double(box.pMax[k]));
        e[k] = 0.5 * (double(box.pMax[k]) - double(box.pMin[k]));
        v[k] = double(xo[k]) - c[k];
        n[k] = no[k];
        ax[k] = normals.axis[k];
    }
    auto dot = [](const double *x, const double *y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
    auto angle = [&](const double *x, const double *y) {  // between x and unit y, in [0, pi]
        const double cx[3] = {x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
        return std::atan2(std::sqrt(dot(cx, cx)), dot(x, y));
    };
    const double axLen = std::sqrt(dot(ax, ax)), nLen = std::sqrt(dot(n, n));
    if (!(axLen > 0) || !(nLen > 0)) return r;
    for (int k = 0; k < 3; ++k) ax[k] /= axLen;
    const double alpha = std::min(double(normals.halfAngle), pi);
    const double eLen = std::sqrt(dot(e, e)), vLen = std::sqrt(dot(v, v));
    // d . n_o = v . n_o - (x_i - c) . n_o, exactly over the box.
    r.pAbs = float((std::abs(dot(v, n)) + std::abs(e[0] * n[0]) + std::abs(e[1] * n[1]) + std::abs(e[2] * n[2])) *
                       (1 + 1e-6) + 2 * tol);
    // n_i . n_o <= cos(angle(axis, n_o) - alpha).
    const double phi = angle(n, ax);
    r.qMax = float(std::min(1.0, std::cos(std::max(0.0, phi - alpha)) * (1 + 1e-6) + 1e-6));
    // d . n_i = v . n_i - (x_i - c) . n_i with the angle of n_i to v in [theta - alpha, theta + alpha],
    // and |(x_i - c) . n_i| <= |(x_i - c) . axis| + |x_i - c| |n_i - axis|.
    const double theta = vLen > 0 ? angle(v, ax) : pi / 2;
    const double lo = vLen * std::cos(std::min(pi, theta + alpha)), hi = vLen * std::cos(std::max(0.0, theta - alpha));
    double eAxis = std::abs(e[0] * ax[0]) + std::abs(e[1] * ax[1]) + std::abs(e[2] * ax[2]);
    if (thickness >= 0) eAxis = std::min(eAxis, double(thickness));
    const double eN = std::min(eLen, eAxis + eLen * 2 * std::sin(alpha / 2));
    const double slack = 1e-6 * (vLen + eLen) + 2 * tol;
    r.hMin = float(lo - eN - slack);
    r.hMax = float(hi + eN + slack);
    return r;
}

}  // namespace dms

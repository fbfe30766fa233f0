// Pass 2 of Dual-Matrix Sampling and the Jensen-Buhler gather (paper Sec. 4.2, Eqs. 4-5).
#include <dms/methods/sc_pass.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <dms/diffusion/profile.h>

#include "methods/gather_traversal.h"
#include "util/progress_internal.h"

namespace dms {

namespace {

/// Relative delta: the priority queue refines the coarse cut to 16x the threshold (Gather's
/// phase 1), the rest is depth-first. Bunny close-up, 100k samples (bench_closeup): pass 2
/// 0.52x the time of the all-heap refinement (slack 1) at the same RMSE/mean to 4 digits
/// (0.3911% / 0.3912%; pass 1's error dominates), slack 4: 0.70x.
constexpr float kEstimateSlack = 16;

struct TreeAccess {
    std::span<const SampleNode> nodes;
    std::span<const GatherNode> gather;  ///< Refit's per-node data, indexed as nodes
    std::span<const SurfaceSample> samples;
    std::span<const RGB> irradiance;
    uint32_t root;
    uint32_t Root() const { return root; }
    bool IsLeaf(uint32_t n) const { return nodes[n].IsLeaf(); }
    uint32_t Child(uint32_t n, int k) const { return k == 0 ? n + 1 : nodes[n].right; }
    const Bounds3f &Bounds(uint32_t n) const { return nodes[n].bounds; }
    float Area(uint32_t n) const { return nodes[n].area; }
    RGB Phi(uint32_t n) const { return gather[n].flux; }
    Vec3f Rep(uint32_t n) const { return gather[n].p; }
    Vec3f RepN(uint32_t n) const { return gather[n].n; }
    float ConeAngle(uint32_t n) const {
        const float c = gather[n].coneCos;
        return c > -1 ? std::acos(c) : std::numbers::pi_v<float>;
    }
    uint32_t Begin(uint32_t n) const { return nodes[n].first; }
    uint32_t End(uint32_t n) const { return nodes[n].first + nodes[n].count; }
    Vec3f SampleP(uint32_t j) const { return samples[j].p; }
    Vec3f SampleN(uint32_t j) const { return samples[j].n; }
    RGB SampleFlux(uint32_t j) const { return irradiance[j] * samples[j].area; }
    std::span<const SymMat3f> spread;  ///< empty: first-order node estimates
    bool HasSpread() const { return !spread.empty(); }
    const SymMat3f &Spread(uint32_t n) const { return spread[n]; }
};

/// Per node, the covariance of its sample positions about its representative P (SampleNode::p),
/// weighted as P is (luminance of E_j A_j, clamped at 0; area where that is 0 throughout the
/// node): the second moments of the second-order node estimate (NodeEstimate). Bottom-up per
/// root in double (the children's weighted means and covariances combined by the parallel-axis
/// rule), serial, so independent of the thread count. Only the nodes of live roots are written.
std::vector<SymMat3f> NodeSpreads(const SampleHierarchy &h, std::span<const SurfaceSample> samples,
                                  std::span<const RGB> irradiance) {
    const auto nodes = h.Nodes();
    std::vector<SymMat3f> out(nodes.size());
    struct Mom {
        double w = 0, wa = 0;        // luminance weight, area weight
        double m[3] = {}, ma[3] = {}; // weighted means
        double c[6] = {}, ca[6] = {}; // weighted covariances about the means
    };
    auto addPoint = [](double &w, double m[3], double c[6], double wi, const double p[3]) {
        // Welford-style update of mean and (unnormalised) scatter
        if (!(wi > 0)) return;
        const double wn = w + wi;
        double dlt[3];
        for (int k = 0; k < 3; ++k) dlt[k] = p[k] - m[k];
        const double f = wi / wn;
        for (int k = 0; k < 3; ++k) m[k] += dlt[k] * f;
        const double g = w * f;  // w wi / wn
        c[0] += g * dlt[0] * dlt[0]; c[1] += g * dlt[0] * dlt[1]; c[2] += g * dlt[0] * dlt[2];
        c[3] += g * dlt[1] * dlt[1]; c[4] += g * dlt[1] * dlt[2]; c[5] += g * dlt[2] * dlt[2];
        w = wn;
    };
    auto merge = [](double &w, double m[3], double c[6], double w2, const double m2[3], const double c2[6]) {
        if (!(w2 > 0)) return;
        const double wn = w + w2;
        double dlt[3];
        for (int k = 0; k < 3; ++k) dlt[k] = m2[k] - m[k];
        const double f = w2 / wn, g = w * f;
        for (int k = 0; k < 3; ++k) m[k] += dlt[k] * f;
        for (int k = 0; k < 6; ++k) c[k] += c2[k];
        c[0] += g * dlt[0] * dlt[0]; c[1] += g * dlt[0] * dlt[1]; c[2] += g * dlt[0] * dlt[2];
        c[3] += g * dlt[1] * dlt[1]; c[4] += g * dlt[1] * dlt[2]; c[5] += g * dlt[2] * dlt[2];
        w = wn;
    };
    auto rec = [&](auto &&self, uint32_t ni) -> Mom {
        const SampleNode &node = nodes[ni];
        Mom a;
        if (node.IsLeaf()) {
            for (uint32_t j = node.first; j < node.first + node.count; ++j) {
                const SurfaceSample &x = samples[j];
                const double p[3] = {x.p.x, x.p.y, x.p.z};
                addPoint(a.w, a.m, a.c, std::max(0.0, double(Luminance(irradiance[j] * x.area))), p);
                addPoint(a.wa, a.ma, a.ca, double(x.area), p);
            }
        } else {
            a = self(self, ni + 1);
            const Mom b = self(self, node.right);
            merge(a.w, a.m, a.c, b.w, b.m, b.c);
            merge(a.wa, a.ma, a.ca, b.wa, b.ma, b.ca);
        }
        // About P: scatter / W + (mean - P)(mean - P)^T.
        const bool lum = a.w > 0;
        const double W = lum ? a.w : a.wa;
        if (W > 0) {
            const double *m = lum ? a.m : a.ma, *c = lum ? a.c : a.ca;
            const Vec3f P = h.Gather(ni).p;
            const double o[3] = {m[0] - P.x, m[1] - P.y, m[2] - P.z};
            SymMat3f &s = out[ni];
            s.xx = float(c[0] / W + o[0] * o[0]);
            s.xy = float(c[1] / W + o[0] * o[1]);
            s.xz = float(c[2] / W + o[0] * o[2]);
            s.yy = float(c[3] / W + o[1] * o[1]);
            s.yz = float(c[4] / W + o[1] * o[2]);
            s.zz = float(c[5] / W + o[2] * o[2]);
        }
        return a;
    };
    for (uint32_t r : h.Roots())
        if (r != SampleHierarchy::kNoNode) rec(rec, r);
    return out;
}

RGB GatherWith(const TreeAccess &t, const DiffusionProfile &profile,
               const detail::RdBoundTable &bound, Vec3f x, Vec3f n, float exitFactor,
               const GatherSettings &s, detail::GatherWork &work, int64_t *visited) {
    if (s.criterion == GatherCriterion::MaxSolidAngle) {
        detail::MsaCriterion c;
        c.maxError = s.threshold;
        return detail::Gather(t, profile, x, n, c, work, visited);
    }
    detail::Eq4Criterion c;
    c.profile = &profile;
    c.bound = &bound;
    c.cone = s.normalCones && profile.Geometry() == KernelGeometry::Oriented;
    c.relativeMode = s.relative;
    c.floor = s.floor;
    c.estimateSlack = kEstimateSlack;
    if (s.relative)
        c.delta = s.threshold;
    else  // bound on radiance = exitFactor * bound on Mo
        c.delta = exitFactor > 0 ? s.threshold / exitFactor : std::numeric_limits<float>::infinity();
    return detail::Gather(t, profile, x, n, c, work, visited);
}

void CheckSizes(const SampleHierarchy &h, std::span<const SurfaceSample> samples,
                std::span<const RGB> irradiance, const char *who) {
    if (samples.size() != h.NumSamples() || irradiance.size() != samples.size())
        throw std::invalid_argument(std::string(who) +
                                    ": samples/irradiance do not match the hierarchy");
    if (!h.IsRefit())
        throw std::invalid_argument(std::string(who) + ": the hierarchy has not been Refit");
}

}  // namespace

RGB GatherIrradiance(const SampleHierarchy &hierarchy, std::span<const SurfaceSample> samples,
                     std::span<const RGB> irradiance, uint32_t root,
                     const DiffusionProfile &profile, Vec3f x, Vec3f n, float exitFactor,
                     const GatherSettings &settings, int64_t *visited) {
    CheckSizes(hierarchy, samples, irradiance, "GatherIrradiance");
    if (root >= hierarchy.Nodes().size()) throw std::invalid_argument("GatherIrradiance: bad root");
    detail::GatherWork work;
    TreeAccess t{hierarchy.Nodes(), hierarchy.GatherNodes(), samples, irradiance, root};
    std::vector<SymMat3f> spread;
    if (settings.secondOrder) {
        spread = NodeSpreads(hierarchy, samples, irradiance);
        t.spread = spread;
    }
    detail::RdBoundTable bound(profile);
    return GatherWith(t, profile, bound, x, n, exitFactor, settings, work, visited);
}

std::vector<RGB> SurfaceToCamera(const SampleHierarchy &hierarchy,
                                 std::span<const SurfaceSample> samples,
                                 std::span<const RGB> irradiance, const SceneInput &scene,
                                 ExitNormalization norm, const GatherSettings &settings,
                                 int64_t *gatherNodes, int64_t *nonfinite,
                                 const ProgressCallback &progress) {
    CheckSizes(hierarchy, samples, irradiance, "SurfaceToCamera");
    if (!(settings.threshold >= 0) || !std::isfinite(settings.threshold))
        throw std::invalid_argument("SurfaceToCamera: threshold must be finite and >= 0");
    if (!(settings.floor >= 0) || !std::isfinite(settings.floor))
        throw std::invalid_argument("SurfaceToCamera: floor must be finite and >= 0");
    const auto cams = scene.cameraSamples;
    for (const CameraSample &c : cams) {
        if (c.object >= scene.objects.size() || c.object >= hierarchy.Roots().size())
            throw std::invalid_argument("SurfaceToCamera: camera sample on an unknown object");
        if (scene.objects[c.object].medium >= scene.media.size())
            throw std::invalid_argument("SurfaceToCamera: object with an unknown medium");
        if (c.medium != kObjectMedium && c.medium >= scene.media.size())
            throw std::invalid_argument("SurfaceToCamera: camera sample with an unknown medium");
    }
    // The Eq. 4 bound table of every medium some camera sample uses (built in parallel).
    std::vector<uint32_t> tableOf(scene.media.size(), UINT32_MAX), used;
    for (const CameraSample &c : cams) {
        uint32_t m = MediumOf(scene, c);
        if (tableOf[m] == UINT32_MAX) {
            tableOf[m] = uint32_t(used.size());
            used.push_back(m);
        }
    }
    std::vector<std::optional<detail::RdBoundTable>> bounds(used.size());
    tbb::parallel_for(size_t(0), used.size(), [&](size_t i) { bounds[i].emplace(scene.media[used[i]]); });
    std::vector<SymMat3f> spread;
    if (settings.secondOrder) spread = NodeSpreads(hierarchy, samples, irradiance);
    std::vector<RGB> out(cams.size());
    std::vector<int64_t> nodes(cams.size(), 0);
    std::vector<uint8_t> bad(cams.size(), 0);
    tbb::enumerable_thread_specific<detail::GatherWork> works;
    detail::ProgressTicker ticker(progress, "rendering", int64_t(cams.size()));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, cams.size(), 64),
                      [&](const tbb::blocked_range<size_t> &br) {
        detail::GatherWork &work = works.local();
        for (size_t i = br.begin(); i != br.end(); ++i) {
            const CameraSample &c = cams[i];
            uint32_t root = hierarchy.Root(c.object);
            if (root == SampleHierarchy::kNoNode) continue;
            const uint32_t medium = MediumOf(scene, c);
            const DiffusionProfile &prof = scene.media[medium];
            float k = ExitFactor(prof, Dot(c.n, c.wo), norm);
            TreeAccess t{hierarchy.Nodes(), hierarchy.GatherNodes(), samples, irradiance, root};
            t.spread = spread;
            RGB mo = GatherWith(t, prof, *bounds[tableOf[medium]], c.p, c.n, k, settings, work, &nodes[i]);
            RGB L = mo * k;
            if (!IsFinite(L)) {
                L = RGB();
                bad[i] = 1;
            }
            out[i] = L;
        }
        ticker.Add(int64_t(br.size()));
    });
    ticker.Finish();
    int64_t n = 0, b = 0;
    for (size_t i = 0; i < cams.size(); ++i) {
        n += nodes[i];
        b += bad[i];
    }
    if (gatherNodes) *gatherNodes += n;
    if (nonfinite) *nonfinite += b;
    return out;
}

}  // namespace dms

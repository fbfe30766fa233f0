// Camera clusters: LightSlice's 6D kd split (Ou & Pellacini 2011; paper Sec. 4.1), split by object first.
#include <dms/sampling/camera_clusters.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <stdexcept>

namespace dms {

bool CameraClusterOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *msg) {
        if (why) *why = msg;
        return false;
    };
    if (count <= 0) return fail("CameraClusterOptions: count must be > 0");
    if (!(normalScale >= 0) || !std::isfinite(normalScale))
        return fail("CameraClusterOptions: normalScale must be finite and >= 0");
    return true;
}

namespace {

using Point6 = std::array<float, 6>;

Point6 Key(const CameraSample &c, float s) {
    return {c.p.x, c.p.y, c.p.z, c.n.x * s, c.n.y * s, c.n.z * s};
}

}  // namespace

CameraClusters BuildCameraClusters(std::span<const CameraSample> samples,
                                   const CameraClusterOptions &options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    CameraClusters out;
    const size_t n = samples.size();
    if (n == 0) return out;
    if (n > UINT32_MAX) throw std::invalid_argument("BuildCameraClusters: too many samples");

    Bounds3f all;
    for (size_t i = 0; i < n; ++i) {
        if (!IsFinite(samples[i].p) || !IsFinite(samples[i].n))
            throw std::invalid_argument("BuildCameraClusters: non-finite camera sample " +
                                        std::to_string(i));
        all.Extend(samples[i].p);
    }
    float s = options.normalScale;
    if (s == 0) {
        Vec3f d = all.Diagonal();
        s = (d.x + d.y + d.z) / 3.f / 8.f;
        if (!(s > 0)) s = 1.f;  // all samples at one point: normals alone decide
    }
    out.normalScale = s;

    // Samples sorted by object (stable: kd split order is then a function of the input order).
    out.order.resize(n);
    for (size_t i = 0; i < n; ++i) out.order[i] = uint32_t(i);
    std::stable_sort(out.order.begin(), out.order.end(), [&](uint32_t a, uint32_t b) {
        return samples[a].object < samples[b].object;
    });
    const size_t maxLeaf = std::max<size_t>(1, (n + size_t(options.count) - 1) / size_t(options.count));

    auto emitLeaf = [&](uint32_t b, uint32_t e) {
        CameraCluster c;
        Vec3f nsum;
        for (uint32_t k = b; k < e; ++k) {
            c.bounds.Extend(samples[out.order[k]].p);
            nsum += samples[out.order[k]].n;
        }
        c.centre = c.bounds.Centroid();
        float len = Length(nsum);
        c.meanNormal = len > 0 ? nsum / len : Vec3f();
        c.object = samples[out.order[b]].object;
        c.begin = b;
        c.end = e;
        out.clusters.push_back(c);
    };

    // Depth-first split with an explicit stack; the right half is pushed first so clusters come
    // out in left-to-right order.
    struct Range { uint32_t b, e; };
    std::vector<Range> stack;
    // Object groups (already contiguous after the sort), processed in object order.
    {
        std::vector<Range> groups;
        uint32_t b = 0;
        for (uint32_t k = 1; k <= n; ++k)
            if (k == n || samples[out.order[k]].object != samples[out.order[b]].object) {
                groups.push_back({b, k});
                b = k;
            }
        for (auto it = groups.rbegin(); it != groups.rend(); ++it) stack.push_back(*it);
    }
    while (!stack.empty()) {
        Range r = stack.back();
        stack.pop_back();
        if (r.e - r.b <= maxLeaf) {
            emitLeaf(r.b, r.e);
            continue;
        }
        Point6 lo, hi;
        lo.fill(std::numeric_limits<float>::max());
        hi.fill(std::numeric_limits<float>::lowest());
        for (uint32_t k = r.b; k < r.e; ++k) {
            Point6 q = Key(samples[out.order[k]], s);
            for (int a = 0; a < 6; ++a) {
                lo[a] = std::min(lo[a], q[a]);
                hi[a] = std::max(hi[a], q[a]);
            }
        }
        int axis = 0;
        for (int a = 1; a < 6; ++a)
            if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
        if (!(hi[axis] > lo[axis])) {  // identical 6D points: cannot be split
            emitLeaf(r.b, r.e);
            continue;
        }
        const float mid = 0.5f * (lo[axis] + hi[axis]);
        auto first = out.order.begin() + r.b, last = out.order.begin() + r.e;
        auto cut = std::stable_partition(first, last, [&](uint32_t i) {
            return Key(samples[i], s)[axis] < mid;
        });
        uint32_t m = uint32_t(cut - out.order.begin());
        if (m == r.b || m == r.e) {  // rounding put everything on one side: median split
            m = r.b + (r.e - r.b) / 2;
            std::nth_element(first, out.order.begin() + m, last, [&](uint32_t a, uint32_t b) {
                float ka = Key(samples[a], s)[axis], kb = Key(samples[b], s)[axis];
                return ka < kb || (ka == kb && a < b);
            });
        }
        stack.push_back({m, r.e});
        stack.push_back({r.b, m});
    }
    return out;
}

}  // namespace dms

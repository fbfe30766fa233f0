// Exact per-sample irradiance from all VPLs (dms/lights/irradiance.h).
#include <dms/lights/irradiance.h>

#include <array>
#include <atomic>
#include <mutex>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <dms/diffusion/profile.h>

namespace dms {

bool IrradianceOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) { if (why) *why = m; return false; };
    if (!(vplClampDistance >= 0) || !std::isfinite(vplClampDistance))
        return fail("IrradianceOptions::vplClampDistance must be >= 0 and finite");
    if (!(rayEpsilon >= 0) || !std::isfinite(rayEpsilon))
        return fail("IrradianceOptions::rayEpsilon must be >= 0 and finite");
    if (raysPerBatch < 1 || raysPerBatch > (1 << 20))
        return fail("IrradianceOptions::raysPerBatch must be in [1, 2^20]");
    return true;
}

namespace {

/// Traces the batched shadow rays of a block of samples and accumulates the unoccluded
/// contributions in light order.
class IrradianceBatch {
  public:
    IrradianceBatch(const Visibility &vis, size_t capacity) : vis_(vis) {
        rays_.reserve(capacity);
        contrib_.reserve(capacity);
        owner_.reserve(capacity);
        occluded_.resize(capacity);
        capacity_ = capacity;
    }
    void Add(const ShadowRay &ray, RGB c, uint32_t owner, std::vector<std::array<double, 3>> &sums) {
        rays_.push_back(ray);
        contrib_.push_back(c);
        owner_.push_back(owner);
        if (rays_.size() == capacity_) Flush(sums);
    }
    void Flush(std::vector<std::array<double, 3>> &sums) {
        if (rays_.empty()) return;
        std::span<uint8_t> occ(occluded_.data(), rays_.size());
        vis_.Occluded(rays_, occ);
        traced_ += int64_t(rays_.size());
        for (size_t i = 0; i < rays_.size(); ++i)
            if (!occ[i])
                for (int c = 0; c < 3; ++c) sums[owner_[i]][c] += contrib_[i][c];
        rays_.clear();
        contrib_.clear();
        owner_.clear();
    }
    int64_t Traced() const { return traced_; }

  private:
    const Visibility &vis_;
    size_t capacity_ = 0;
    std::vector<ShadowRay> rays_;
    std::vector<RGB> contrib_;
    std::vector<uint32_t> owner_;
    std::vector<uint8_t> occluded_;
    int64_t traced_ = 0;
};

}  // namespace

std::vector<RGB> ComputeIrradianceExact(std::span<const SurfaceSample> samples,
                                        std::span<const uint32_t> indices,
                                        std::span<const float> etaPerObject,
                                        std::span<const Vpl> lights, const Visibility &visibility,
                                        const IrradianceOptions &options, int64_t *shadowRays) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    const size_t n = indices.empty() ? samples.size() : indices.size();
    for (size_t i = 0; i < n; ++i) {
        uint32_t s = indices.empty() ? uint32_t(i) : indices[i];
        if (s >= samples.size())
            throw std::invalid_argument("ComputeIrradianceExact: sample index " + std::to_string(s) +
                                        " out of range");
        if (samples[s].object >= etaPerObject.size())
            throw std::invalid_argument("ComputeIrradianceExact: sample " + std::to_string(s) +
                                        " has object " + std::to_string(samples[s].object) +
                                        " without an eta");
    }
    const float clamp2 = options.vplClampDistance * options.vplClampDistance;
    std::vector<RGB> result(n);
    std::atomic<int64_t> rays{0}, done{0};
    std::mutex progressMutex;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t> &r) {
        IrradianceBatch batch(visibility, size_t(options.raysPerBatch));
        std::vector<std::array<double, 3>> sums(r.size(), {0.0, 0.0, 0.0});
        for (size_t i = r.begin(); i < r.end(); ++i) {
            const SurfaceSample &s = samples[indices.empty() ? i : indices[i]];
            const float eta = etaPerObject[s.object];
            for (const Vpl &l : lights) {
                ShadowRay ray;
                RGB e = VplIrradiance(l, s.p, s.n, clamp2, options.rayEpsilon, &ray);
                if (IsBlack(e)) continue;
                e *= EntryTransmittance(eta, Dot(s.n, ray.d));
                batch.Add(ray, e, uint32_t(i - r.begin()), sums);
            }
        }
        batch.Flush(sums);
        for (size_t i = r.begin(); i < r.end(); ++i) {
            const auto &d = sums[i - r.begin()];
            result[i] = RGB(float(d[0]), float(d[1]), float(d[2]));
        }
        rays += batch.Traced();
        int64_t now = done += int64_t(r.size());
        if (options.progress) {
            std::unique_lock lock(progressMutex, std::try_to_lock);
            if (lock.owns_lock()) options.progress("irradiance", now, int64_t(n));
        }
    });
    if (options.progress) options.progress("irradiance", int64_t(n), int64_t(n));
    if (shadowRays) *shadowRays = rays.load();
    return result;
}

}  // namespace dms

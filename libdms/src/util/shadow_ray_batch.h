// Internal: the one batcher of shadow rays. Every place that evaluates entries of the
// Light-to-Surface matrix (or a light's contribution to a shading point) collects its rays here
// and traces them with one Visibility::Occluded call per batch. Not installed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <dms/scene_input.h>

namespace dms::detail {

/// Pending shadow rays, each with the unoccluded value it carries and the slot (a caller's
/// index: a light, a receiver, a shading point) the value belongs to.
template <typename Value>
class ShadowRayBatch {
  public:
    static constexpr size_t kDefaultCapacity = 512;

    /// `capacity` > 0: the number of rays per Occluded call.
    explicit ShadowRayBatch(size_t capacity = kDefaultCapacity) : capacity(capacity) {
        rays.reserve(capacity);
        values.reserve(capacity);
        slots.reserve(capacity);
        occluded.resize(capacity);
    }

    /// Adds a ray; returns true when the batch is full (the caller flushes it).
    bool Add(const ShadowRay &ray, const Value &value, uint32_t slot) {
        rays.push_back(ray);
        values.push_back(value);
        slots.push_back(slot);
        return rays.size() >= capacity;
    }

    /// Traces the pending rays in one call and empties the batch; sink(slot, value) for every
    /// unoccluded ray, in the order they were added. Returns the number of rays traced.
    template <typename Sink>
    int64_t Flush(const Visibility &visibility, Sink &&sink) {
        const size_t n = rays.size();
        if (n == 0) return 0;
        if (occluded.size() < n) occluded.resize(n);
        std::span<uint8_t> occ(occluded.data(), n);
        visibility.Occluded(rays, occ);
        for (size_t k = 0; k < n; ++k)
            if (!occ[k]) sink(slots[k], values[k]);
        rays.clear();
        values.clear();
        slots.clear();
        return int64_t(n);
    }

  private:
    size_t capacity;
    std::vector<ShadowRay> rays;
    std::vector<Value> values;
    std::vector<uint32_t> slots;
    std::vector<uint8_t> occluded;
};

}  // namespace dms::detail

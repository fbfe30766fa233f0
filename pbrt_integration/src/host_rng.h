// host_rng.h (private): counter-based random numbers for the host. A generator is identified by
// (seed, stream, item), so every pixel, photon path or VPL draws the same numbers whatever the
// thread that processes it.
#pragma once

#include <cstdint>

namespace dms::pbrt::detail {

/// SplitMix64 finaliser: a bijective 64-bit mix.
inline uint64_t MixBits(uint64_t v) {
    v ^= v >> 31;
    v *= 0x7fb5d329728ea185ull;
    v ^= v >> 27;
    v *= 0x81dadef4bc2dd44dull;
    v ^= v >> 33;
    return v;
}

/// Streams of the host's randomness (distinct generators for the same item index).
enum class RngStream : uint64_t { Pixel = 1, EnvVpl = 2, AreaVpl = 3, Photon = 4, Scramble = 5 };

class HostRng {
  public:
    HostRng(uint64_t seed, RngStream stream, uint64_t item)
        : state_(MixBits(seed * 0x9e3779b97f4a7c15ull + MixBits(uint64_t(stream) * 0xd1b54a32d192ed03ull + item))) {}
    uint64_t NextU64() {
        state_ += 0x9e3779b97f4a7c15ull;
        return MixBits(state_);
    }
    /// Uniform in [0, 1).
    float Uniform() { return float(NextU64() >> 40) * 0x1p-24f; }

  private:
    uint64_t state_;
};

}  // namespace dms::pbrt::detail

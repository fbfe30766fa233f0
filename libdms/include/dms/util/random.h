// dms/util/random.h: the one 64-bit mixer of libdms and the counter-based generator built on
// it (util: research API, not needed by a host).
//
// The mixer is splitmix64's output function (Steele, Lea & Flood 2014, "Fast splittable
// pseudorandom number generators"): a bijection of 64-bit words whose output bits each depend
// on every input bit. Every random decision in libdms is a pure function of (seed, item,
// stream), so results do not depend on the thread schedule.
#pragma once

#include <cstdint>

namespace dms {

/// splitmix64's increment (2^64 / golden ratio).
inline constexpr uint64_t kGoldenGamma = 0x9e3779b97f4a7c15ull;

/// splitmix64's output function: a bijective 64-bit mix.
constexpr uint64_t MixBits(uint64_t v) {
    v ^= v >> 30;
    v *= 0xbf58476d1ce4e5b9ull;
    v ^= v >> 27;
    v *= 0x94d049bb133111ebull;
    v ^= v >> 31;
    return v;
}

/// A seed derived from `seed` for the purpose numbered `salt`: distinct salts give
/// independent-looking seeds.
constexpr uint64_t MixSeed(uint64_t seed, uint64_t salt) {
    return MixBits(seed + kGoldenGamma * (salt + 1));
}

/// One step of the sequential splitmix64 generator: advances `state` and returns 64 bits.
constexpr uint64_t SplitMix64(uint64_t &state) { return MixBits(state += kGoldenGamma); }

/// A small generator whose stream is a pure function of (seed, item, stream): one per item
/// (sample, pixel, light) makes results independent of the thread that processes the item.
class Rng {
  public:
    constexpr Rng(uint64_t seed, uint64_t item, uint64_t stream)
        : state(MixBits(seed + kGoldenGamma * (MixBits(item) ^ MixBits(stream + 17)))) {}
    /// 64 random bits.
    constexpr uint64_t Next() { return SplitMix64(state); }
    /// Uniform in [0, 1), 53 bits.
    constexpr double Uniform() { return double(Next() >> 11) * 0x1p-53; }
    /// Uniform in [0, 1), 24 bits.
    constexpr float UniformFloat() { return float(Next() >> 40) * 0x1p-24f; }
    /// Uniform integer in [0, n), n > 0.
    constexpr uint32_t UniformInt(uint32_t n) {
        uint32_t k = uint32_t(Uniform() * n);
        return k < n ? k : n - 1;
    }

  private:
    uint64_t state;
};

}  // namespace dms

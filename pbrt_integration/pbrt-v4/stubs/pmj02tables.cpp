// libdms stand-in for pbrt-v4's generated src/pbrt/util/pmj02tables.cpp.
//
// Some snapshots of pbrt-v4 lack this ~20 MB generated table of pmj02bn
// points (Christensen et al. 2018). The libdms script
// scripts/build-pbrt-v4.sh installs this file ONLY when the real one is
// absent, and says so. It does NOT contain pmj02bn points: each of the
// nPMJ02bnSets sets is the 2D Sobol' (0,2)-sequence (van der Corput and
// Sobol's second dimension) with a fixed random digital (XOR) scramble per
// set. These points have the same stratification as pmj02 (every prefix of
// 2^m points is stratified in all elementary intervals) but not its blue-noise
// property, so the "pmj02bn" sampler still converges correctly but its
// images' noise is less well distributed. Other samplers are unaffected.
//
// Filled during static initialization; this file deliberately does not
// include <pbrt/util/pmj02tables.h> (const declaration; the Itanium C++ ABI
// mangles variables by name only).

#include <cstdint>

namespace pbrt {

constexpr int kPMJ02bnSets = 5;         // == nPMJ02bnSets
constexpr int kPMJ02bnSamples = 65536;  // == nPMJ02bnSamples

uint32_t pmj02bnSamples[kPMJ02bnSets][kPMJ02bnSamples][2];

namespace {
uint32_t ReverseBits32(uint32_t v) {
    v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
    v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
    v = ((v >> 4) & 0x0F0F0F0Fu) | ((v & 0x0F0F0F0Fu) << 4);
    v = ((v >> 8) & 0x00FF00FFu) | ((v & 0x00FF00FFu) << 8);
    return (v >> 16) | (v << 16);
}

uint32_t SobolSecondDimension(uint32_t index) {
    uint32_t result = 0, v = 1u << 31;
    for (; index != 0; index >>= 1, v ^= v >> 1)
        if (index & 1)
            result ^= v;
    return result;
}

struct FillPMJ02Stub {
    FillPMJ02Stub() {
        const uint32_t scramble[kPMJ02bnSets][2] = {{0x8f2c1e37u, 0x1b5ad9c4u},
                                                    {0x3e97a2d1u, 0xc4f0365bu},
                                                    {0x6ad5193fu, 0x72b8e0a6u},
                                                    {0xd13c47e9u, 0x0e6f9b52u},
                                                    {0x59a0f7c3u, 0xa7d41e8bu}};
        for (int s = 0; s < kPMJ02bnSets; ++s)
            for (uint32_t i = 0; i < uint32_t(kPMJ02bnSamples); ++i) {
                pmj02bnSamples[s][i][0] = ReverseBits32(i) ^ scramble[s][0];
                pmj02bnSamples[s][i][1] = SobolSecondDimension(i) ^ scramble[s][1];
            }
    }
} fillPMJ02Stub;
}  // namespace

}  // namespace pbrt

// libdms stand-in for pbrt-v4's generated src/pbrt/util/bluenoise.cpp.
//
// Some snapshots of pbrt-v4 lack this ~4.7 MB generated table. The libdms
// script scripts/build-pbrt-v4.sh installs this file ONLY when the real one is
// absent, and says so. It is NOT blue noise: every texel is 0.5, so
//   - 8-bit image output (PNG, TGA, ...) is quantized by plain rounding,
//     without dithering (Image::Write adds -0.5 + BlueNoise() = 0), and
//   - the "pmj02bn" sampler (the only other user) gets a constant
//     Cranley-Patterson offset of 0.5 instead of a per-pixel blue-noise one.
// Every other sampler and all floating-point output (EXR, PFM) are unaffected.
//
// The table is filled during static initialization. This translation unit
// deliberately does not include <pbrt/util/bluenoise.h>, whose declaration is
// const: the Itanium C++ ABI mangles variables by name only, so this
// definition resolves the header's extern declaration.

#include <cstdint>

namespace pbrt {

constexpr int kBlueNoiseResolution = 128;  // == BlueNoiseResolution
constexpr int kNumBlueNoiseTextures = 48;  // == NumBlueNoiseTextures

uint16_t BlueNoiseTextures[kNumBlueNoiseTextures][kBlueNoiseResolution]
                          [kBlueNoiseResolution];

namespace {
struct FillBlueNoiseStub {
    FillBlueNoiseStub() {
        for (int i = 0; i < kNumBlueNoiseTextures; ++i)
            for (int x = 0; x < kBlueNoiseResolution; ++x)
                for (int y = 0; y < kBlueNoiseResolution; ++y)
                    BlueNoiseTextures[i][x][y] = 32768;  // / 65535 = 0.50001
    }
} fillBlueNoiseStub;
}  // namespace

}  // namespace pbrt

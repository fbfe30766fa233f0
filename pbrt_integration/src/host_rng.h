// host_rng.h (private): the streams of the host's randomness. The generator is libdms's
// counter-based dms::Rng (dms/util/random.h, splitmix64): one per (seed, item, stream), so every
// pixel, photon path or VPL draws the same numbers whatever the thread that processes it. The
// host draws floats with Rng::UniformFloat() (24 bits, < 1 after the conversion to float).
#pragma once

#include <cstdint>

#include <dms/util/random.h>

namespace dms::pbrt::detail {

/// Streams of the host's randomness (distinct generators for the same item index). The values
/// carry the tag "Host" in their high bytes, apart from the small stream numbers libdms's
/// methods use with dms::Rng.
enum class RngStream : uint64_t {
    Pixel = 0x486f7374'0001ull,
    EnvVpl = 0x486f7374'0002ull,
    AreaVpl = 0x486f7374'0003ull,
    Photon = 0x486f7374'0004ull,
    CausticPhoton = 0x486f7374'0005ull,
    PhotonBranch = 0x486f7374'0006ull,
};

/// The generator of item `item` of stream `stream`.
inline Rng HostRng(uint64_t seed, RngStream stream, uint64_t item) { return Rng(seed, item, uint64_t(stream)); }

}  // namespace dms::pbrt::detail

// Internal: a tabulated upper bound of the kernel for the pass-2 error bound (Eq. 4), so that a
// gather evaluates the kernel once per accepted node (the estimate K(x - P_C, n_C, n_x)) and
// looks its bound up, from the squared distance (no square root, no logarithm per node).
//
// DiffusionProfile::KernelUpperBound(d) (R_d's bound for the planar kernel, the bound over all
// normals for the oriented one) is non-increasing in d, so its value at the grid point at or
// below d bounds every distance up to the next grid point. The grid is that of the float
// exponent and the top kSubBits mantissa bits of u = d^2 / d0^2: 2^kSubBits points linear in u
// per octave of u (32 per octave of d at kSubBits = 4, every step below 3.2% of d), from d0 =
// 1e-3 of the smallest mean free path; below d0 the bound at 0 is used, beyond the last point
// the last value (still an upper bound of everything farther, and so small there that nothing
// depends on it). Each point's bound is taken at its distance less a relative 1e-6, which covers
// the float rounding of u.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include <dms/diffusion/profile.h>
#include <dms/spectrum.h>

namespace dms::detail {

class RdBoundTable {
  public:
    static constexpr int kSubBits = 4;
    static constexpr int kOctaves = 48;  ///< of u = d^2 / d0^2: d from 1e-3 mfp to ~1.7e4 mfp

    explicit RdBoundTable(const DiffusionProfile &profile) {
        RGB mfp = profile.MeanFreePath();
        float m = std::min({mfp.r, mfp.g, mfp.b});
        const double d0 = m > 0 && std::isfinite(m) ? 1e-3 * double(m) : 1e-30;
        invD0Sq_ = float(1 / (d0 * d0));
        at0_ = profile.KernelUpperBound(0.f);
        values_.resize((size_t(kOctaves) << kSubBits) + 1);
        for (size_t k = 0; k < values_.size(); ++k) {
            const double u = double(std::bit_cast<float>(kOne + (uint32_t(k) << (23 - kSubBits))));
            values_[k] = profile.KernelUpperBound(float(d0 * std::sqrt(u) * (1 - 1e-6)));
        }
        // Keep the table non-increasing whatever the float rounding of the bound did.
        for (size_t k = values_.size() - 1; k > 0; --k) values_[k - 1] = Max(values_[k - 1], values_[k]);
        at0_ = Max(at0_, values_[0]);
    }
    /// An upper bound of the kernel at every distance >= sqrt(d2), d2 >= 0 (per channel).
    RGB AtSquared(float d2) const {
        const float u = d2 * invD0Sq_;
        if (!(u >= 1)) return at0_;  // also NaN
        const size_t k = size_t((std::bit_cast<uint32_t>(u) - kOne) >> (23 - kSubBits));
        return values_[std::min(k, values_.size() - 1)];
    }

  private:
    static constexpr uint32_t kOne = 0x3f800000u;  ///< bits of 1.0f
    float invD0Sq_ = 0;
    RGB at0_;
    std::vector<RGB> values_;
};

}  // namespace dms::detail

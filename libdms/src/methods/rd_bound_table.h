// Internal: a tabulated upper bound of the kernel for the pass-2 error bound (Eq. 4), so that a
// gather evaluates the kernel once per node (the estimate K(x - P_C, n_C, n_x)) and looks its
// bound up.
//
// DiffusionProfile::KernelUpperBound(d) (R_d's bound for the planar kernel, the bound over all
// normals for the oriented one) is non-increasing in d, so its value at the grid point at or
// below d bounds every distance up to the next grid point. The grid is geometric,
// d_k = d0 * 2^(k / kPerOctave) for k in [0, n), from d0 = 1e-3 of the smallest mean free path;
// below d0 the bound at 0 is used, beyond the last point the last value (still an upper bound of
// everything farther, and so small there that nothing depends on it). With 32 points per octave
// the bound is at most R_d(d) / R_d(1.022 d) above the exact one (a few percent within ~10 mean
// free paths).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <dms/diffusion/profile.h>
#include <dms/spectrum.h>

namespace dms::detail {

class RdBoundTable {
  public:
    static constexpr int kPerOctave = 32;
    static constexpr int kOctaves = 24;  ///< 1e-3 mfp .. ~1.7e4 mfp

    explicit RdBoundTable(const DiffusionProfile &profile) {
        RGB mfp = profile.MeanFreePath();
        float m = std::min({mfp.r, mfp.g, mfp.b});
        d0_ = m > 0 && std::isfinite(m) ? 1e-3f * m : 1e-30f;
        invD0_ = 1 / d0_;
        at0_ = profile.KernelUpperBound(0.f);
        values_.resize(size_t(kPerOctave) * kOctaves + 1);
        for (size_t k = 0; k < values_.size(); ++k)
            values_[k] = profile.KernelUpperBound(d0_ * std::exp2(float(k) / kPerOctave));
        // Keep the table non-increasing whatever the float rounding of the bound did.
        for (size_t k = values_.size() - 1; k > 0; --k) values_[k - 1] = Max(values_[k - 1], values_[k]);
        at0_ = Max(at0_, values_[0]);
        dMax_ = d0_ * std::exp2(float(kOctaves));
    }
    /// An upper bound of the kernel at every distance >= d >= 0 (per channel).
    RGB operator()(float d) const {
        if (!(d >= d0_)) return at0_;  // also NaN
        if (d > dMax_) return values_.back();
        // The small offset keeps rounding of log2 from picking the next (smaller) grid value.
        float t = std::log2(d * invD0_) * kPerOctave - 1e-3f;
        size_t k = t > 0 ? std::min(size_t(t), values_.size() - 1) : 0;
        return values_[k];
    }

  private:
    float d0_ = 0, invD0_ = 0, dMax_ = 0;
    RGB at0_;
    std::vector<RGB> values_;
};

}  // namespace dms::detail

// Error metrics over per-sample (or per-pixel) RGB values, shared by the tests and the
// benchmarks.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <dms/spectrum.h>

namespace dms_test {

/// Root-mean-square difference of a against b over every sample and channel.
inline double Rmse(const std::vector<dms::RGB> &a, const std::vector<dms::RGB> &b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) s += double(a[i][c] - b[i][c]) * double(a[i][c] - b[i][c]);
    return std::sqrt(s / double(3 * std::max<size_t>(1, a.size())));
}

/// Mean over every sample and channel.
inline double Mean(const std::vector<dms::RGB> &a) {
    double s = 0;
    for (const dms::RGB &c : a) s += double(c.r) + c.g + c.b;
    return s / double(3 * std::max<size_t>(1, a.size()));
}

/// Rmse(a, b) / Mean(b).
inline double RelativeRmse(const std::vector<dms::RGB> &a, const std::vector<dms::RGB> &b) {
    return Rmse(a, b) / Mean(b);
}

/// Largest |a - b| / max(|b|, 1e-3 * max b) over every sample and channel.
inline double MaxRelDiff(const std::vector<dms::RGB> &a, const std::vector<dms::RGB> &b) {
    double mx = 0, ref = 0;
    for (const dms::RGB &c : b) ref = std::max(ref, double(MaxComponent(c)));
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            double d = std::abs(double(a[i][c]) - b[i][c]);
            double den = std::max(std::abs(double(b[i][c])), 1e-3 * ref);
            mx = std::max(mx, d / den);
        }
    return mx;
}

}  // namespace dms_test

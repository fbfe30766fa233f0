// Internal: the footprint (disk-averaged) gather kernel of DiffusionProfile::WithFootprint.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include <dms/diffusion/profile.h>

namespace dms::detail {

/// K(d) = (1 / (pi a^2)) int_{|u| < a} R(|d e_x - u|) du, tabulated at d = i * step for
/// i = 0..n (step = a / kFootprintStepsPerRadius); used for d < switchDistance = n * step.
struct FootprintData {
    double radius = 0, step = 0, switchDistance = 0;
    int n = 0;
    std::array<std::vector<double>, 3> tableD;
    std::array<std::vector<float>, 3> tableF;
    std::array<double, 3> switchError{};  ///< -M(s) / total per channel (see MakeFootprintData)
    /// Upper bounds for d < switchDistance, by the table index FootprintIndex(d) (0..n):
    /// bound[c][i] = max(table[c][i..n], point bound at the switch), non-increasing in i.
    /// Filled by DiffusionProfile::WithFootprint (they need the point profile's bound).
    std::array<std::vector<double>, 3> boundD;
    std::array<std::vector<float>, 3> boundF;
    float radiusF = 0, stepF = 0, invStepF = 0, switchF = 0;
};

inline constexpr int kFootprintStepsPerRadius = 32;

/// Builds the table from the point kernel `pointRd(channel, r)` (double) and the channels' plane
/// integrals `totals`. The switch is the first grid distance s >= 2a with
/// |M(s)| <= tolerance * total for every channel, M(s) = int_0^s (R - K) 2 pi d dd (the mass
/// the switch removes, since int_0^inf (R - K) = 0); at most 16384 steps.
FootprintData MakeFootprintData(const std::function<double(int, double)> &pointRd,
                                const std::array<double, 3> &totals, double radius,
                                double tolerance);

/// Disk average of one channel at d (0 <= d), by quadrature (the table's entries; also for tests).
double DiskAverage(const std::function<double(double)> &rd, double radius, double d);

/// The first table entry the interpolation at r (0 <= r < switch) uses, as the evaluations below.
inline size_t FootprintIndex(const FootprintData &f, float r) {
    int i = int(r * f.invStepF);
    return size_t(i >= f.n ? f.n - 1 : i);
}
inline size_t FootprintIndex(const FootprintData &f, double r) {
    int i = int(r / f.step);
    return size_t(i >= f.n ? f.n - 1 : i);
}

inline float FootprintRdFloat(const FootprintData &f, int c, float r) {
    const float t = r * f.invStepF;
    int i = int(t);
    if (i >= f.n) i = f.n - 1;
    const float u = t - float(i);
    const float *tab = f.tableF[c].data();
    return tab[i] + u * (tab[i + 1] - tab[i]);
}

inline double FootprintRdDouble(const FootprintData &f, int c, double r) {
    const double t = r / f.step;
    int i = int(t);
    if (i >= f.n) i = f.n - 1;
    const double u = t - double(i);
    const double *tab = f.tableD[c].data();
    return tab[i] + u * (tab[i + 1] - tab[i]);
}

}  // namespace dms::detail

// The footprint (disk-averaged) gather kernel: quadrature and table (profile_footprint.h).
//
// In polar coordinates about the evaluation point, the disk of radius a whose centre is at
// distance d covers, on the circle of radius s, an arc of angle theta(s):
//   theta = 2 pi                                     for s <= a - d,
//   theta = 2 acos((s^2 + d^2 - a^2) / (2 s d))      for |a - d| < s < a + d,  else 0,
// so K(d) = (1 / (pi a^2)) int R(s) s theta(s) ds, a 1D integral. The full-circle part is
// integrated on geometrically shrinking intervals towards s = 0 (fitted profiles may peak
// there), the arc part with s = lo + (hi - lo)(1 - cos t)/2, which removes the square-root
// behaviour of theta at both ends; 8-point Gauss-Legendre on every piece.
#include "diffusion/profile_footprint.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dms::detail {
namespace {

constexpr double kGaussX[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                               -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                               0.7966664774136267,  0.9602898564975363};
constexpr double kGaussW[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                               0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                               0.2223810344533745, 0.1012285362903763};

template <class F> double Gauss8(const F &f, double lo, double hi) {
    const double m = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    double s = 0;
    for (int i = 0; i < 8; ++i) s += kGaussW[i] * f(m + h * kGaussX[i]);
    return s * h;
}

/// int_0^L f, with intervals [L 2^-(k+1), L 2^-k] (k < 40) and [0, L 2^-40].
template <class F> double GeometricFromZero(const F &f, double L) {
    double s = 0, hi = L;
    for (int k = 0; k < 40; ++k) {
        s += Gauss8(f, 0.5 * hi, hi);
        hi *= 0.5;
    }
    return s + Gauss8(f, 0, hi);
}

constexpr int kMaxSteps = 16384;

}  // namespace

double DiskAverage(const std::function<double(double)> &rd, double a, double d) {
    const double pi = std::numbers::pi;
    double sum = 0;
    if (d < a) sum += GeometricFromZero([&](double s) { return 2 * pi * s * rd(s); }, a - d);
    if (d > 0) {
        const double lo = std::abs(a - d), hi = a + d, half = 0.5 * (hi - lo);
        auto arc = [&](double t) {
            const double s = lo + half * (1 - std::cos(t));
            if (!(s > 0)) return 0.0;
            const double c = std::clamp((s * s + d * d - a * a) / (2 * s * d), -1.0, 1.0);
            return rd(s) * s * 2 * std::acos(c) * half * std::sin(t);
        };
        const int m = d < 2 * a ? 16 : 4;
        const double dt = pi / m;
        // The first piece (s near lo, possibly near 0 when d ~ a) geometrically refined.
        sum += GeometricFromZero(arc, dt);
        for (int k = 1; k < m; ++k) sum += Gauss8(arc, k * dt, (k + 1) * dt);
    }
    return std::max(0.0, sum / (pi * a * a));
}

FootprintData MakeFootprintData(const std::function<double(int, double)> &pointRd,
                                const std::array<double, 3> &totals, double radius,
                                double tolerance) {
    FootprintData f;
    f.radius = radius;
    f.step = radius / kFootprintStepsPerRadius;
    const double pi = std::numbers::pi;
    const int minSteps = 2 * kFootprintStepsPerRadius;
    std::array<double, 3> mass{}, prevIntegrand{};
    for (int c = 0; c < 3; ++c) f.tableD[c].reserve(4 * minSteps);
    int i = 0;
    for (;; ++i) {
        const double d = i * f.step;
        bool ok = i >= minSteps;
        for (int c = 0; c < 3; ++c) {
            const double k = DiskAverage([&](double s) { return pointRd(c, s); }, radius, d);
            f.tableD[c].push_back(k);
            const double integrand = (pointRd(c, d) - k) * 2 * pi * d;
            if (i > 0) mass[c] += 0.5 * (prevIntegrand[c] + integrand) * f.step;
            prevIntegrand[c] = integrand;
            if (totals[c] > 0 && !(std::abs(mass[c]) <= tolerance * totals[c])) ok = false;
        }
        if (ok || i >= kMaxSteps) break;
    }
    f.n = i;
    f.switchDistance = i * f.step;
    for (int c = 0; c < 3; ++c) {
        f.switchError[c] = totals[c] > 0 ? -mass[c] / totals[c] : 0.0;
        f.tableF[c].assign(f.tableD[c].begin(), f.tableD[c].end());
    }
    f.radiusF = float(radius);
    f.stepF = float(f.step);
    f.invStepF = float(1 / f.step);
    f.switchF = float(f.switchDistance);
    // r < switchF must index inside the table in float as well.
    while (f.switchF > 0 && double(f.switchF) * (1 / f.step) >= f.n + 0.5)
        f.switchF = std::nextafter(f.switchF, 0.f);
    return f;
}

}  // namespace dms::detail

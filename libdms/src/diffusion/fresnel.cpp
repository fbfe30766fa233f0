// Fresnel reflectance and the Fresnel moments 2C1, 3C2 (d'Eon 2012; d'Eon & Irving 2011).
#include <dms/diffusion/fresnel.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace dms {
namespace {

// ---- Gauss-Legendre rule (nodes by Newton iteration on P_n, computed once) -------------------
constexpr int kGaussOrder = 20;

struct GaussRule {
    std::array<double, kGaussOrder> x{}, w{};  // on [-1, 1]
};

GaussRule MakeGaussRule() {
    GaussRule g;
    const int n = kGaussOrder;
    for (int i = 0; i < n; ++i) {
        double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
        double dp = 1;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1, p1 = z;  // P_0, P_1
            for (int k = 2; k <= n; ++k) {
                double pk = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = pk;
            }
            dp = n * (z * p1 - p0) / (z * z - 1);
            double dz = p1 / dp;
            z -= dz;
            if (std::abs(dz) < 1e-16) break;
        }
        g.x[i] = z;
        g.w[i] = 2 / ((1 - z * z) * dp * dp);
    }
    return g;
}

const GaussRule &Gauss() {
    static const GaussRule rule = MakeGaussRule();
    return rule;
}

template <typename F>
double GaussOnInterval(const F &f, double a, double b) {
    const GaussRule &g = Gauss();
    double c = 0.5 * (a + b), h = 0.5 * (b - a), sum = 0;
    for (int i = 0; i < kGaussOrder; ++i) sum += g.w[i] * f(c + h * g.x[i]);
    return sum * h;
}

/// Adaptive bisection: accept an interval when the 20-point rule agrees with the sum over its
/// halves to tol (absolute); the integrands here are analytic on each interval, so this converges
/// geometrically even near the nearly-singular points at eta -> 1.
template <typename F>
double AdaptiveIntegrate(const F &f, double a, double b, double whole, double tol, int depth) {
    double m = 0.5 * (a + b);
    double left = GaussOnInterval(f, a, m), right = GaussOnInterval(f, m, b);
    if (depth <= 0 || std::abs(left + right - whole) <= tol) return left + right;
    return AdaptiveIntegrate(f, a, m, left, 0.5 * tol, depth - 1) +
           AdaptiveIntegrate(f, m, b, right, 0.5 * tol, depth - 1);
}

template <typename F>
double Integrate(const F &f, double a, double b, double tol) {
    return AdaptiveIntegrate(f, a, b, GaussOnInterval(f, a, b), tol, 40);
}

/// Unpolarized reflectance from the two cosines: light in the medium of index ratio eta = n_i/n_t
/// (n_i on the incident side) at cosine mu, refracted cosine t.
double FrFromCosines(double mu, double t, double eta) {
    double rs = (eta * mu - t) / (eta * mu + t);
    double rp = (mu - eta * t) / (mu + eta * t);
    return 0.5 * (rs * rs + rp * rp);
}

/// Exact internal moments C1, C2 for eta = n_medium/n_outside.
FresnelMoments ExactMoments(double eta) {
    if (eta == 1) return {0, 0};
    constexpr double kTol = 1e-15;
    double c1 = 0, c2 = 0;
    if (eta > 1) {
        // TIR below mu_c: F_r = 1 -> int_0^mu_c mu^n = mu_c^(n+1)/(n+1). Above it substitute the
        // refracted cosine t (mu^2 = mu_c^2 + t^2/eta^2, mu dmu = t dt/eta^2), which removes the
        // square-root singularity at mu_c.
        double invEta2 = 1 / (eta * eta);
        double muc2 = 1 - invEta2, muc = std::sqrt(muc2);
        auto mu = [&](double t) { return std::sqrt(muc2 + t * t * invEta2); };
        auto f1 = [&](double t) {
            double m = mu(t);
            return FrFromCosines(m, t, eta) * t * invEta2;
        };
        auto f2 = [&](double t) {
            double m = mu(t);
            return FrFromCosines(m, t, eta) * m * t * invEta2;
        };
        c1 = muc2 / 2 + Integrate(f1, 0, 1, kTol);
        c2 = muc2 * muc / 3 + Integrate(f2, 0, 1, kTol);
    } else {
        // No TIR: integrate over mu directly; t = sqrt(1 - eta^2 (1 - mu^2)) > 0.
        double eta2 = eta * eta;
        auto t = [&](double m) { return std::sqrt((1 - eta2) + eta2 * m * m); };
        auto f1 = [&](double m) { return FrFromCosines(m, t(m), eta) * m; };
        auto f2 = [&](double m) { return FrFromCosines(m, t(m), eta) * m * m; };
        c1 = Integrate(f1, 0, 1, kTol);
        c2 = Integrate(f2, 0, 1, kTol);
    }
    return {2 * c1, 3 * c2};
}

/// d'Eon & Irving 2011 polynomial fits, eta < 1 and eta >= 1 branches.
FresnelMoments FitMoments(double eta) {
    double e = eta, e2 = e * e, e3 = e2 * e, e4 = e3 * e, e5 = e4 * e;
    if (eta < 1) {
        return {0.919317 - 3.4793 * e + 6.75335 * e2 - 7.80989 * e3 + 4.98554 * e4 - 1.36881 * e5,
                0.828421 - 2.62051 * e + 3.36231 * e2 - 1.95284 * e3 + 0.236494 * e4 +
                    0.145787 * e5};
    }
    return {-9.23372 + 22.2272 * e - 20.9292 * e2 + 10.2291 * e3 - 2.54396 * e4 + 0.254913 * e5,
            -1641.1 + 135.926 / e3 - 656.175 / e2 + 1376.53 / e + 1213.67 * e - 568.556 * e2 +
                164.798 * e3 - 27.0181 * e4 + 1.91826 * e5};
}

/// Thread-safe bounded cache of exact moments, keyed by the bits of eta.
FresnelMoments CachedExactMoments(double eta) {
    static std::mutex mutex;
    static std::unordered_map<std::uint64_t, FresnelMoments> cache;
    const std::uint64_t key = std::bit_cast<std::uint64_t>(eta);
    {
        std::lock_guard<std::mutex> lock(mutex);
        if (auto it = cache.find(key); it != cache.end()) return it->second;
    }
    FresnelMoments m = ExactMoments(eta);  // computed outside the lock (deterministic)
    std::lock_guard<std::mutex> lock(mutex);
    if (cache.size() >= 4096) cache.clear();
    cache.emplace(key, m);
    return m;
}

}  // namespace

double FrDielectric(double cosTheta_i, double eta) {
    if (!(eta > 0)) return std::numeric_limits<double>::quiet_NaN();
    cosTheta_i = std::clamp(cosTheta_i, -1.0, 1.0);
    if (cosTheta_i < 0) {
        eta = 1 / eta;
        cosTheta_i = -cosTheta_i;
    }
    if (eta == 1) return cosTheta_i == 0 ? 1 : 0;  // index matched (grazing: TIR limit)
    double sin2_i = std::max(0.0, 1 - cosTheta_i * cosTheta_i);
    double sin2_t = sin2_i / (eta * eta);
    if (sin2_t >= 1) return 1;
    double cos_t = std::sqrt(1 - sin2_t);
    // n_i = 1, n_t = eta: r_s = (cos_i - eta cos_t)/(cos_i + eta cos_t),
    // r_p = (eta cos_i - cos_t)/(eta cos_i + cos_t).
    double rs = (cosTheta_i - eta * cos_t) / (cosTheta_i + eta * cos_t);
    double rp = (eta * cosTheta_i - cos_t) / (eta * cosTheta_i + cos_t);
    return std::clamp(0.5 * (rs * rs + rp * rp), 0.0, 1.0);
}

double FtDielectric(double cosTheta_i, double eta) { return 1 - FrDielectric(cosTheta_i, eta); }

FresnelMoments ComputeFresnelMoments(double eta, MomentsMode mode) {
    if (!std::isfinite(eta) || !(eta > 0))
        throw std::invalid_argument("ComputeFresnelMoments: eta must be finite and > 0, got " +
                                    std::to_string(eta));
    return mode == MomentsMode::Exact ? CachedExactMoments(eta) : FitMoments(eta);
}

double JensenFdr(double eta) {
    if (eta >= 1) return -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
    return -0.4399 + 0.7099 / eta - 0.3319 / (eta * eta) + 0.0636 / (eta * eta * eta);
}

}  // namespace dms

// inversion.cpp: see inversion.h.
#include "inversion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <ceres/ceres.h>
#include <dms/diffusion/fresnel.h>
#include <dms/diffusion/profile.h>

namespace dms::fit {
namespace {

constexpr double kLogitBound = 60;

/// Better-dipole total diffuse reflectance in optical units as a function of x = logit(alpha')
/// (d'Eon 2012: D = (2 - alpha')/3, sigma_tr = sqrt(3 (1 - alpha') / (2 - alpha')),
/// z_r = 1, z_v - z_r = 4 A D). Templated for Ceres Jets. Also returns 1 - R_d.
template <typename T>
void BetterDipoleTotal(const T &x, const FresnelMoments &m, T *total, T *oneMinusTotal) {
    using std::exp;
    using std::expm1;
    using std::sqrt;
    const T e = exp(-x);
    const T om = e / (1.0 + e);   // 1 - alpha', accurate as alpha' -> 1
    const T ap = 1.0 / (1.0 + e); // alpha'
    const double A = (1 + m.threeC2) / (1 - m.twoC1);
    const double cPhi = (1 - m.twoC1) / 4, cE = (1 - m.threeC2) / 2;
    const T D = (1.0 + om) / 3.0;
    const T sigma_tr = sqrt(3.0 * om / (1.0 + om));
    const T twoZb = 4.0 * A * D;
    const T y = sigma_tr * twoZb;
    // (1 - e^-y)/y, series below 1e-4 (no 0/0 as alpha' -> 1).
    const T g = y < 1e-4 ? 1.0 - y / 2.0 + y * y / 6.0 : -expm1(-y) / y;
    const T er = exp(-sigma_tr);
    *total = 0.5 * ap * ap * ((cPhi / D) * er * twoZb * g + cE * er * (1.0 + exp(-y)));
    *oneMinusTotal = 1.0 - *total;
}

struct LogitResidual {
    FresnelMoments moments;
    double targetLogit;
    template <typename T>
    bool operator()(const T *x, T *residual) const {
        using std::log;
        T total, rest;
        BetterDipoleTotal(x[0], moments, &total, &rest);
        if (!(total > 0.0) || !(rest > 0.0)) return false;  // outside the model's range
        residual[0] = log(total) - log(rest) - targetLogit;
        return true;
    }
};

/// Initial guess: logit of a rough inverse (R_d ~ alpha'^2 at low albedo; 1 - R_d ~ 2.5 u near 1).
double InitialLogit(double albedo) {
    double ap = albedo < 0.5 ? std::sqrt(albedo) : 1 - std::pow((1 - albedo) / 2.5, 2);
    ap = std::clamp(ap, 1e-20, 1 - 1e-20);
    return std::clamp(std::log(ap) - std::log1p(-ap), -kLogitBound + 1, kLogitBound - 1);
}

}  // namespace

InversionResult InvertAppearance(const std::array<double, 3> &albedo,
                                 const std::array<double, 3> &mfp, double eta,
                                 MeanFreePathKind kind) {
    if (!(std::isfinite(eta) && eta > 0)) throw std::invalid_argument("eta must be finite and > 0");
    for (int c = 0; c < 3; ++c) {
        if (!(albedo[c] >= 0 && albedo[c] <= 1))
            throw std::invalid_argument("albedo must be in [0, 1]");
        if (!(std::isfinite(mfp[c]) && mfp[c] > 0))
            throw std::invalid_argument("mean free path must be finite and > 0");
        if (kind == MeanFreePathKind::Diffuse && albedo[c] == 1)
            throw std::invalid_argument(
                "albedo 1 means sigma_a = 0 and an infinite diffuse mean free path; use the "
                "transport mean free path (--mfp-kind transport) or an albedo below 1");
    }
    const FresnelMoments moments = ComputeFresnelMoments(eta, MomentsMode::Exact);
    InversionResult result;
    MediumCoefficientsDouble coeffs;
    coeffs.eta = eta;
    for (int c = 0; c < 3; ++c) {
        InversionChannel &ch = result.channels[c];
        double ap = 0, om = 1;  // alpha', 1 - alpha'
        if (albedo[c] == 0 || albedo[c] == 1) {
            ap = albedo[c];
            om = 1 - albedo[c];
            ch.termination = "EXACT";
        } else {
            double x = InitialLogit(albedo[c]);
            ceres::Problem problem;
            problem.AddResidualBlock(
                new ceres::AutoDiffCostFunction<LogitResidual, 1, 1>(
                    new LogitResidual{moments, std::log(albedo[c]) - std::log1p(-albedo[c])}),
                nullptr, &x);
            problem.SetParameterLowerBound(&x, 0, -kLogitBound);
            problem.SetParameterUpperBound(&x, 0, kLogitBound);
            ceres::Solver::Options options;
            options.linear_solver_type = ceres::DENSE_QR;
            options.max_num_iterations = 200;
            options.function_tolerance = 1e-16;
            options.gradient_tolerance = 1e-20;
            options.parameter_tolerance = 1e-16;
            options.num_threads = 1;
            options.logging_type = ceres::SILENT;
            ceres::Solver::Summary summary;
            ceres::Solve(options, &problem, &summary);
            ch.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
            ch.termination = ceres::TerminationTypeToString(summary.termination_type);
            if (!summary.IsSolutionUsable() || !std::isfinite(x)) {
                result.message = "channel " + std::to_string(c) + ": Ceres found no solution (" +
                                 ch.termination + ")";
                return result;
            }
            const double e = std::exp(-x);
            om = e / (1 + e);
            ap = 1 / (1 + e);
        }
        double sigma_tp = 1 / mfp[c];
        if (kind == MeanFreePathKind::Diffuse) sigma_tp /= std::sqrt(3 * om / (1 + om));
        ch.alphaPrime = ap;
        ch.sigma_a = om * sigma_tp;
        ch.sigma_s_prime = ap * sigma_tp;
        coeffs.sigma_a[c] = ch.sigma_a;
        coeffs.sigma_s_prime[c] = ch.sigma_s_prime;
    }

    // Forward check with the library (the single source of truth for the profile).
    DiffuseInversionOptions lib;
    lib.mfpKind = kind;
    const DiffuseAppearance fwd = DiffuseFromCoefficients(coeffs, lib);
    const MediumCoefficientsDouble bisect = CoefficientsFromDiffuse(albedo, mfp, eta, lib);
    std::ostringstream why;
    why.precision(6);
    for (int c = 0; c < 3; ++c) {
        InversionChannel &ch = result.channels[c];
        ch.albedoForward = fwd.albedo[c];
        ch.mfpForward = fwd.mfp[c];
        const double denom = std::min(albedo[c], 1 - albedo[c]);
        const double diff = std::abs(fwd.albedo[c] - albedo[c]);
        ch.albedoError = denom > 0 ? diff / denom : diff;
        ch.mfpRelError = std::abs(fwd.mfp[c] - mfp[c]) / mfp[c];
        const double st = bisect.sigma_a[c] + bisect.sigma_s_prime[c];
        ch.alphaPrimeBisection = st > 0 ? bisect.sigma_s_prime[c] / st : 0;
        if (!(ch.albedoError <= 1e-8))
            why << " channel " << c << ": forward albedo " << fwd.albedo[c] << " vs target "
                << albedo[c] << ";";
        if (!(ch.mfpRelError <= 1e-10))
            why << " channel " << c << ": forward mfp " << fwd.mfp[c] << " vs target " << mfp[c]
                << ";";
    }
    result.message = why.str();
    result.ok = result.message.empty();
    if (!result.ok) result.message = "forward check failed:" + result.message;
    return result;
}

}  // namespace dms::fit

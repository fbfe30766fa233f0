// pbrt-v4's reflectance/mfp inversion for subsurface materials (see beam_diffusion.h).
#include <dms_pbrt/beam_diffusion.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <utility>

#include <tbb/parallel_for.h>

#include <dms/diffusion/fresnel.h>

namespace dms::pbrt {
namespace {

constexpr int kRhoSamples = 100;
constexpr int kRadiusSamples = 64;
constexpr int kDepthSamples = 100;
constexpr double kInv4Pi = 1.0 / (4.0 * std::numbers::pi);

// -ln(1 - u) / rate: the stratified exponential depth sample.
double ExponentialSample(int i, double rate) {
    double u = (double(i) + 0.5) / double(kDepthSamples);
    return -std::log1p(-u) / rate;
}

double HenyeyGreenstein(double cosTheta, double g) {
    double denom = 1 + g * g + 2 * g * cosTheta;
    return kInv4Pi * (1 - g * g) / (denom * std::sqrt(std::max(denom, 0.0)));
}

void CheckMedium(double g, double eta) {
    if (!(g > -1 && g < 1)) throw std::invalid_argument("beam diffusion: g must be in (-1, 1)");
    if (!(eta > 0) || !std::isfinite(eta)) throw std::invalid_argument("beam diffusion: eta must be positive and finite");
}

}  // namespace

double BeamDiffusionMultiple(double sigma_s, double sigma_a, double g, double eta, double r) {
    const double sps = sigma_s * (1 - g);  // reduced scattering
    const double spt = sigma_a + sps;      // reduced extinction
    if (!(spt > 0)) return 0;
    const double alphaP = sps / spt;
    const double D = (2 * sigma_a + sps) / (3 * spt * spt);  // Grosjean's diffusion coefficient
    const double sigmaTr = std::sqrt(std::max(sigma_a / D, 0.0));
    const FresnelMoments m = ComputeFresnelMoments(eta, MomentsMode::Fit);
    const double c1x2 = m.twoC1, c2x3 = m.threeC2;
    const double ze = -2 * D * (1 + c2x3) / (1 - c1x2);  // extrapolated boundary (negative)
    const double cPhi = 0.25 * (1 - c1x2), cE = 0.5 * (1 - c2x3);
    double sum = 0;
    for (int i = 0; i < kDepthSamples; ++i) {
        const double zr = ExponentialSample(i, spt);
        const double zv = -zr + 2 * ze;
        const double dr = std::sqrt(r * r + zr * zr), dv = std::sqrt(r * r + zv * zv);
        const double er = std::exp(-sigmaTr * dr), ev = std::exp(-sigmaTr * dv);
        const double phi = kInv4Pi / D * (er / dr - ev / dv);
        const double edn = kInv4Pi * (zr * (1 + sigmaTr * dr) * er / (dr * dr * dr) -
                                      zv * (1 + sigmaTr * dv) * ev / (dv * dv * dv));
        const double kappa = 1 - std::exp(-2 * spt * (dr + zr));
        sum += kappa * alphaP * alphaP * (phi * cPhi + edn * cE);
    }
    return sum / kDepthSamples;
}

double BeamDiffusionSingle(double sigma_s, double sigma_a, double g, double eta, double r) {
    const double st = sigma_a + sigma_s;
    if (!(st > 0)) return 0;
    const double rho = sigma_s / st;
    const double tCrit = eta > 1 ? r * std::sqrt(eta * eta - 1) : 0.0;
    double sum = 0;
    for (int i = 0; i < kDepthSamples; ++i) {
        const double t = tCrit + ExponentialSample(i, st);
        const double d = std::sqrt(r * r + t * t);
        const double cosO = t / d;
        // Light leaves the medium: Fresnel transmittance from inside (relative index 1/eta).
        const double T = 1 - FrDielectric(cosO, 1 / eta);
        sum += rho * std::exp(-st * (d + tCrit)) / (d * d) * HenyeyGreenstein(cosO, g) * T * cosO;
    }
    return sum / kDepthSamples;
}

double BeamDiffusionAlbedoTable::EffectiveAlbedoDirect(double rho, double g, double eta) {
    CheckMedium(g, eta);
    auto f = [&](double r) {
        if (r <= 0) return 0.0;
        return 2 * std::numbers::pi * r *
               (BeamDiffusionSingle(rho, 1 - rho, g, eta, r) + BeamDiffusionMultiple(rho, 1 - rho, g, eta, r));
    };
    // pbrt-v4's radius grid; Simpson's rule on 2 sub-intervals of each step.
    double r0 = 0, r1 = 2.5e-3, total = 0;
    for (int i = 1; i < kRadiusSamples; ++i) {
        const int n = 2;
        const double h = (r1 - r0) / n;
        double s = f(r0) + f(r1);
        for (int k = 1; k < n; ++k) s += f(r0 + k * h) * (k % 2 ? 4 : 2);
        total += s * h / 3;
        r0 = r1;
        r1 *= 1.2;
    }
    return total;
}

BeamDiffusionAlbedoTable::BeamDiffusionAlbedoTable(double g, double eta) : g_(g), eta_(eta) {
    CheckMedium(g, eta);
    rho_.resize(kRhoSamples);
    rhoEff_.resize(kRhoSamples);
    for (int i = 0; i < kRhoSamples; ++i)
        rho_[size_t(i)] = (1 - std::exp(-8.0 * i / (kRhoSamples - 1))) / (1 - std::exp(-8.0));
    // Each entry is independent of the others: the same values for any thread count.
    tbb::parallel_for(0, kRhoSamples, [&](int i) {
        rhoEff_[size_t(i)] = EffectiveAlbedoDirect(rho_[size_t(i)], g, eta);
    });
    // Monotone (Fritsch-Carlson) slopes of rhoEff(rho).
    const size_t n = rho_.size();
    std::vector<double> delta(n - 1);
    for (size_t i = 0; i + 1 < n; ++i)
        delta[i] = (rhoEff_[i + 1] - rhoEff_[i]) / (rho_[i + 1] - rho_[i]);
    slope_.assign(n, 0);
    slope_[0] = delta[0];
    slope_[n - 1] = delta[n - 2];
    for (size_t i = 1; i + 1 < n; ++i)
        slope_[i] = delta[i - 1] * delta[i] <= 0 ? 0 : (delta[i - 1] + delta[i]) / 2;
    for (size_t i = 0; i + 1 < n; ++i) {
        if (delta[i] == 0) {
            slope_[i] = slope_[i + 1] = 0;
            continue;
        }
        double a = slope_[i] / delta[i], b = slope_[i + 1] / delta[i];
        double h = a * a + b * b;
        if (h > 9) {
            double tau = 3 / std::sqrt(h);
            slope_[i] = tau * a * delta[i];
            slope_[i + 1] = tau * b * delta[i];
        }
    }
}

double BeamDiffusionAlbedoTable::EffectiveAlbedo(double rho) const {
    rho = std::clamp(rho, 0.0, 1.0);
    size_t i = size_t(std::upper_bound(rho_.begin(), rho_.end(), rho) - rho_.begin());
    i = std::clamp<size_t>(i, 1, rho_.size() - 1) - 1;
    const double h = rho_[i + 1] - rho_[i];
    const double t = (rho - rho_[i]) / h;
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * rhoEff_[i] + (t3 - 2 * t2 + t) * h * slope_[i] +
           (-2 * t3 + 3 * t2) * rhoEff_[i + 1] + (t3 - t2) * h * slope_[i + 1];
}

double BeamDiffusionAlbedoTable::InvertEffectiveAlbedo(double rEff) const {
    if (!(rEff > rhoEff_.front())) return 0;
    if (rEff >= rhoEff_.back()) return 1;
    double lo = 0, hi = 1;
    for (int it = 0; it < 60; ++it) {
        double mid = 0.5 * (lo + hi);
        (EffectiveAlbedo(mid) < rEff ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

const BeamDiffusionAlbedoTable &GetBeamDiffusionAlbedoTable(double g, double eta) {
    static std::mutex mutex;
    static std::map<std::pair<double, double>, std::unique_ptr<BeamDiffusionAlbedoTable>> cache;
    std::lock_guard<std::mutex> lock(mutex);
    auto &slot = cache[{g, eta}];
    if (!slot) slot = std::make_unique<BeamDiffusionAlbedoTable>(g, eta);
    return *slot;
}

SubsurfaceCoefficientsRgb SubsurfaceFromDiffuse(const BeamDiffusionAlbedoTable &table,
                                                const RGB &reflectance, const RGB &mfp) {
    SubsurfaceCoefficientsRgb c;
    for (int k = 0; k < 3; ++k) {
        double l = double(mfp[k]);
        if (!(l > 0) || !std::isfinite(l))
            throw std::invalid_argument("SubsurfaceFromDiffuse: mfp must be positive and finite");
        double rho = table.InvertEffectiveAlbedo(std::clamp(double(reflectance[k]), 0.0, 1.0));
        c.sigma_s[size_t(k)] = rho / l;
        c.sigma_a[size_t(k)] = (1 - rho) / l;
    }
    return c;
}

}  // namespace dms::pbrt

// profile_fit_job.cpp: see profile_fit_job.h.
#include "profile_fit_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include <dms/diffusion/media.h>
#include <dms/version.h>

namespace dms::fit {
namespace {

constexpr const char *kChannel[3] = {"R", "G", "B"};

FittedModel ToFittedModel(FitModel m) {
    switch (m) {
    case FitModel::Burley: return FittedModel::Burley;
    case FitModel::ExpSum: return FittedModel::ExpSum;
    case FitModel::GaussSum: return FittedModel::GaussSum;
    }
    return FittedModel::GaussSum;
}

std::vector<double> LogGrid(double lo, double hi, int n) {
    std::vector<double> v(n);
    for (int j = 0; j < n; ++j) v[j] = lo * std::pow(hi / lo, double(j) / (n - 1));
    return v;
}

std::string Format(const char *fmt, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

std::string List(const std::vector<double> &v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Format("%.6g", v[i]);
    return s + "]";
}

}  // namespace

FitJob FitJobFromArgs(const FitArgs &a) {
    FitJob job;
    const bool haveCoeffs = a.sigmaA || a.sigmaSPrime;
    if (a.medium.has_value() == haveCoeffs)
        throw ArgError("give either --medium NAME or both --sigma-a and --sigma-s-prime");
    job.scale = a.scale.value_or(1.0);
    if (!(job.scale > 0)) throw ArgError("--scale must be > 0");
    if (a.medium) {
        job.medium = *a.medium;
        auto m = FindMeasuredMedium(job.medium);
        if (!m) throw ArgError("unknown medium '" + job.medium + "' (names as in pbrt-v4, e.g. "
                               "Marble, Skin1, 'Regular Milk'; case-sensitive)");
        job.coefficients = ScaleCoefficientsDouble(*m, job.scale);
        job.lengthUnit = job.scale == 1 ? "mm" : "scene (1 unit = " + Format("%.9g", job.scale) +
                                                     " mm)";
    } else {
        if (!a.sigmaA || !a.sigmaSPrime)
            throw ArgError("--sigma-a and --sigma-s-prime must be given together");
        const auto sa = ParseTriple(*a.sigmaA, "--sigma-a");
        const auto ss = ParseTriple(*a.sigmaSPrime, "--sigma-s-prime");
        for (int c = 0; c < 3; ++c) {
            if (sa[c] < 0 || ss[c] < 0) throw ArgError("coefficients must be >= 0");
            job.coefficients.sigma_a[c] = sa[c] * job.scale;
            job.coefficients.sigma_s_prime[c] = ss[c] * job.scale;
        }
        job.coefficients.eta = 1.33;
        job.lengthUnit = "scene";
    }
    if (a.eta) job.coefficients.eta = *a.eta;
    if (!(job.coefficients.eta > 0)) throw ArgError("--eta must be > 0");
    if (!a.model) throw ArgError("--model burley|exp-sum|gauss-sum is required");
    if (!ParseFitModel(*a.model, &job.options.model))
        throw ArgError("--model must be burley, exp-sum or gauss-sum, got '" + *a.model + "'");
    job.options.terms = a.terms.value_or(DefaultTerms(job.options.model));
    if (a.energyRange) {
        const std::vector<double> range = ParseList(*a.energyRange, "--energy-range");
        if (range.size() != 2) throw ArgError("--energy-range must be LO,HI");
        job.options.energyLow = range[0];
        job.options.energyHigh = range[1];
    }
    if (a.maxRelError) job.maxRelError = *a.maxRelError;
    if (a.maxEnergyError) job.maxEnergyError = *a.maxEnergyError;
    if (!(std::isnan(job.maxRelError) || job.maxRelError > 0))
        throw ArgError("--max-rel-error must be > 0");
    if (!(job.maxEnergyError >= 0)) throw ArgError("--max-energy-error must be >= 0");
    std::string why;
    if (!job.options.IsValid(&why)) throw ArgError(why);
    return job;
}

FitJobResult RunFitJob(const FitJob &job) {
    std::string why;
    if (!job.options.IsValid(&why)) throw std::invalid_argument(why);
    const MediumCoefficientsDouble &c = job.coefficients;
    if (!c.IsValid(&why)) throw std::invalid_argument("invalid medium: " + why);
    FitJobResult r;
    r.job = job;
    r.maxRelErrorTolerance = std::isnan(job.maxRelError)
                                 ? DefaultMaxRelErrorTolerance(job.options.model)
                                 : job.maxRelError;
    // The reference in optical units: per channel sigma_t' = 1, alpha' kept.
    MediumCoefficientsDouble optical;
    optical.eta = c.eta;
    for (int i = 0; i < 3; ++i) {
        const double st = c.sigma_a[i] + c.sigma_s_prime[i];
        if (!(st > 0))
            throw std::invalid_argument(std::string("channel ") + kChannel[i] +
                                        ": sigma_a + sigma_s' = 0, there is no medium to fit");
        r.sigma_t_prime[i] = st;
        r.alphaPrime[i] = c.sigma_s_prime[i] / st;
        optical.sigma_a[i] = c.sigma_a[i] / st;
        optical.sigma_s_prime[i] = r.alphaPrime[i];
    }
    const DiffusionProfile ref = DiffusionProfile::Create(ProfileModel::BetterDipole, optical);
    const std::array<double, 3> totals = ref.TotalReflectanceDouble();

    ProfileFile &f = r.file;
    f.model = ToFittedModel(job.options.model);
    f.eta = c.eta;
    f.medium = job.medium;
    f.referenceModel = "better-dipole";
    f.moments = "exact";
    f.lengthUnit = job.lengthUnit;
    f.scale = job.scale;
    f.generator = std::string("dms_fit ") + DMS_VERSION_STRING;
    std::ostringstream fail;
    for (int i = 0; i < 3; ++i) {
        ChannelTarget target{[&ref, i](double rho) { return ref.RdDouble(rho)[i]; }, totals[i]};
        ChannelFit &fit = r.fits[i];
        fit = FitChannel(target, job.options);
        const double st = r.sigma_t_prime[i];
        ProfileFileChannel &ch = f.channels[i];
        ch.weights = fit.weights;
        ch.scales = ScalesToSceneUnits(job.options.model, fit.scales, st);
        ch.meanFreePath = 1 / st;
        ch.sigma_a = c.sigma_a[i];
        ch.sigma_s_prime = c.sigma_s_prime[i];
        ch.referenceTotal = totals[i];
        ch.quality.maxRelError = fit.maxRelError;
        ch.quality.rmsRelError = fit.rmsRelError;
        ch.quality.energyRelError = fit.energyRelError;
        ch.quality.radiusMin = fit.rhoMin / st;
        ch.quality.radiusMax = fit.rhoMax / st;
        ch.quality.iterations = fit.iterations;
        ch.quality.termination = fit.termination;
        if (!fit.usable) {
            fail << " channel " << kChannel[i] << ": no usable fit (" << fit.termination << ");";
            continue;
        }
        if (!(std::abs(fit.energyRelError) <= job.maxEnergyError))
            fail << " channel " << kChannel[i] << ": energy error " << fit.energyRelError
                 << " exceeds " << job.maxEnergyError << ";";
        if (!(fit.maxRelError <= r.maxRelErrorTolerance))
            fail << " channel " << kChannel[i] << ": max relative error " << fit.maxRelError
                 << " exceeds " << r.maxRelErrorTolerance << ";";
    }
    const std::string failures = fail.str();
    if (!failures.empty()) {
        r.message = "fit outside tolerance:" + failures +
                    " (try more --terms, a narrower --energy-range or a looser --max-rel-error)";
        return r;
    }
    if (!f.IsValid(&why)) {
        r.message = "invalid fitted profile: " + why;
        return r;
    }
    // Independent check in scene units through the library's evaluation of the file content.
    const DiffusionProfile fitted = DiffusionProfile::FromFitted(f.Params());
    const DiffusionProfile scene = DiffusionProfile::Create(ProfileModel::BetterDipole, c);
    for (int i = 0; i < 3; ++i) {
        if (r.fits[i].zero) continue;
        double mx = 0;
        for (double rr : LogGrid(f.channels[i].quality.radiusMin, f.channels[i].quality.radiusMax,
                                 job.options.checkRadii)) {
            const double want = scene.RdDouble(rr)[i], got = fitted.RdDouble(rr)[i];
            mx = std::max(mx, want > 0 ? std::abs(got / want - 1) : HUGE_VAL);
        }
        r.libraryMaxRelError[i] = mx;
        if (!(mx <= r.maxRelErrorTolerance))
            fail << " channel " << kChannel[i] << ": library check max relative error " << mx
                 << " exceeds " << r.maxRelErrorTolerance << ";";
    }
    r.message = fail.str();
    r.ok = r.message.empty();
    if (!r.ok) r.message = "fit outside tolerance in scene units:" + r.message;
    return r;
}

std::string DescribeFitJob(const FitJobResult &r) {
    const FitJob &job = r.job;
    std::ostringstream s;
    s << "medium " << (job.medium.empty() ? "(coefficients)" : job.medium) << ", eta "
      << job.coefficients.eta << ", scale " << job.scale << ", length unit " << job.lengthUnit
      << "\nreference: better dipole (exact Fresnel moments); model " << FitModelName(job.options.model)
      << ", " << job.options.terms << " term(s)\nfit radii: " << job.options.radii
      << " log-spaced between the radii enclosing " << job.options.energyLow << " and "
      << job.options.energyHigh << " of each channel's total; errors of r R_d(r) on "
      << job.options.checkRadii << " radii; tolerance: max rel. error " << r.maxRelErrorTolerance
      << ", energy " << job.maxEnergyError << "\n";
    const char *scaleName = job.options.model == FitModel::GaussSum ? "v" : "s";
    for (int i = 0; i < 3; ++i) {
        const ChannelFit &fit = r.fits[i];
        const ProfileFileChannel &ch = r.file.channels[i];
        s << kChannel[i] << ": alpha' " << Format("%.9g", r.alphaPrime[i]) << ", sigma_t' "
          << Format("%.6g", r.sigma_t_prime[i]) << ", total R_d " << Format("%.6g", fit.total);
        if (fit.zero) {
            s << ": R_d = 0 (alpha' = 0), zero weights\n";
            continue;
        }
        s << "\n   w = " << List(ch.weights) << "\n   " << scaleName << " = " << List(ch.scales)
          << (job.options.model == FitModel::GaussSum ? " (variances)" : " (lengths)")
          << "\n   range [" << Format("%.4g", ch.quality.radiusMin) << ", "
          << Format("%.4g", ch.quality.radiusMax) << "]: max rel. error "
          << Format("%.4g", fit.maxRelError) << " (library check "
          << (r.ok ? Format("%.4g", r.libraryMaxRelError[i]) : std::string("n/a")) << "), RMS "
          << Format("%.4g", fit.rmsRelError) << ", energy error "
          << Format("%.3g", fit.energyRelError) << "; " << fit.iterations << " iterations, "
          << fit.termination << "\n";
    }
    return s.str();
}

std::string PlotData(const FitJobResult &r) {
    nlohmann::json j;
    const FitJob &job = r.job;
    j["title"] = (job.medium.empty() ? std::string("coefficients") : job.medium) + ": " +
                 FitModelName(job.options.model) + " (" + std::to_string(job.options.terms) +
                 " terms) vs better dipole, eta " + Format("%.4g", job.coefficients.eta);
    j["length_unit"] = job.lengthUnit;
    const DiffusionProfile scene = DiffusionProfile::Create(ProfileModel::BetterDipole,
                                                            job.coefficients);
    const DiffusionProfile fitted = DiffusionProfile::FromFitted(r.file.Params());
    for (int i = 0; i < 3; ++i) {
        const ProfileFileChannel &ch = r.file.channels[i];
        nlohmann::json cj;
        cj["name"] = kChannel[i];
        cj["range"] = {ch.quality.radiusMin, ch.quality.radiusMax};
        cj["max_rel_error"] = ch.quality.maxRelError;
        cj["energy_rel_error"] = ch.quality.energyRelError;
        if (!r.fits[i].zero) {
            for (double rr : LogGrid(ch.quality.radiusMin / 10, ch.quality.radiusMax * 3, 300)) {
                cj["r"].push_back(rr);
                cj["reference"].push_back(rr * scene.RdDouble(rr)[i]);
                cj["fit"].push_back(rr * fitted.RdDouble(rr)[i]);
            }
        }
        j["channels"].push_back(cj);
    }
    return j.dump();
}

}  // namespace dms::fit

// fitting.cpp: the Ceres problems behind `dms_fit fit` (see fitting.h for the models, the
// objective and the units).
#include "fitting.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include <ceres/ceres.h>

namespace dms::fit {
namespace {

constexpr double kPi = std::numbers::pi;

/// The compact models, templated so that Ceres' Jets can differentiate them. `w` and `s` hold n
/// weights and n scales (lengths or variances, see fitting.h).
template <typename T>
T ModelValue(FitModel model, int n, const T *w, const T *s, double rho) {
    using std::exp;
    T sum = T(0);
    for (int i = 0; i < n; ++i) {
        switch (model) {
        case FitModel::Burley:
            sum += w[i] * (exp(-rho / s[i]) + exp(-rho / (3.0 * s[i]))) / (8.0 * kPi * s[i] * rho);
            break;
        case FitModel::ExpSum:
            sum += w[i] * exp(-rho / s[i]) / (2.0 * kPi * s[i] * s[i]);
            break;
        case FitModel::GaussSum:
            sum += w[i] * exp(-rho * rho / (2.0 * s[i])) / (2.0 * kPi * s[i]);
            break;
        }
    }
    return sum;
}

/// Residuals sqrt(lambda_j) (R_fit(rho_j) / R_ref(rho_j) - 1) for the M fit radii, with point
/// weights lambda_j summing to 1 (uniform: the mean square relative error; Lawson's reweighting
/// moves them toward the minimax fit). The reference is normalised to unit total, so the term
/// weights are q_i^2 / |q|^2 (sum 1).
/// Parameter blocks: [0] log scales (n); [1] q (n, on the unit sphere) when n >= 2.
struct RelativeErrorResidual {
    FitModel model;
    int n;
    const std::vector<double> *rho;
    const std::vector<double> *ref;
    const std::vector<double> *sqrtLambda;

    template <typename T>
    bool operator()(T const *const *p, T *residuals) const {
        using std::exp;
        std::vector<T> w(n), s(n);
        T norm = T(0);
        for (int i = 0; i < n; ++i) {
            s[i] = exp(p[0][i]);
            w[i] = n >= 2 ? p[1][i] * p[1][i] : T(1);
            norm += w[i];
        }
        for (int i = 0; i < n; ++i) w[i] /= norm;
        for (size_t j = 0; j < rho->size(); ++j)
            residuals[j] = (ModelValue(model, n, w.data(), s.data(), (*rho)[j]) / (*ref)[j] - 1.0) *
                           (*sqrtLambda)[j];
        return true;
    }
};

std::vector<double> LogSpaced(double lo, double hi, int count) {
    std::vector<double> v(count);
    for (int j = 0; j < count; ++j)
        v[j] = count == 1 ? lo : lo * std::pow(hi / lo, double(j) / (count - 1));
    return v;
}

/// Cumulative energy on a log grid: rho_k and the integral of 2 pi rho R~ from 0 to rho_k
/// (trapezoid in ln rho; the part below the first node, ~ pi rho_0^2 R(0), is added).
struct EnergyTable {
    std::vector<double> rho, cumulative;
};

EnergyTable BuildEnergyTable(const ChannelTarget &target) {
    constexpr int kNodes = 4001;
    EnergyTable t;
    t.rho = LogSpaced(1e-8, 1e9, kNodes);
    t.cumulative.resize(kNodes);
    const double h = std::log(t.rho[1] / t.rho[0]);
    double prev = 2 * kPi * t.rho[0] * t.rho[0] * target.Rd(t.rho[0]);
    t.cumulative[0] = 0.5 * prev;
    for (int k = 1; k < kNodes; ++k) {
        double f = 2 * kPi * t.rho[k] * t.rho[k] * target.Rd(t.rho[k]);
        if (!std::isfinite(f)) f = 0;
        t.cumulative[k] = t.cumulative[k - 1] + 0.5 * h * (prev + f);
        prev = f;
    }
    return t;
}

double RadiusAt(const EnergyTable &t, double energy) {
    const auto &c = t.cumulative;
    if (energy <= c.front()) return t.rho.front();
    auto it = std::lower_bound(c.begin(), c.end(), energy);
    if (it == c.end()) return t.rho.back();
    size_t k = size_t(it - c.begin());
    double a = (energy - c[k - 1]) / std::max(c[k] - c[k - 1], 1e-300);
    return t.rho[k - 1] * std::pow(t.rho[k] / t.rho[k - 1], a);
}

struct Solve {
    std::vector<double> logScales, q;
    double cost = 0;
    int iterations = 0;
    std::string termination;
    bool usable = false;
};

/// One Ceres solve from `start` (log scales and q), point weights sqrtLambda^2.
Solve SolveFrom(FitModel model, int n, const Solve &start, const std::vector<double> &rho,
                const std::vector<double> &ref, const std::vector<double> &sqrtLambda,
                double logLo, double logHi, int maxIterations) {
    Solve out;
    out.logScales = start.logScales;
    out.q = start.q;

    // The Problem owns the cost function and the manifold (default ownership).
    ceres::Problem problem;
    auto *cost = new ceres::DynamicAutoDiffCostFunction<RelativeErrorResidual, 4>(
        new RelativeErrorResidual{model, n, &rho, &ref, &sqrtLambda});
    cost->AddParameterBlock(n);
    if (n >= 2) cost->AddParameterBlock(n);
    cost->SetNumResiduals(int(rho.size()));
    std::vector<double *> blocks{out.logScales.data()};
    if (n >= 2) blocks.push_back(out.q.data());
    problem.AddResidualBlock(cost, nullptr, blocks);
    for (int i = 0; i < n; ++i) {
        problem.SetParameterLowerBound(out.logScales.data(), i, logLo);
        problem.SetParameterUpperBound(out.logScales.data(), i, logHi);
    }
    if (n >= 2) problem.SetManifold(out.q.data(), new ceres::SphereManifold<ceres::DYNAMIC>(n));

    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = maxIterations;
    options.function_tolerance = 1e-12;
    options.gradient_tolerance = 1e-14;
    options.parameter_tolerance = 1e-12;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);

    out.cost = summary.final_cost;
    out.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
    out.termination = ceres::TerminationTypeToString(summary.termination_type);
    out.usable = summary.IsSolutionUsable() && std::isfinite(out.cost);
    for (double v : out.logScales) out.usable = out.usable && std::isfinite(v);
    for (double v : out.q) out.usable = out.usable && std::isfinite(v);
    return out;
}

/// The unit-total term weights q_i^2/|q|^2 (1 for a single term) and the scales of a solve.
void TermsOf(const Solve &s, int n, std::vector<double> *w, std::vector<double> *sc) {
    double qq = 0;
    for (double v : s.q) qq += v * v;
    w->resize(n);
    sc->resize(n);
    for (int i = 0; i < n; ++i) {
        (*sc)[i] = std::exp(s.logScales[i]);
        (*w)[i] = n >= 2 ? s.q[i] * s.q[i] / qq : 1.0;
    }
}

/// Start k of `starts`: scales spread geometrically over the fit range, the spread varied per
/// start. Lengths for exp-sum/Burley, variances (squared lengths) for gauss-sum.
std::vector<double> InitialLogScales(FitModel model, int n, double rhoLo, double rhoHi, int k) {
    static constexpr double kSpread[][2] = {{1.0, 0.3}, {0.5, 0.1}, {2.0, 1.0}, {0.3, 0.03}};
    const double lo = std::log(rhoLo * kSpread[k % 4][0]);
    const double hi = std::log(rhoHi * kSpread[k % 4][1]);
    std::vector<double> ls(n);
    for (int i = 0; i < n; ++i) {
        double t = n == 1 ? 0.5 : double(i) / (n - 1);
        if (model == FitModel::Burley) t = 0.5;
        ls[i] = lo + t * (hi - lo);
        if (model == FitModel::GaussSum) ls[i] *= 2;  // variance = length^2
    }
    if (model == FitModel::Burley && k > 0) ls[0] += (k % 2 ? 1.0 : -1.0);
    return ls;
}

}  // namespace

const char *FitModelName(FitModel m) {
    switch (m) {
    case FitModel::Burley: return "burley";
    case FitModel::ExpSum: return "exp-sum";
    case FitModel::GaussSum: return "gauss-sum";
    }
    return "?";
}

bool ParseFitModel(const std::string &name, FitModel *model) {
    for (FitModel m : {FitModel::Burley, FitModel::ExpSum, FitModel::GaussSum})
        if (name == FitModelName(m)) {
            *model = m;
            return true;
        }
    return false;
}

bool FitOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *msg) {
        if (why) *why = msg;
        return false;
    };
    if (model == FitModel::Burley && terms != 1) return fail("the burley model has exactly 1 term");
    if (terms < 1 || terms > 8) return fail("--terms must be between 1 and 8");
    if (!(energyLow > 0 && energyLow < energyHigh && energyHigh < 1))
        return fail("the energy range must satisfy 0 < low < high < 1");
    if (radii < 8 || radii > 100000) return fail("radii must be in [8, 100000]");
    if (checkRadii < 8 || checkRadii > 1000000) return fail("checkRadii must be in [8, 1e6]");
    if (maxIterations < 1 || maxRoundIterations < 1) return fail("iteration limits must be >= 1");
    if (starts < 1 || starts > 4) return fail("starts must be in [1, 4]");
    if (minimaxRounds < 0 || minimaxRounds > 100) return fail("minimaxRounds must be in [0, 100]");
    return true;
}

double EvaluateModel(FitModel model, const std::vector<double> &weights,
                     const std::vector<double> &scales, double rho) {
    int n = int(std::min(weights.size(), scales.size()));
    return ModelValue(model, n, weights.data(), scales.data(), rho);
}

double EnclosingRadius(const ChannelTarget &target, double fraction) {
    return RadiusAt(BuildEnergyTable(target), fraction * target.total);
}

std::vector<double> ScalesToSceneUnits(FitModel model, const std::vector<double> &scales,
                                       double sigma_t_prime) {
    std::vector<double> out(scales);
    double f = model == FitModel::GaussSum ? sigma_t_prime * sigma_t_prime : sigma_t_prime;
    for (double &s : out) s /= f;
    return out;
}

double DefaultMaxRelErrorTolerance(FitModel model) {
    switch (model) {
    case FitModel::GaussSum: return 0.05;
    case FitModel::ExpSum: return 0.25;
    case FitModel::Burley: return 20;
    }
    return 0.05;
}

int DefaultTerms(FitModel model) {
    switch (model) {
    case FitModel::GaussSum: return 8;
    case FitModel::ExpSum: return 6;
    case FitModel::Burley: return 1;
    }
    return 1;
}

namespace {

/// The fit radii and the model's log-scale bounds.
struct FitProblem {
    FitModel model;
    int n;
    std::vector<double> rho, ref;  ///< radii, R_d(rho) / total
    double logLo, logHi;
};

/// The best of options.starts least-squares solves from spread initial scales (equal weights);
/// not usable if none was (its termination: the last one's).
Solve MultiStart(const FitProblem &pb, const ChannelFit &fit, const FitOptions &options) {
    std::vector<double> sqrtLambda(pb.rho.size(), 1 / std::sqrt(double(pb.rho.size())));
    Solve best;
    best.cost = HUGE_VAL;
    best.termination = "NO_USABLE_SOLUTION";
    std::string lastTermination = best.termination;
    for (int k = 0; k < options.starts; ++k) {
        Solve start;
        start.logScales = InitialLogScales(pb.model, pb.n, fit.rhoMin, fit.rhoMax, k);
        for (double &v : start.logScales) v = std::clamp(v, pb.logLo, pb.logHi);
        start.q.assign(pb.n, 1 / std::sqrt(double(pb.n)));
        Solve s = SolveFrom(pb.model, pb.n, start, pb.rho, pb.ref, sqrtLambda, pb.logLo, pb.logHi,
                            options.maxIterations);
        lastTermination = s.termination;
        if (s.usable && s.cost < best.cost) best = s;
    }
    if (!best.usable) best.termination = lastTermination;
    return best;
}

/// Lawson's iteratively reweighted least squares toward the minimax fit (lambda_j *= |e_j|),
/// from the least-squares solution `best`: the iterate with the smallest max error on the fit
/// radii, with the total iterations and the least-squares termination.
Solve MinimaxRefine(const FitProblem &pb, Solve best, const FitOptions &options) {
    std::vector<double> w, sc;
    auto maxError = [&](const Solve &s) {
        double mx = 0;
        TermsOf(s, pb.n, &w, &sc);
        for (size_t j = 0; j < pb.rho.size(); ++j)
            mx = std::max(mx, std::abs(EvaluateModel(pb.model, w, sc, pb.rho[j]) / pb.ref[j] - 1));
        return mx;
    };
    double bestMax = maxError(best);
    int totalIterations = best.iterations;
    const std::string leastSquaresTermination = best.termination;
    Solve current = best;
    std::vector<double> lambda(pb.rho.size(), 1 / double(pb.rho.size())), sqrtLambda(pb.rho.size());
    for (int round = 0; round < options.minimaxRounds; ++round) {
        double sum = 0;
        TermsOf(current, pb.n, &w, &sc);
        for (size_t j = 0; j < pb.rho.size(); ++j) {
            lambda[j] *= std::abs(EvaluateModel(pb.model, w, sc, pb.rho[j]) / pb.ref[j] - 1) + 1e-12;
            sum += lambda[j];
        }
        for (size_t j = 0; j < pb.rho.size(); ++j) {
            lambda[j] = std::max(lambda[j] / sum, 1e-6 / double(pb.rho.size()));
            sqrtLambda[j] = std::sqrt(lambda[j]);
        }
        Solve s = SolveFrom(pb.model, pb.n, current, pb.rho, pb.ref, sqrtLambda, pb.logLo, pb.logHi,
                            options.maxRoundIterations);
        if (!s.usable) break;
        totalIterations += s.iterations;
        current = s;
        const double mx = maxError(s);
        if (mx < bestMax) {
            bestMax = mx;
            best = s;
        }
    }
    best.iterations = totalIterations;
    best.termination = leastSquaresTermination;
    return best;
}

/// The solution's terms into *fit, sorted by scale (weights from q, summing to the total).
void StoreTerms(const Solve &best, int n, double total, ChannelFit *fit) {
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return best.logScales[a] < best.logScales[b]; });
    double qq = 0;
    for (double v : best.q) qq += v * v;
    for (int i : order) {
        fit->scales.push_back(std::exp(best.logScales[i]));
        fit->weights.push_back(n >= 2 ? total * best.q[i] * best.q[i] / qq : total);
    }
    fit->iterations = best.iterations;
    fit->termination = best.termination;
}

/// The fit's quality, measured on a denser grid than the fit's.
void MeasureQuality(const ChannelTarget &target, const FitOptions &options, ChannelFit *fit) {
    double sumW = std::accumulate(fit->weights.begin(), fit->weights.end(), 0.0);
    fit->energyRelError = sumW / target.total - 1;
    double sq = 0, mx = 0;
    std::vector<double> check = LogSpaced(fit->rhoMin, fit->rhoMax, options.checkRadii);
    for (double r : check) {
        double e = EvaluateModel(options.model, fit->weights, fit->scales, r) / target.Rd(r) - 1;
        sq += e * e;
        mx = std::max(mx, std::abs(e));
    }
    fit->maxRelError = mx;
    fit->rmsRelError = std::sqrt(sq / double(check.size()));
    fit->usable = std::isfinite(fit->maxRelError) && std::isfinite(fit->rmsRelError) &&
                  std::isfinite(fit->energyRelError);
}

}  // namespace

ChannelFit FitChannel(const ChannelTarget &target, const FitOptions &options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument("FitChannel: " + why);
    if (!target.Rd) throw std::invalid_argument("FitChannel: the target has no profile");
    if (!std::isfinite(target.total) || target.total < 0 || target.total > 1 + 1e-9)
        throw std::invalid_argument("FitChannel: the target's total diffuse reflectance " +
                                    std::to_string(target.total) + " is not in [0, 1]");
    const int n = options.terms;
    ChannelFit fit;
    fit.total = target.total;
    if (target.total == 0) {  // alpha' = 0: R_d == 0, represented exactly by zero weights
        fit.weights.assign(n, 0.0);
        fit.scales = LogSpaced(1, 1, n);
        fit.zero = fit.usable = true;
        fit.termination = "ZERO_PROFILE";
        return fit;
    }

    EnergyTable table = BuildEnergyTable(target);
    fit.numericTotalRelError = table.cumulative.back() / target.total - 1;
    fit.rhoMin = RadiusAt(table, options.energyLow * target.total);
    fit.rhoMax = RadiusAt(table, options.energyHigh * target.total);
    if (!(fit.rhoMin > 0 && fit.rhoMax > fit.rhoMin && std::isfinite(fit.rhoMax))) {
        fit.termination = "NO_FIT_RANGE";
        return fit;
    }
    FitProblem pb{options.model, n, LogSpaced(fit.rhoMin, fit.rhoMax, options.radii), {}, 0, 0};
    pb.ref.resize(pb.rho.size());
    for (size_t j = 0; j < pb.rho.size(); ++j) {
        pb.ref[j] = target.Rd(pb.rho[j]) / target.total;
        if (!(pb.ref[j] > 0 && std::isfinite(pb.ref[j]))) {
            fit.termination = "REFERENCE_NOT_POSITIVE";
            return fit;
        }
    }
    pb.logLo = std::log(fit.rhoMin * 1e-2);
    pb.logHi = std::log(fit.rhoMax * 1e2);
    if (pb.model == FitModel::GaussSum) pb.logLo *= 2, pb.logHi *= 2;  // variances: squared lengths

    Solve best = MultiStart(pb, fit, options);
    if (!best.usable) {
        fit.termination = best.termination;
        return fit;
    }
    StoreTerms(MinimaxRefine(pb, best, options), n, target.total, &fit);
    MeasureQuality(target, options, &fit);
    return fit;
}

}  // namespace dms::fit

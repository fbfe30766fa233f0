// fitting.h: fits a compact radial profile (Christensen-Burley, a sum of exponentials or a sum of
// Gaussians) to one channel of a reference diffusion profile, with Ceres. Ceres stays inside
// fitting.cpp; this header is standard library only.
//
// Everything here is in OPTICAL UNITS (docs/profile_format.md): radii rho = sigma_t' r, profiles
// R~(rho) = R_d(r) / sigma_t'^2. For both dipoles R_d depends on (sigma_a, sigma_s') only through
// sigma_t'^2 R~(sigma_t' r; alpha', eta), so one fit per (alpha', eta) serves every mean free path.
// Convert a fit back to scene units with ToSceneUnits (scales / sigma_t' or / sigma_t'^2).
//
// Models (per channel; each term integrates to its weight over the plane, so the total diffuse
// reflectance is the sum of the weights):
//   Burley   R(rho) = A (e^{-rho/d} + e^{-rho/(3d)}) / (8 pi d rho)     weights {A}, scales {d}
//   ExpSum   R(rho) = sum_i w_i e^{-rho/s_i} / (2 pi s_i^2)             scales = lengths s_i
//   GaussSum R(rho) = sum_i w_i e^{-rho^2/(2 v_i)} / (2 pi v_i)         scales = variances v_i
//
// Objective: the relative error of rho R(rho) (= relative error of R) at log-spaced radii
// spanning the profile's energy, from the radius that encloses FitOptions::energyLow of the total
// diffuse reflectance to the one that encloses energyHigh: first its mean square (from several
// starts), then a few rounds of Lawson's reweighting toward the smallest max error. The total is kept exactly: the weights
// are w_i = total * q_i^2 with q on the unit sphere (a Ceres SphereManifold), so sum w_i = total
// and w_i >= 0 by construction; Burley's A and a single term's weight are fixed to the total.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace dms::fit {

enum class FitModel { Burley, ExpSum, GaussSum };

/// "burley", "exp-sum", "gauss-sum" (the names used by the CLI and the profile files).
const char *FitModelName(FitModel m);
/// Parses a FitModelName; returns false for anything else.
bool ParseFitModel(const std::string &name, FitModel *model);

/// One channel of the reference profile, in optical units.
struct ChannelTarget {
    /// R~(rho) for rho >= 0 (optical units). Must be finite, >= 0 and non-increasing.
    std::function<double(double rho)> Rd;
    /// The closed-form total diffuse reflectance, integral of 2 pi rho R~(rho) over [0, inf).
    double total = 0;
};

struct FitOptions {
    FitModel model = FitModel::GaussSum;  ///< compact model to fit
    int terms = 4;                ///< number of exponentials/Gaussians, 1..8 (Burley: must be 1)
    double energyLow = 1e-3;      ///< fit range starts where this fraction of the total is enclosed
    double energyHigh = 0.999;    ///< ... and ends where this fraction is enclosed
    int radii = 160;              ///< log-spaced fit radii over that range
    int checkRadii = 641;         ///< log-spaced radii of the quality check (denser than the fit)
    int maxIterations = 1000;     ///< Ceres iteration limit per solve
    int starts = 3;               ///< initial guesses tried (the best fit is kept)
    int minimaxRounds = 10;       ///< Lawson reweighting rounds after the least-squares fit
    int maxRoundIterations = 100; ///< Ceres iteration limit of each reweighting round
    bool IsValid(std::string *why) const;
};

/// One fitted channel, optical units, with its quality measured after solving.
struct ChannelFit {
    std::vector<double> weights;  ///< w_i (Burley: {A}); sum = the target total
    std::vector<double> scales;   ///< s_i (exp-sum, Burley d) or v_i (gauss-sum), increasing
    double total = 0;             ///< the target's total diffuse reflectance
    double rhoMin = 0, rhoMax = 0;  ///< the fitted radius range (optical units)
    double maxRelError = 0;       ///< max |rho R_fit / (rho R_ref) - 1| on the check radii
    double rmsRelError = 0;       ///< RMS of the same over the (log-spaced) check radii
    double energyRelError = 0;    ///< (sum w_i - total) / total (0 if total == 0)
    double numericTotalRelError = 0;  ///< quadrature of the target vs its closed-form total
    int iterations = 0;           ///< Ceres iterations: best start plus the reweighting rounds
    std::string termination;      ///< Ceres termination type of the least-squares solve
                                  ///< ("CONVERGENCE", ...); the rounds are capped, not converged
    bool usable = false;          ///< Ceres reported a usable solution and everything is finite
    bool zero = false;            ///< the target is identically 0 (alpha' = 0): exact, no solve
};

/// Fits one channel. Throws std::invalid_argument for invalid options or a target with a
/// negative or non-finite total. Never returns NaN: a non-finite intermediate makes the fit
/// unusable (usable = false) instead. Deterministic (single-threaded Ceres).
ChannelFit FitChannel(const ChannelTarget &target, const FitOptions &options);

/// Evaluates the model at rho (optical units, or any consistent units): see the formulas above.
double EvaluateModel(FitModel model, const std::vector<double> &weights,
                     const std::vector<double> &scales, double rho);

/// The radius (optical units) that encloses `fraction` of the target's energy, by quadrature of
/// 2 pi rho R~ on a log grid from 1e-8 to 1e9 normalised by the closed-form total.
double EnclosingRadius(const ChannelTarget &target, double fraction);

/// Converts optical-unit scales to scene units for a channel with extinction sigma_t':
/// lengths (exp-sum, Burley) divide by sigma_t', variances (gauss-sum) by sigma_t'^2.
std::vector<double> ScalesToSceneUnits(FitModel model, const std::vector<double> &scales,
                                       double sigma_t_prime);

/// Default acceptance threshold on maxRelError for a model, stated in --help and the docs:
/// gauss-sum 0.05; exp-sum 0.25 (positive exponentials are convex, so they cannot follow the
/// dipole's flat core: measured floor ~7% at high albedo, ~20% at low albedo); burley 20 (its 1/r
/// core against the finite dipole makes the max error meaningless; this only catches broken
/// solves - judge Burley by its RMS error and energy).
double DefaultMaxRelErrorTolerance(FitModel model);
/// Default number of terms: gauss-sum 8, exp-sum 6 (more terms do not lower its floor), burley 1.
int DefaultTerms(FitModel model);

}  // namespace dms::fit

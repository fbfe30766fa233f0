// Internal: evaluation data of fitted compact profiles (Burley, exp-sum, gauss-sum).
#pragma once

#include <array>
#include <vector>

#include <dms/diffusion/profile.h>

namespace dms::detail {

/// One channel of a fitted profile, with per-term constants for fast evaluation.
/// ExpSum term: coef * exp(-r * rate);  GaussSum term: coef * exp(-r^2 * rate);
/// Burley: coef * (exp(-r rate) + exp(-r rate / 3)) / max(r, rMin).
struct FittedChannelData {
    std::vector<double> coef, rate;   // double constants
    std::vector<float> coefF, rateF;  // float copies
    double rMin = 0;                  // Burley clamp radius 1e-2 d
    bool floatSafe = false;           // float copies finite and normal
    bool monotone = true;             // all weights >= 0 (each term is non-increasing)
    double total = 0;                 // sum of weights
    double tailLength = 0;            // largest length scale with nonzero weight
    // Suffix-max bound table (only when !monotone): grid[0] = 0 < grid[1] < ... < grid[K];
    // suffix[k] >= R(r) for all r >= grid[k].
    std::vector<double> grid, suffix;
};

struct FittedData {
    FittedProfileParams params;
    std::array<FittedChannelData, 3> ch;
};

/// Builds the evaluation data (params must be valid).
FittedData MakeFittedData(const FittedProfileParams &p);
double FittedRdDouble(const FittedData &f, int c, double r);
float FittedRdFloat(const FittedData &f, int c, float r);
/// Rigorous upper bound of R over r >= d (double).
double FittedUpperBound(const FittedData &f, int c, double d);

}  // namespace dms::detail

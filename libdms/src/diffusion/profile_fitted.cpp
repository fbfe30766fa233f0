// Fitted compact profiles (Christensen-Burley, sums of exponentials, sums of Gaussians):
// validation, evaluation and a rigorous upper bound for non-monotone fits (Christensen & Burley 2015; d'Eon & Luebke 2007).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "diffusion/profile_fitted.h"

namespace dms {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kBurleyClamp = 1e-2;  // r >= 1e-2 d
constexpr float kFloatMaxExponent = 40.f;
constexpr float kFloatMinAccurate = 1e-30f;  // float results below are redone in double
constexpr int kBoundGridSize = 192;

/// Length scale of a term (for grids and the tail length): s, sqrt(v) or d.
double TermLength(FittedModel m, double scale) {
    return m == FittedModel::GaussSum ? std::sqrt(scale) : scale;
}

/// One term's value without its weight sign handling: coef * shape(r).
double TermValue(FittedModel m, double coef, double rate, double rMin, double r) {
    switch (m) {
        case FittedModel::ExpSum: return coef * std::exp(-r * rate);
        case FittedModel::GaussSum: return coef * std::exp(-r * r * rate);
        case FittedModel::Burley: {
            const double rr = std::max(r, rMin);
            return coef * (std::exp(-rr * rate) + std::exp(-rr * rate / 3)) / rr;
        }
    }
    return 0;
}

}  // namespace

bool FittedProfileParams::IsValid(std::string *why) const {
    auto fail = [&](const std::string &msg) {
        if (why) *why = msg;
        return false;
    };
    for (int c = 0; c < 3; ++c) {
        const FittedChannel &ch = channels[c];
        std::ostringstream pre;
        pre << "channel " << c << ": ";
        if (ch.weights.empty() || ch.weights.size() != ch.scales.size())
            return fail(pre.str() + "weights and scales must be non-empty and of equal length");
        if (model == FittedModel::Burley && ch.weights.size() != 1)
            return fail(pre.str() + "a Burley profile has exactly one term (A, d)");
        for (size_t i = 0; i < ch.weights.size(); ++i) {
            if (!std::isfinite(ch.weights[i])) return fail(pre.str() + "weights must be finite");
            if (!std::isfinite(ch.scales[i]) || !(ch.scales[i] > 0))
                return fail(pre.str() + "scales must be finite and > 0");
        }
        if (!std::isfinite(meanFreePath[c]) || !(meanFreePath[c] > 0))
            return fail(pre.str() + "meanFreePath must be finite and > 0");
    }
    if (!std::isfinite(eta) || !(eta > 0)) return fail("eta must be finite and > 0");
    return true;
}

namespace detail {

FittedData MakeFittedData(const FittedProfileParams &p) {
    FittedData f;
    f.params = p;
    for (int c = 0; c < 3; ++c) {
        const FittedChannel &in = p.channels[c];
        FittedChannelData &ch = f.ch[c];
        double minLen = std::numeric_limits<double>::infinity(), maxLen = 0;
        for (size_t i = 0; i < in.weights.size(); ++i) {
            const double w = in.weights[i], s = in.scales[i];
            double coef = 0, rate = 0;
            switch (p.model) {
                case FittedModel::ExpSum: coef = w / (kTwoPi * s * s); rate = 1 / s; break;
                case FittedModel::GaussSum: coef = w / (kTwoPi * s); rate = 1 / (2 * s); break;
                case FittedModel::Burley:
                    coef = w / (4 * kTwoPi * s);
                    rate = 1 / s;
                    ch.rMin = kBurleyClamp * s;
                    break;
            }
            ch.coef.push_back(coef);
            ch.rate.push_back(rate);
            ch.coefF.push_back(float(coef));
            ch.rateF.push_back(float(rate));
            ch.total += w;
            if (w < 0) ch.monotone = false;
            const double len = TermLength(p.model, s);
            minLen = std::min(minLen, len);
            maxLen = std::max(maxLen, len);
            if (w != 0) ch.tailLength = std::max(ch.tailLength, len);
        }
        ch.floatSafe = true;
        for (size_t i = 0; i < ch.coef.size(); ++i) {
            const float cf = std::abs(ch.coefF[i]), rf = ch.rateF[i];
            if (!std::isfinite(cf) || !std::isfinite(rf) || rf < 1e-30f ||
                (cf != 0 && cf < 1e-30f))
                ch.floatSafe = false;
        }
        if (p.model == FittedModel::Burley && !(float(ch.rMin) > 1e-30f)) ch.floatSafe = false;
        if (!ch.monotone) {
            // grid: 0, then geometric from minLen/1e3 to 200 maxLen.
            const double g0 = minLen * 1e-3, g1 = maxLen * 200;
            ch.grid.push_back(0);
            for (int k = 0; k < kBoundGridSize; ++k)
                ch.grid.push_back(g0 * std::pow(g1 / g0, double(k) / (kBoundGridSize - 1)));
            const size_t K = ch.grid.size() - 1;
            ch.suffix.assign(K + 1, 0);
            // tail beyond grid[K]: positive terms at grid[K]
            double tail = 0;
            for (size_t i = 0; i < ch.coef.size(); ++i)
                if (ch.coef[i] > 0)
                    tail += TermValue(p.model, ch.coef[i], ch.rate[i], ch.rMin, ch.grid[K]);
            ch.suffix[K] = std::max(0.0, tail);
            for (size_t k = K; k-- > 0;) {
                double b = 0;
                for (size_t i = 0; i < ch.coef.size(); ++i) {
                    const double at = ch.coef[i] > 0 ? ch.grid[k] : ch.grid[k + 1];
                    b += TermValue(p.model, ch.coef[i], ch.rate[i], ch.rMin, at);
                }
                ch.suffix[k] = std::max(ch.suffix[k + 1], std::max(0.0, b));
            }
        }
    }
    return f;
}

double FittedRdDouble(const FittedData &f, int c, double r) {
    const FittedChannelData &ch = f.ch[c];
    double sum = 0;
    for (size_t i = 0; i < ch.coef.size(); ++i)
        sum += TermValue(f.params.model, ch.coef[i], ch.rate[i], ch.rMin, r);
    return std::isfinite(sum) && sum > 0 ? sum : 0;
}

float FittedRdFloat(const FittedData &f, int c, float r) {
    const FittedChannelData &ch = f.ch[c];
    if (!ch.floatSafe) return float(FittedRdDouble(f, c, r));
    const FittedModel m = f.params.model;
    float sum = 0, pos = 0;
    if (m == FittedModel::Burley) {
        const float rr = std::max(r, float(ch.rMin));
        const float x = rr * ch.rateF[0];
        if (x / 3 > kFloatMaxExponent) return float(FittedRdDouble(f, c, r));
        sum = pos = ch.coefF[0] * (std::exp(-x) + std::exp(-x / 3)) / rr;
    } else {
        float minX = std::numeric_limits<float>::infinity();
        const float rv = m == FittedModel::GaussSum ? r * r : r;
        for (size_t i = 0; i < ch.coefF.size(); ++i) {
            const float x = rv * ch.rateF[i];
            const float term = ch.coefF[i] * std::exp(-x);
            minX = std::min(minX, x);
            sum += term;
            pos += std::max(term, 0.f);
        }
        if (minX > kFloatMaxExponent) return float(FittedRdDouble(f, c, r));
    }
    // Redo in double near FLT_MIN (denormal intermediates), for sums <= 0 (clamped there) and
    // where negative weights cancel more than 4 bits of the positive part.
    if (!(sum >= kFloatMinAccurate) || pos > 16 * sum) return float(FittedRdDouble(f, c, r));
    return sum;
}

double FittedUpperBound(const FittedData &f, int c, double d) {
    const FittedChannelData &ch = f.ch[c];
    if (ch.monotone) return FittedRdDouble(f, c, d);
    const FittedModel m = f.params.model;
    const size_t K = ch.grid.size() - 1;
    double pos = 0;
    for (size_t i = 0; i < ch.coef.size(); ++i)
        if (ch.coef[i] > 0) pos += TermValue(m, ch.coef[i], ch.rate[i], ch.rMin, d);
    if (d >= ch.grid[K]) return std::max(0.0, pos);
    // interval [grid[k], grid[k+1]) containing d: partial bound on [d, grid[k+1]], then the suffix.
    const size_t k1 = size_t(std::upper_bound(ch.grid.begin(), ch.grid.end(), d) - ch.grid.begin());
    double partial = pos;
    for (size_t i = 0; i < ch.coef.size(); ++i)
        if (ch.coef[i] < 0) partial += TermValue(m, ch.coef[i], ch.rate[i], ch.rMin, ch.grid[k1]);
    return std::max(std::max(0.0, partial), ch.suffix[k1]);
}

}  // namespace detail
}  // namespace dms

// Measured media tables (Jensen et al. 2001; Narasimhan et al. 2006 as tabulated by pbrt-v4) and
// coefficient conversions. Values: the published reduced coefficients (mm^-1).
#include <dms/diffusion/media.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "diffusion/profile_access.h"

namespace dms {
namespace {

constexpr std::string_view kJensen = "Jensen et al. 2001";
constexpr std::string_view kNarasimhan =
    "Narasimhan et al. 2006 (natural concentration, reduced; pbrt-v4 values)";

constexpr MeasuredMedium Row(std::string_view name, std::array<double, 3> a,
                             std::array<double, 3> s, double eta, std::string_view source) {
    return MeasuredMedium{name,
                          RGB(float(a[0]), float(a[1]), float(a[2])),
                          RGB(float(s[0]), float(s[1]), float(s[2])),
                          float(eta),
                          source,
                          a,
                          s,
                          eta};
}

// name, sigma_a (mm^-1), sigma_s' (mm^-1), eta. Jensen's Marble row uses eta = 1.5 (its printed
// R_d matches 1.5); pbrt-v4 names.
constexpr MeasuredMedium kMedia[] = {
    Row("Apple", {0.003, 0.0034, 0.046}, {2.29, 2.39, 1.97}, 1.3, kJensen),
    Row("Chicken1", {0.015, 0.077, 0.19}, {0.15, 0.21, 0.38}, 1.3, kJensen),
    Row("Chicken2", {0.018, 0.088, 0.2}, {0.19, 0.25, 0.32}, 1.3, kJensen),
    Row("Cream", {0.0002, 0.0028, 0.0163}, {7.38, 5.47, 3.15}, 1.3, kJensen),
    Row("Ketchup", {0.061, 0.97, 1.45}, {0.18, 0.07, 0.03}, 1.3, kJensen),
    Row("Marble", {0.0021, 0.0041, 0.0071}, {2.19, 2.62, 3.0}, 1.5, kJensen),
    Row("Potato", {0.0024, 0.009, 0.12}, {0.68, 0.7, 0.55}, 1.3, kJensen),
    Row("Skimmilk", {0.0014, 0.0025, 0.0142}, {0.7, 1.22, 1.9}, 1.3, kJensen),
    Row("Skin1", {0.032, 0.17, 0.48}, {0.74, 0.88, 1.01}, 1.3, kJensen),
    Row("Skin2", {0.013, 0.07, 0.145}, {1.09, 1.59, 1.79}, 1.3, kJensen),
    Row("Spectralon", {0.0, 0.0, 0.0}, {11.6, 20.4, 14.9}, 1.3, kJensen),
    Row("Wholemilk", {0.0011, 0.0024, 0.014}, {2.55, 3.21, 3.77}, 1.3, kJensen),
    Row("Lowfat Milk", {0.002875, 0.00575, 0.0115}, {0.89187, 1.5136, 2.532}, 1.33, kNarasimhan),
    Row("Reduced Milk", {0.0025556, 0.0051111, 0.012778},
        {2.4858, 3.1669, 4.5214}, 1.33, kNarasimhan),
    Row("Regular Milk", {0.0015333, 0.0046, 0.019933}, {4.5513, 5.8294, 7.136}, 1.33, kNarasimhan),
    Row("Espresso", {4.7984, 6.5751, 8.8493}, {0.72378, 0.84557, 1.0247}, 1.33, kNarasimhan),
    Row("Mint Mocha Coffee", {3.772, 5.8228, 7.82}, {0.31602, 0.38538, 0.48131}, 1.33, kNarasimhan),
    Row("Lowfat Soy Milk", {0.0014375, 0.0071875, 0.035937},
        {0.30576, 0.34233, 0.61664}, 1.33, kNarasimhan),
    Row("Regular Soy Milk", {0.0019167, 0.0095833, 0.065167},
        {0.59223, 0.73866, 1.4693}, 1.33, kNarasimhan),
    Row("Lowfat Chocolate Milk", {0.0115, 0.0368, 0.1564},
        {0.64925, 0.83916, 1.1057}, 1.33, kNarasimhan),
    Row("Regular Chocolate Milk", {0.010063, 0.043125, 0.14375},
        {1.4585, 2.1289, 2.9527}, 1.33, kNarasimhan),
    Row("Coke", {0.10014, 0.16503, 0.2468}, {8.9053e-05, 8.372e-05, 0.0}, 1.33, kNarasimhan),
    Row("Pepsi", {0.091641, 0.14158, 0.20729}, {6.1697e-05, 4.2564e-05, 0.0}, 1.33, kNarasimhan),
    Row("Sprite", {0.001886, 0.0018308, 0.0020025},
        {6.0306e-06, 6.4139e-06, 6.5504e-06}, 1.33, kNarasimhan),
    Row("Gatorade", {0.024794, 0.019289, 0.008878},
        {0.0024574, 0.003007, 0.0037325}, 1.33, kNarasimhan),
    Row("Chardonnay", {0.010782, 0.011855, 0.023997},
        {1.7982e-05, 1.3758e-05, 1.2023e-05}, 1.33, kNarasimhan),
    Row("White Zinfandel", {0.012072, 0.016184, 0.019843},
        {1.7501e-05, 1.9069e-05, 1.288e-05}, 1.33, kNarasimhan),
    Row("Merlot", {0.11632, 0.25191, 0.29434}, {2.1129e-05, 0.0, 0.0}, 1.33, kNarasimhan),
    Row("Budweiser Beer", {0.011492, 0.024911, 0.057786},
        {2.4356e-05, 2.4079e-05, 1.0564e-05}, 1.33, kNarasimhan),
    Row("Coors Light Beer", {0.006164, 0.013984, 0.034983},
        {5.0922e-05, 4.301e-05, 0.0}, 1.33, kNarasimhan),
    Row("Clorox", {0.0033542, 0.014892, 0.026297},
        {0.0024035, 0.0031373, 0.003991}, 1.33, kNarasimhan),
    Row("Apple Juice", {0.012957, 0.023741, 0.052184},
        {0.00013612, 0.00015836, 0.000227}, 1.33, kNarasimhan),
    Row("Cranberry Juice", {0.039437, 0.094223, 0.12426},
        {0.00010402, 0.00011646, 7.8139e-05}, 1.33, kNarasimhan),
    Row("Grape Juice", {0.10404, 0.23958, 0.29325}, {5.382e-05, 0.0, 0.0}, 1.33, kNarasimhan),
    Row("Ruby Grapefruit Juice", {0.085867, 0.18314, 0.25262},
        {0.011002, 0.010927, 0.011036}, 1.33, kNarasimhan),
    Row("White Grapefruit Juice", {0.0138, 0.018831, 0.056781},
        {0.22826, 0.23998, 0.32748}, 1.33, kNarasimhan),
    Row("Shampoo", {0.014107, 0.045693, 0.061717},
        {0.0007176, 0.0008303, 0.0009016}, 1.33, kNarasimhan),
    Row("Strawberry Shampoo", {0.01449, 0.05796, 0.075823},
        {0.00015671, 0.00015947, 1.518e-05}, 1.33, kNarasimhan),
    Row("Head & Shoulders Shampoo", {0.084621, 0.15688, 0.20365},
        {0.023805, 0.028804, 0.034306}, 1.33, kNarasimhan),
    Row("Lemon Tea Powder", {2.4288, 4.5757, 7.2127},
        {0.040224, 0.045264, 0.051081}, 1.33, kNarasimhan),
    Row("Orange Powder", {0.001449, 0.003441, 0.007863},
        {0.00015617, 0.00017482, 0.0001762}, 1.33, kNarasimhan),
    Row("Pink Lemonade Powder", {0.001165, 0.002366, 0.003195},
        {0.00012103, 0.00013073, 0.00012528}, 1.33, kNarasimhan),
    Row("Cappuccino Powder", {35.844, 49.547, 61.084}, {1.8436, 2.5851, 2.1662}, 1.33, kNarasimhan),
    Row("Salt Powder", {0.28415, 0.3257, 0.34148},
        {0.027333, 0.032451, 0.031979}, 1.33, kNarasimhan),
    Row("Sugar Powder", {0.012638, 0.031051, 0.050124},
        {0.00022272, 0.00025513, 0.000271}, 1.33, kNarasimhan),
    Row("Suisse Mocha Powder", {17.502, 27.004, 35.433},
        {2.7979, 3.5452, 4.3365}, 1.33, kNarasimhan),
    Row("Pacific Ocean Surface Water", {0.031845, 0.031324, 0.030147},
        {0.0001764, 0.00032095, 0.00019617}, 1.33, kNarasimhan),
};

void CheckScale(double scale) {
    if (!std::isfinite(scale) || !(scale > 0)) {
        std::ostringstream s;
        s << "ScaleCoefficients: scale = " << scale << " must be finite and > 0";
        throw std::invalid_argument(s.str());
    }
}

/// Closed-form total of a homogeneous profile in optical units (sigma_t' = 1) with
/// sigma_a = u^2, sigma_s' = 1 - u^2 (u = sqrt(1 - alpha')); channel 0 of the profile.
DiffusionProfile OpticalProfile(double u, double eta, ProfileModel model, MomentsMode moments) {
    MediumCoefficientsDouble c;
    const double sa = u * u;
    c.sigma_a = {sa, sa, sa};
    c.sigma_s_prime = {1 - sa, 1 - sa, 1 - sa};
    c.eta = eta;
    return DiffusionProfile::Create(model, c, moments);
}

double TotalFromU(double u, double eta, ProfileModel model, MomentsMode moments) {
    return OpticalProfile(u, eta, model, moments).TotalReflectanceDouble()[0];
}

/// u = sqrt(1 - alpha') with total(u) = albedo; total is decreasing in u.
double InvertTotal(double albedo, double eta, const DiffuseInversionOptions &o) {
    if (albedo <= 0) return 1;
    if (albedo >= TotalFromU(0, eta, o.model, o.moments)) return 0;
    double lo = 0, hi = 1;  // total(lo) > albedo >= total(hi)
    for (int it = 0; it < 64; ++it) {
        const double mid = 0.5 * (lo + hi);
        (TotalFromU(mid, eta, o.model, o.moments) > albedo ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

}  // namespace

std::optional<MeasuredMedium> FindMeasuredMedium(std::string_view name) {
    for (const MeasuredMedium &m : kMedia)
        if (m.name == name) return m;
    return std::nullopt;
}

std::span<const MeasuredMedium> MeasuredMedia() { return kMedia; }

MediumCoefficients ScaleCoefficients(const MeasuredMedium &m, float scale) {
    CheckScale(scale);
    return MediumCoefficients{m.sigma_a * scale, m.sigma_s_prime * scale, m.eta};
}

MediumCoefficientsDouble ScaleCoefficientsDouble(const MeasuredMedium &m, double scale) {
    CheckScale(scale);
    MediumCoefficientsDouble c;
    for (int i = 0; i < 3; ++i) {
        c.sigma_a[i] = m.sigma_a64[i] * scale;
        c.sigma_s_prime[i] = m.sigma_s_prime64[i] * scale;
    }
    c.eta = m.eta64;
    return c;
}

RGB ReducedScattering(RGB sigma_s, RGB g) {
    return {sigma_s.r * (1 - g.r), sigma_s.g * (1 - g.g), sigma_s.b * (1 - g.b)};
}

MediumCoefficients FromScatteringAndAnisotropy(RGB sigma_a, RGB sigma_s, RGB g, float eta) {
    for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(g[c]) || !(std::abs(g[c]) < 1))
            throw std::invalid_argument("FromScatteringAndAnisotropy: g must be in (-1, 1)");
        if (!std::isfinite(sigma_a[c]) || sigma_a[c] < 0 || !std::isfinite(sigma_s[c]) ||
            sigma_s[c] < 0)
            throw std::invalid_argument(
                "FromScatteringAndAnisotropy: sigma_a, sigma_s must be finite and >= 0");
    }
    return MediumCoefficients{sigma_a, ReducedScattering(sigma_s, g), eta};
}

bool DiffuseInversionOptions::IsValid(std::string *why) const {
    if (model != ProfileModel::Dipole && model != ProfileModel::BetterDipole) {
        if (why) *why = "model must be Dipole or BetterDipole";
        return false;
    }
    return true;
}

double TotalReflectanceFromAlbedo(double alphaPrime, double eta, ProfileModel model,
                                  MomentsMode moments) {
    if (!(alphaPrime >= 0 && alphaPrime <= 1))
        throw std::invalid_argument("TotalReflectanceFromAlbedo: alpha' must be in [0, 1]");
    MediumCoefficientsDouble c;
    c.sigma_a = {1 - alphaPrime, 1 - alphaPrime, 1 - alphaPrime};
    c.sigma_s_prime = {alphaPrime, alphaPrime, alphaPrime};
    c.eta = eta;
    return DiffusionProfile::Create(model, c, moments).TotalReflectanceDouble()[0];
}

MediumCoefficientsDouble CoefficientsFromDiffuse(const std::array<double, 3> &albedo,
                                                 const std::array<double, 3> &mfp, double eta,
                                                 const DiffuseInversionOptions &options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument("CoefficientsFromDiffuse: " + why);
    if (!std::isfinite(eta) || !(eta > 0))
        throw std::invalid_argument("CoefficientsFromDiffuse: eta must be finite and > 0");
    MediumCoefficientsDouble out;
    out.eta = eta;
    for (int c = 0; c < 3; ++c) {
        if (!(albedo[c] >= 0 && albedo[c] <= 1))
            throw std::invalid_argument("CoefficientsFromDiffuse: albedo must be in [0, 1]");
        if (!std::isfinite(mfp[c]) || !(mfp[c] > 0))
            throw std::invalid_argument(
                "CoefficientsFromDiffuse: mean free path must be finite and > 0");
        double u = InvertTotal(albedo[c], eta, options);
        double sigma_tp = 1 / mfp[c];
        if (options.mfpKind == MeanFreePathKind::Diffuse) {
            u = std::max(u, 1e-6);  // alpha' <= 1 - 1e-12 keeps sigma_tr > 0
            const double trOverT =
                detail::ProfileAccess::DipoleChannel(
                    OpticalProfile(u, eta, options.model, options.moments), 0).sigma_tr;
            sigma_tp = (1 / mfp[c]) / trOverT;
        }
        out.sigma_a[c] = u * u * sigma_tp;
        out.sigma_s_prime[c] = (1 - u * u) * sigma_tp;
    }
    return out;
}

DiffuseAppearance DiffuseFromCoefficients(const MediumCoefficientsDouble &c,
                                          const DiffuseInversionOptions &options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument("DiffuseFromCoefficients: " + why);
    const DiffusionProfile p = DiffusionProfile::Create(options.model, c, options.moments);
    DiffuseAppearance a;
    a.albedo = p.TotalReflectanceDouble();
    for (int i = 0; i < 3; ++i) {
        const double st = c.sigma_a[i] + c.sigma_s_prime[i];
        const double tr = detail::ProfileAccess::DipoleChannel(p, i).sigma_tr;
        a.mfp[i] = options.mfpKind == MeanFreePathKind::Transport
                       ? 1 / st
                       : (tr > 0 ? 1 / tr : std::numeric_limits<double>::infinity());
    }
    return a;
}

}  // namespace dms

// inversion.h: `dms_fit invert` - the reduced coefficients (sigma_a, sigma_s') whose better-dipole
// total diffuse reflectance and mean free path match given targets, solved per channel with Ceres
// (automatic derivatives) and checked by evaluating the library's profile forward.
//
// Unknown per channel: x = logit(alpha') = ln(alpha' / (1 - alpha')), bounded to [-60, 60], with
// 1 - alpha' computed as e^-x / (1 + e^-x) so that alpha' -> 1 keeps full precision.
// Residual: logit(R_d(alpha')) - logit(albedo), which is nearly linear in x at both ends
// (R_d ~ alpha'^2 as alpha' -> 0, 1 - R_d ~ sqrt(1 - alpha') as alpha' -> 1).
// The closed-form total is Hery's / d'Eon's (d'Eon 2012), with the library's exact Fresnel
// moments. The mean free path then fixes sigma_t' (Transport: 1/mfp; Diffuse: sigma_tr/mfp).
#pragma once

#include <array>
#include <string>

#include <dms/diffusion/media.h>

namespace dms::fit {

struct InversionChannel {
    double alphaPrime = 0;          ///< reduced albedo sigma_s'/sigma_t'
    double sigma_a = 0;             ///< 1/length unit of the mfp
    double sigma_s_prime = 0;       ///< 1/length unit of the mfp
    double albedoForward = 0;       ///< library total reflectance of the result
    double mfpForward = 0;          ///< library mean free path (of the requested kind)
    double albedoError = 0;         ///< |forward - target| / min(target, 1 - target) (0 if exact)
    double mfpRelError = 0;         ///< |forward - target| / target
    double alphaPrimeBisection = 0; ///< dms::CoefficientsFromDiffuse's alpha' (independent check)
    int iterations = 0;             ///< Ceres iterations (0: closed-form end point)
    std::string termination;        ///< Ceres termination type or "EXACT" (albedo 0 or 1)
};

struct InversionResult {
    std::array<InversionChannel, 3> channels;
    bool ok = false;       ///< every channel solved and passed the forward check
    std::string message;   ///< why not, if !ok
};

/// Inverts per channel. albedo in [0, 1]; 0 gives alpha' = 0 (sigma_s' = 0) and 1 gives alpha' =
/// 1 (sigma_a = 0), both exactly. mfp > 0 (any length unit; the coefficients come out in its
/// inverse). With MeanFreePathKind::Diffuse, albedo 1 (sigma_tr = 0) is rejected. Throws
/// std::invalid_argument for out-of-range inputs; a solve that fails the forward check (albedo
/// error > 1e-8, mfp error > 1e-10) returns ok = false with a message.
InversionResult InvertAppearance(const std::array<double, 3> &albedo,
                                 const std::array<double, 3> &mfp, double eta,
                                 MeanFreePathKind kind);

}  // namespace dms::fit

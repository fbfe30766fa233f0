// dms/diffusion/fresnel.h: unpolarized dielectric Fresnel terms and the Fresnel moments used by the
// diffusion boundary conditions (Jensen et al. 2001; d'Eon 2012; d'Eon & Irving 2011).
//
// Index-of-refraction conventions (read this once, every function below follows it):
//  * FrDielectric/FtDielectric take the *relative* index eta = n_t / n_i of the side the light
//    goes to over the side it comes from, for light arriving from the side where cosTheta_i > 0
//    (the pbrt-v4 convention). A negative cosTheta_i means the light arrives from the other side:
//    the functions then use 1/eta and |cosTheta_i|.
//  * For a translucent material, eta_material = n_medium / n_outside (1.3 in air). Light entering
//    from outside therefore uses FrDielectric(cos, eta_material); light inside travelling to the
//    boundary uses FrDielectric(cos, 1/eta_material) (total internal reflection if eta > 1).
//  * Fresnel moments C_n(eta) = int_0^1 F_r mu^n dmu are *internal* moments: F_r for light inside a
//    medium of relative index eta = n_medium/n_outside hitting the boundary. 2 C1 is the
//    hemispherical (diffuse) internal reflectance F_dr. C_n(1/eta) are the external moments (light
//    from outside), used by the normalised exit factor 1 - 2 C1(1/eta).
#pragma once
#include <dms/diffusion/export.h>

namespace dms {

/// Unpolarized Fresnel reflectance of a smooth dielectric boundary, (r_s^2 + r_p^2)/2.
/// cosTheta_i: cosine between the incident direction (pointing away from the surface, on the side
/// light arrives from) and the normal, in [-1, 1] (clamped); negative = arriving from the other
/// side, see the header comment. eta = n_t/n_i > 0 (finite). Returns a value in [0, 1]; 1 under
/// total internal reflection (sin theta_t >= 1). eta == 1 gives 0 (except at grazing
/// cosTheta_i == 0, where it is 1 by continuity of the TIR limit). eta <= 0 or NaN: NaN.
DMS_DIFFUSION_EXPORT double FrDielectric(double cosTheta_i, double eta);

/// Fresnel transmittance 1 - FrDielectric(cosTheta_i, eta) (energy, not radiance: no eta^2
/// factor). By reciprocity it is the same for the refracted direction traversed backwards.
DMS_DIFFUSION_EXPORT double FtDielectric(double cosTheta_i, double eta);

/// How the Fresnel moments (and thereby the boundary conditions) are obtained.
enum class MomentsMode {
    Exact,  ///< adaptive Gauss-Legendre quadrature of F_r (TIR part in closed form); default
    Fit     ///< published fits: d'Eon-Irving 2011 polynomials (better dipole), Jensen 2001 F_dr
            ///< (classical dipole; see JensenFdr)
};

/// The first two Fresnel moments in the form the boundary conditions use: twoC1 = 2 C1(eta) (the
/// diffuse internal reflectance) and threeC2 = 3 C2(eta). eta = n_medium / n_outside.
struct FresnelMoments {
    double twoC1 = 0, threeC2 = 0;
};

/// Computes 2C1 and 3C2 for relative index eta = n_medium/n_outside (> 0, finite).
/// Exact: quadrature to ~1e-14 absolute; eta == 1 gives exactly {0, 0}; eta < 1 and large eta
/// (e.g. 3.5) are handled; results are cached per eta (thread-safe, the cache is bounded).
/// Fit: d'Eon & Irving 2011 polynomials, eta < 1 branch below 1 and eta >= 1 branch at and above 1
/// (as pbrt/appleseed select them). The fits are accurate to ~4e-5 below 1, ~1e-3 (2C1) / ~5e-3
/// (3C2) on [1.1, 2.5], discontinuous at 1 and diverge above ~2.5 (2C1 > 1 at eta = 3).
/// Throws std::invalid_argument if eta is not finite or <= 0.
DMS_DIFFUSION_EXPORT FresnelMoments ComputeFresnelMoments(double eta, MomentsMode mode);

/// Jensen et al. 2001's diffuse Fresnel reflectance fit (3-digit Egan-Hilgeman coefficients):
/// F_dr = -1.440/eta^2 + 0.710/eta + 0.668 + 0.0636 eta, for eta >= 1. That form is invalid below 1
/// (F_dr(0.75) = -0.898), so for eta < 1 this returns the Egan-Hilgeman eta < 1 form that pbrt-v2
/// uses there: -0.4399 + 0.7099/eta - 0.3319/eta^2 + 0.0636/eta^3. eta = n_medium/n_outside > 0.
DMS_DIFFUSION_EXPORT double JensenFdr(double eta);

}  // namespace dms

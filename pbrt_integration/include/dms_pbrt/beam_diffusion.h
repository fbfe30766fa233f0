// dms_pbrt/beam_diffusion.h: pbrt-v4's inversion of a subsurface material's "reflectance" and
// "mfp" into scattering coefficients, per colour channel.
//
// pbrt-v4 (SubsurfaceMaterial with "reflectance", SubsurfaceFromDiffuse) takes the effective
// albedo of its photon beam diffusion (PBD) profile -- the multiple-scattering dipole integrated
// over a beam of exponentially distributed real sources (Habel, Christensen & Jarosz 2013) plus
// the single-scattering term, with Grosjean's diffusion coefficient, Henyey-Greenstein phase
// function g and the boundary's eta -- for a medium of unit extinction as a function of the
// single-scattering albedo rho, and inverts it: rho = rhoEff^-1(reflectance),
// sigma_t = 1 / mfp, sigma_s = rho sigma_t, sigma_a = (1 - rho) sigma_t. So "mfp" is 1/sigma_t
// (not the transport mean free path) and the coefficients are not reduced (sigma_s' =
// sigma_s (1 - g)).
//
// This is our own implementation of those published formulas with pbrt-v4's discretisation
// facts: 100 albedos rho_i = (1 - exp(-8 i / 99)) / (1 - exp(-8)); radii 0, 2.5e-3 and then
// x1.2 per step (64 radii, up to ~204 mean free paths); 100 stratified exponential depth
// samples for each term; Fresnel moments from d'Eon & Irving's fits (dms::MomentsMode::Fit, the
// ones pbrt uses). The radial integral uses Simpson's rule on 2 sub-intervals of each radius
// step and the inversion a monotone cubic interpolation of the table (pbrt-v4 uses Catmull-Rom
// splines for both), so the coefficients can differ from pbrt-v4's in the last digits.
#pragma once

#include <array>
#include <vector>

#include <dms/spectrum.h>

namespace dms::pbrt {

/// PBD radial profile terms for sigma_s, sigma_a (unreduced, 1/length), g in (-1, 1), eta > 0, at
/// distance r >= 0: radiant exitance per unit incident flux and area (1/length^2).
double BeamDiffusionMultiple(double sigma_s, double sigma_a, double g, double eta, double r);
double BeamDiffusionSingle(double sigma_s, double sigma_a, double g, double eta, double r);

/// The effective albedo table of one (g, eta).
class BeamDiffusionAlbedoTable {
  public:
    /// Throws std::invalid_argument unless g in (-1, 1) and eta > 0, finite.
    BeamDiffusionAlbedoTable(double g, double eta);

    /// Effective albedo of a unit-extinction medium of single-scattering albedo rho in [0, 1]
    /// computed directly (integral of 2 pi r (single + multiple) over r), not from the table.
    static double EffectiveAlbedoDirect(double rho, double g, double eta);

    /// Interpolated from the table (monotone cubic), rho in [0, 1].
    double EffectiveAlbedo(double rho) const;
    /// rho with EffectiveAlbedo(rho) == rEff; rEff is clamped to [0, EffectiveAlbedo(1)].
    double InvertEffectiveAlbedo(double rEff) const;

    const std::vector<double> &Rho() const { return rho_; }
    const std::vector<double> &RhoEff() const { return rhoEff_; }
    double G() const { return g_; }
    double Eta() const { return eta_; }

  private:
    double g_, eta_;
    std::vector<double> rho_, rhoEff_, slope_;
};

/// The table for (g, eta), computed once per pair and cached (thread-safe).
const BeamDiffusionAlbedoTable &GetBeamDiffusionAlbedoTable(double g, double eta);

/// Unreduced coefficients, 1/scene-unit, per channel.
struct SubsurfaceCoefficientsRgb {
    std::array<double, 3> sigma_a{}, sigma_s{};
};

/// pbrt-v4's SubsurfaceFromDiffuse per channel: reflectance clamped to [0, 1], mfp > 0 finite
/// (scene units; throws std::invalid_argument otherwise).
SubsurfaceCoefficientsRgb SubsurfaceFromDiffuse(const BeamDiffusionAlbedoTable &table,
                                                const RGB &reflectance, const RGB &mfp);

}  // namespace dms::pbrt

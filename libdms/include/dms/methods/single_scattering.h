// dms/methods/single_scattering.h: the single-scattering term of a translucent surface (Jensen, Marschner,
// Levoy & Hanrahan 2001, Sec. 4.1), which the diffusion kernel of the seed paper leaves out.
// Every method adds it to its camera samples the same way (CommonOptions::singleScattering).
//
// The estimate, per camera sample (x_o, w_o) on a medium with unreduced coefficients sigma_s,
// sigma_t and Henyey-Greenstein phase function p (DiffusionProfile::Scattering()):
//
//   L_1(x_o, w_o) = F_t(eta, w_o) / eta^2 * int_0^T sigma_s e^{-sigma_t t}
//                   sum_k p(w_k', w_o') F_t(eta, w_k) E_k / cos(theta_k') e^{-sigma_t s_k'} dt
//
//  - w_o' is the refracted eye ray inside; x_t = x_o + t w_o'; T its distance to the first surface
//    (the medium ends there: thin parts).
//  - For each light k (the same VPLs as the multiple-scattering term): the straight line from x_t
//    towards the light meets the boundary at x_b after s_k (Visibility::Exit, which also tests the
//    rest of the way to the light for occlusion); E_k is the light's irradiance on the boundary
//    there (VplIrradiance, with the common distance clamp), w_k' its refracted direction and
//    theta_k' the refraction angle (E_k / cos(theta_k') is the flux density of the refracted beam).
//    s_k' = s_k cos(theta_k) / cos(theta_k') is Jensen's Snell-corrected in-medium distance. For a
//    locally flat boundary and a directional light all of this is exact; for curved boundaries
//    and near point lights it is Jensen's approximation of the refracted light path.
//  - 1/eta^2: radiance leaving a medium of relative index eta (n^2-invariance of L/n^2). Under a
//    uniform sky the eta^2 of the radiance entering cancels it (tested).
//
// Monte Carlo: K = CommonOptions::singleScatteringSamples light connections per camera sample.
// Lights are chosen by systematic sampling of a per-sample distribution: the light's power times
// the flat-boundary response at x_o (Fresnel transmittance, beam compression and depth
// attenuation of a collimated light from its direction), times the emission cosine over the
// squared distance for point lights; the response and the cosine are floored (5% of their value
// at normal incidence) so that light from behind the tangent plane keeps a nonzero probability
// (unbiased). Each connection's depth t is drawn from
// sigma_c e^{-sigma_c t} truncated at T, with sigma_c = sigma_t (1 + cos(w_o') / cos(theta_k'))
// the exact attenuation of a flat boundary, one-sample-MIS over the three channels: on a flat
// surface under directional light the estimate of each light has zero variance.
// Randomness is a counter-based stream keyed by (seed, camera-sample index): results are
// bit-identical for any thread count. Cost: 1 + K exit queries per camera sample (counted in
// Stats::counts.singleScatteringQueries, time in Stats::seconds.singleScattering).
#pragma once

#include <cmath>
#include <numbers>

#include <dms/export.h>
#include <dms/multiple_scattering.h>

namespace dms {

/// Henyey-Greenstein phase function, 1/sr. cosTheta is the cosine between the propagation
/// directions before and after scattering (g > 0: forward scattering), g in (-1, 1).
inline float HenyeyGreenstein(float cosTheta, float g) {
    float denom = 1 + g * g - 2 * g * cosTheta;
    return (1 - g * g) / (4 * std::numbers::pi_v<float> * denom * std::sqrt(std::max(denom, 1e-12f)));
}

/// The single-scattering radiance of every camera sample (Result::radiance, one per
/// scene.cameraSamples entry, same order), with the stage's seconds and counts. Computed whatever
/// common.singleScattering says (the methods consult it); uses common.seed, nthreads,
/// singleScatteringSamples, vplClampDistance and progress ("single scattering"). Camera samples
/// on media without ScatteringCoefficients, or when scene.visibility does not support exit
/// queries, get 0 and are counted in Stats::counts.singleScatteringSkipped. Non-finite results
/// are replaced by 0 (Stats::counts.nonfinite). Throws std::invalid_argument on invalid options
/// or a scene without visibility.
DMS_EXPORT Result RenderSingleScattering(const SceneInput &scene, const CommonOptions &common);

}  // namespace dms

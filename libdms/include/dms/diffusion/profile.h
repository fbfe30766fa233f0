// dms/diffusion/profile.h: radial diffusion profiles R_d(r) (classical dipole, better dipole, fitted compact
// profiles), their totals and upper bounds, and the directional entry/exit factors of the seed
// paper's Eq. (3): L_o = (1/pi) F_t(eta, w_o) sum_i R_d(|x_o - x_i|) E_i A_i, where E_i already
// contains the entry transmittance F_t(eta, w_i).
//
// Units: coefficients in 1/scene-unit (already scaled), r in scene units, R_d in 1/scene-unit^2
// (exitance per unit incident flux). Formulas: Jensen et al. 2001 (classical
// dipole), d'Eon 2012 (better dipole, with the alpha'^2 prefactor every public implementation
// uses), Christensen & Burley 2015 and d'Eon & Luebke 2007 (fitted forms).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <dms/diffusion/export.h>
#include <dms/diffusion/fresnel.h>
#include <dms/geometry.h>
#include <dms/spectrum.h>

namespace dms {

/// Which diffusion model a profile evaluates.
enum class ProfileModel {
    Dipole,        ///< classical dipole (Jensen et al. 2001): A = (1 + F_dr)/(1 - F_dr)
    BetterDipole,  ///< better dipole (d'Eon 2012): Grosjean D, A = (1 + 3C2)/(1 - 2C1), C_phi/C_E
    Fitted         ///< a compact fitted profile (FromFitted); not accepted by Create()
};

/// The directional exit factor convention, one switch shared by every method.
enum class ExitNormalization {
    Jensen,     ///< Eq. (3) as written: (1/pi) F_t(eta, w_o)  (default)
    Normalized  ///< pbrt-v3/v4: (1/pi) F_t(eta, w_o) / (1 - 2C1(1/eta)); integrates to 1 over w_o
};

/// The geometry the kernel of Eq. (3) sees between an incident sample (x_i, n_i) and an exit
/// point (x_o, n_o); one switch shared by every method (CommonOptions::kernelGeometry).
enum class KernelGeometry {
    /// The paper's R_d(|x_o - x_i|): both points as if on one plane (semi-infinite medium).
    Planar,
    /// The dipole placed along the incident sample's normal (real source at x_i - z_r n_i,
    /// virtual source at x_i + z_v n_i) and its flux taken along the exit normal n_o; on a plane
    /// it is R_d exactly, on a convex body it carries the light the body's finite size and
    /// transmission add (docs/design.md, "Kernel geometry"). The default.
    Oriented
};

/// Reduced medium coefficients in float, as a renderer stores them. All per channel.
struct DMS_DIFFUSION_EXPORT MediumCoefficients {
    RGB sigma_a;        ///< absorption coefficient, 1/scene-unit, >= 0
    RGB sigma_s_prime;  ///< reduced scattering sigma_s (1 - g), 1/scene-unit, >= 0
    float eta = 1.33f;  ///< n_medium / n_outside, > 0
    bool IsValid(std::string *why) const;
};

/// The same in double: use it when inputs are known to more than float precision (tables, tests,
/// the dms_fit tool). Create() on this type is the accurate entry point.
struct DMS_DIFFUSION_EXPORT MediumCoefficientsDouble {
    std::array<double, 3> sigma_a{};        ///< absorption, 1/scene-unit, >= 0
    std::array<double, 3> sigma_s_prime{};  ///< reduced scattering, 1/scene-unit, >= 0
    double eta = 1.33;                      ///< n_medium / n_outside, > 0
    bool IsValid(std::string *why) const;
};

/// Unreduced coefficients of a medium, for its single-scattering term (dms/methods/single_scattering.h):
/// the Henyey-Greenstein phase function with asymmetry g (one value for all channels, as
/// pbrt-v4's subsurface material). All per channel, 1/scene-unit.
struct DMS_DIFFUSION_EXPORT ScatteringCoefficients {
    RGB sigma_a;    ///< absorption, >= 0
    RGB sigma_s;    ///< scattering (not reduced), >= 0
    float g = 0;    ///< mean cosine of the phase function, in (-1, 1)
    /// Finite, sigma_a, sigma_s >= 0, sigma_t = sigma_a + sigma_s > 0 in every channel,
    /// |g| < 1.
    bool IsValid(std::string *why) const;
    RGB SigmaT() const { return sigma_a + sigma_s; }
};

/// One channel of a fitted compact profile. Weights are energies: each term integrates to w_i
/// over the plane, so the channel's total reflectance is sum w_i (A for Burley).
struct FittedChannel {
    std::vector<double> weights;  ///< w_i (Burley: one weight A)
    std::vector<double> scales;   ///< exp-sum: lengths s_i; gauss-sum: variances v_i; Burley: d
};

/// The fitted forms (r in scene units):
///  ExpSum:   R(r) = sum w_i exp(-r/s_i) / (2 pi s_i^2)
///  GaussSum: R(r) = sum w_i exp(-r^2/(2 v_i)) / (2 pi v_i)
///  Burley:   R(r) = A (exp(-r/d) + exp(-r/(3d))) / (8 pi d r), r clamped to >= 1e-2 d
enum class FittedModel { Burley, ExpSum, GaussSum };

/// Parameters of a fitted profile (produced by `dms_fit fit`).
struct DMS_DIFFUSION_EXPORT FittedProfileParams {
    FittedModel model = FittedModel::GaussSum;  ///< functional form
    std::array<FittedChannel, 3> channels;      ///< R, G, B
    float eta = 1.33f;                          ///< n_medium / n_outside of the fitted material
    RGB meanFreePath{1.f};  ///< 1/sigma_t' of the medium fitted to (or an equivalent length), > 0
    /// Scales > 0 and finite, weights finite, weights.size() == scales.size() >= 1 (exactly 1 for
    /// Burley), eta > 0, meanFreePath > 0.
    bool IsValid(std::string *why) const;
};

/// A set of (incident sample x_i with unit normal n_i, exit point x_o with unit normal n_o)
/// pairs described by intervals of the quantities the oriented kernel depends on (d = x_o - x_i),
/// for DiffusionProfile::KernelUpperBound(const KernelPairRange &). The defaults describe every
/// pair at distance >= dist (any normals); KernelPairRangeOf (dms/methods/gather_kernel.h) fills them
/// for a bounding box with a normal cone and a fixed exit point.
struct KernelPairRange {
    float dist = 0;  ///< lower bound of |d|
    /// Bounds of d . n_i (height of x_o above x_i's tangent plane).
    float hMin = -std::numeric_limits<float>::infinity();
    float hMax = std::numeric_limits<float>::infinity();
    float pAbs = std::numeric_limits<float>::infinity();  ///< upper bound of |d . n_o|
    float qMax = 1;                                       ///< upper bound of n_i . n_o
};

/// A symmetric 3x3 matrix: the covariance of a cluster's incident positions about its
/// representative (DiffusionProfile::KernelSpread). Scene units^2.
struct SymMat3f {
    float xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
    float Trace() const { return xx + yy + zz; }
    /// a^T M b
    float Form(Vec3f a, Vec3f b) const {
        return a.x * (xx * b.x + xy * b.y + xz * b.z) + a.y * (xy * b.x + yy * b.y + yz * b.z) +
               a.z * (xz * b.x + yz * b.y + zz * b.z);
    }
};

namespace detail {
/// Float constants of one dipole channel (computed in double, stored float). Internal.
struct DipoleChannelF {
    float zr = 0, zv = 0;       ///< depth of the real source, |height| of the virtual source
    float zr2 = 0, dz2 = 0;     ///< z_r^2, z_v^2 - z_r^2
    float sigma_tr = 0;         ///< effective transport coefficient
    float kPhi = 0, kE = 0;     ///< prefactors of the fluence and flux terms (alpha' included)
    bool floatSafe = false;     ///< z_r, z_v in float-friendly range: the float path may be used
};
/// Double constants of one dipole channel. Internal.
struct DipoleChannelD {
    double zr = 0, zv = 0, zr2 = 0, dz2 = 0, sigma_tr = 0, kPhi = 0, kE = 0;
};
struct FittedData;     ///< defined in profile_fitted.cpp
struct FootprintData;  ///< defined in profile_footprint.cpp
struct ProfileAccess;  ///< internal (src/diffusion/profile_access.h): the dipole constants
}  // namespace detail

/// A radial diffusion profile for three channels. Value type, cheap to copy (fitted data is
/// shared, immutable); all const methods are thread-safe. Dispatch is a kind tag (no virtuals).
class DMS_DIFFUSION_EXPORT DiffusionProfile {
  public:
    /// Builds a dipole profile. model: Dipole or BetterDipole. moments: Exact (quadrature, the
    /// default) or Fit (d'Eon-Irving moments for the better dipole, Jensen's F_dr for the dipole).
    /// Throws std::invalid_argument on NaN/inf/negative coefficients, sigma_t' = sigma_a +
    /// sigma_s' outside [1e-30, 1e30] (0 included), eta <= 0 or not finite, model == Fitted, or
    /// (Fit only) moments that make the boundary condition invalid (2C1 >= 1, e.g. eta >= ~2.9).
    /// alpha' = 1 (sigma_a = 0) is legal; alpha' = 0 gives R_d == 0.
    static DiffusionProfile Create(ProfileModel model, const MediumCoefficients &c,
                                   MomentsMode moments = MomentsMode::Exact);
    static DiffusionProfile Create(ProfileModel model, const MediumCoefficientsDouble &c,
                                   MomentsMode moments = MomentsMode::Exact);
    /// Builds a fitted profile. Throws std::invalid_argument if !p.IsValid().
    static DiffusionProfile FromFitted(const FittedProfileParams &p);

    /// R_d(r) for the three channels, float fast path (the gathers' inner loop). r in scene units
    /// (|r| is used; NaN or inf give 0). Always finite and >= 0. Accuracy vs RdDouble: < 1e-5
    /// relative (about 1e-7 (1 + sigma_tr d_r)) wherever the value is a normal float. Per channel
    /// it falls back to the double path when sigma_tr d_r > 40 (R_d < ~1e-17 of its peak), when
    /// r > 1e6 z_r, when the float result is below 1e-30 (intermediates near FLT_MIN), or for
    /// z_r outside [1e-6, 1e6] (sigma_t' outside ~[1e-6, 1e6]); values below FLT_MIN round to
    /// denormals/0. Fitted profiles: float unless every term's exponent exceeds 40, the result is
    /// below 1e-30, negative weights cancel (> 4 bits), or the constants are outside float range.
    RGB Rd(float r) const;
    /// Accurate double path of R_d(r) (cancellation-free fluence difference, no 0*inf). Finite,
    /// >= 0; underflows to 0 only where the true value is below ~1e-308.
    std::array<double, 3> RdDouble(double r) const;
    /// Upper bound of R_d(r) over all r >= d (paper Eq. 4 and Eq. 6 evaluate R_d at the shortest
    /// distance between bounding volumes). Monotone profiles: R_d(d) rounded up by a relative
    /// 2e-5 (covers float error). Fitted profiles with negative weights: a rigorous bound from a
    /// suffix-max table over a geometric grid (positive terms at the interval start, negative at
    /// its end) plus the positive terms as the tail. Values below FLT_MIN are the double bound
    /// rounded up. Non-increasing in d up to float rounding (~1e-6 relative).
    RGB RdUpperBound(float d) const;
    /// The kernel of Eq. (3) between an incident sample at x_i with unit normal n_i and an exit
    /// point x_o with unit normal n_o (normals point out of the medium), d = x_o - x_i, per
    /// channel, 1/scene-unit^2. Planar geometry (and fitted profiles, which have no sources):
    /// Rd(|d|). Oriented dipoles, with x_r = x_i - z_r n_i, x_v = x_i + z_v n_i, d_r =
    /// max(|x_o - x_r|, z_r), d_v = max(|x_o - x_v|, z_v) (the clamps never act on a plane and
    /// keep thin parts, where x_r can reach the far face, finite):
    ///   K = kPhi (e^{-s d_r}/d_r - e^{-s d_v}/d_v)
    ///     + kE ((x_o - x_r).n_o (1 + s d_r) e^{-s d_r}/d_r^3 - (x_o - x_v).n_o (1 + s d_v) e^{-s d_v}/d_v^3),
    /// clamped to >= 0 (s = sigma_tr; kPhi, kE the better dipole's fluence and flux weights).
    /// With a footprint (WithFootprint), within its switch distance: the footprint-averaged
    /// Rd(|d|) plus the oriented correction K - R_d,point(|d|) (0 on a plane), clamped to >= 0.
    /// On a plane (n_i = n_o = n, d.n = 0) this is Rd(|d|) up to float rounding. Float fast path
    /// (the three channels at once in four-lane loops the compiler vectorises, with an e^-x
    /// within 2 ulp) with the same double fallbacks as Rd. NaN/inf input gives 0.
    RGB Kernel(Vec3f d, Vec3f ni, Vec3f no) const;
    /// The same in double (tests, brute-force checks).
    std::array<double, 3> KernelDouble(const std::array<double, 3> &d, const std::array<double, 3> &ni,
                                       const std::array<double, 3> &no) const;
    /// The kernel averaged over incident positions x_i spread about a representative with
    /// covariance `cov` (normals fixed at ni), to second order: the Taylor expansion
    ///     E[K(x_o - x_i)] = K(d) + 1/2 tr(H_K(d) cov) + O(|x_i - P|^3),
    /// H_K the Hessian of the unclamped kernel with respect to d (d = x_o - P). Pass 2 and the
    /// Jensen-Buhler gather estimate a cluster C by KernelSpread(x - P_C, n_C, n_x, cov_C) Phi_C:
    /// K(x - P_C) Phi_C alone underestimates the sum of a convex kernel (Jensen's inequality).
    /// Oriented dipoles: the Hessian of each source term, with r = d + z_r n_i, rho = |r|,
    /// c = r.n_o, f(x) = e^{-sx}/x, g(x) = (1 + sx) e^{-sx}/x^3, u = r/rho,
    ///     H[f(|r|)] = f'' u u^T + (f'/rho)(I - u u^T),
    ///     H[c g(|r|)] = g' (n_o u^T + u n_o^T) + c (g'' u u^T + (g'/rho)(I - u u^T)),
    /// (a source whose distance is clamped to its depth contributes no curvature). Planar dipoles:
    /// the Hessian of the radial R_d(|d|), R_d'' u u^T + (R_d'/|d|)(I - u u^T). Returns
    /// max(0, K_unclamped + 1/2 tr(H cov)) per channel; Kernel(d, ni, no) itself where the
    /// expansion is not applied: cov = 0, a cluster not well separated from x_o (4 tr(cov) >
    /// |d|^2: its rms radius above half the distance, where the series does not converge),
    /// fitted profiles, within a footprint's switch distance
    /// (there the footprint-averaged R_d already stands for the sample's neighbourhood, and such
    /// near clusters are refined), channels evaluated in double by Kernel (their value is below
    /// ~1e-17 of the peak). Float path in SSE lanes as Kernel's.
    RGB KernelSpread(Vec3f d, Vec3f ni, Vec3f no, const SymMat3f &cov) const;
    /// The second-order term 1/2 tr(H_K(d) cov) alone, in double, per channel (tests; 0 where
    /// KernelSpread does not apply it).
    std::array<double, 3> KernelSecondOrderDouble(const std::array<double, 3> &d,
                                                  const std::array<double, 3> &ni,
                                                  const std::array<double, 3> &no,
                                                  const std::array<double, 6> &cov) const;
    /// Upper bound of Kernel() over all |d| >= dist and all unit normals: what the passes'
    /// bounds (Eq. 4, Eq. 6, the maximal BSSRDF vector) evaluate. Planar: RdUpperBound(dist).
    /// Oriented: with a = max(z_r, dist - z_r), b = max(z_v, dist - z_v) (so d_r >= a, d_v >= b
    /// by the triangle inequality) and |(x_o - x_s).n_o| <= d_s, the bound
    /// kPhi e^{-s a}/a + kE ((1 + s a) e^{-s a}/a^2 + (1 + s b) e^{-s b}/b^2), rounded up; plus
    /// RdUpperBound(dist) within a footprint's switch distance. Non-increasing in dist.
    RGB KernelUpperBound(float dist) const;
    /// Upper bound of Kernel() over every pair in `range` (a true bound, float evaluation of
    /// Kernel included), never above KernelUpperBound(range.dist). Planar and fitted profiles:
    /// RdUpperBound(range.dist). Oriented: u = |x_o - x_r| >= a = max(dist - z_r, sqrt(dist^2 +
    /// 2 z_r hMin + z_r^2)), w = |x_o - x_v| >= b = max(dist - z_v, sqrt(dist^2 - 2 z_v hMax +
    /// z_v^2)); where a >= z_r and b >= z_v (the kernel's clamps are inactive), with
    /// w^2 - u^2 = (z_v + z_r)(z_v - z_r - 2 d.n_i), f(x) = e^{-sx}/x and g(x) =
    /// (1 + sx) e^{-sx}/x^3 (both decreasing), the kernel is kPhi (f(u) - f(w)) + kE ((d.n_o)
    /// (g(u) - g(w)) + (n_i.n_o)(z_r g(u) + z_v g(w))), bounded term by term with the mean value
    /// theorem: the fluence difference by min(f(a), |f'(a)| (z_v + z_r) max(0, z_v - z_r -
    /// 2 hMin) / (a + b)), |g(u) - g(w)| by min(g(m), |g'(m)| (z_v + z_r) max|z_v - z_r - 2h| /
    /// (a + b)) with m = min(a, b), the last term by max(0, qMax) (z_r g(a) + z_v g(b)). So on a
    /// nearly planar cluster (d.n_i, d.n_o near 0) the bound is close to R_d's, where the
    /// all-normals bound is ~dist / z_r looser. Plus an absolute allowance for float rounding of
    /// Kernel's difference terms; plus RdUpperBound(dist) within a footprint's switch distance.
    /// The one bound that knows the normals: Arbree's Eq. 6 and pass 2's `normalCones` evaluate
    /// it through KernelPairRangeOf (dms/methods/gather_kernel.h).
    RGB KernelUpperBound(const KernelPairRange &range) const;
    /// A copy whose Kernel() sees `g` (fitted profiles keep Planar: they have no sources).
    DiffusionProfile WithGeometry(KernelGeometry g) const;
    /// The geometry Kernel() sees.
    KernelGeometry Geometry() const { return geometry; }

    /// Closed-form integral over the plane of R_d (int 2 pi r R_d dr), per channel. Dipoles: the
    /// Jensen & Buhler / Hery closed forms (expm1 forms; finite at alpha' = 1, where both equal 1;
    /// clamped to <= 1 against rounding); fitted: sum w_i (Burley: A, the integral without the
    /// r >= 1e-2 d clamp, which removes ~0.25%).
    RGB TotalReflectance() const;
    /// The same in double.
    std::array<double, 3> TotalReflectanceDouble() const;
    /// n_medium / n_outside.
    float Eta() const { return eta; }
    /// 1/sigma_t' per channel (fitted: the value given in FittedProfileParams). Use it to choose
    /// the surface-sample spacing. Scene units. +inf never (sigma_t' > 0 is enforced).
    RGB MeanFreePath() const { return mfp; }
    /// 1/sigma_tr per channel for dipoles (+inf where sigma_a = 0); fitted profiles: their tail
    /// length (Burley d, the largest exp-sum s_i, sqrt of the largest variance).
    RGB DiffuseMeanFreePath() const { return dmfp; }
    /// Truncation radius: the smallest r_c such that, for every channel c, R_c(r) < relEps *
    /// R_c(0) for all r >= r_c (using the upper bound, so it is valid for non-monotone fits too,
    /// where R_c(0) is replaced by the bound at 0, i.e. the channel's peak).
    /// The max over the channels, in scene units; 0 if the profile is identically 0. Computed by
    /// doubling then bisection (relative accuracy 1e-7). relEps in (0, 1) (else 1e-4 is used).
    float MaxRadius(float relEps = 1e-4f) const;
    ProfileModel Model() const { return model; }
    /// Moments mode the profile was built with (fitted: Exact).
    MomentsMode Moments() const { return moments; }
    /// The exit-side normalisation constant 1 - 2C1(1/eta) (external moment), in the profile's
    /// moments mode (exact if the fit is out of (0, 1]). ExitFactor(..., Normalized) divides by it.
    float ExitNormalizationConstant() const { return exitNorm; }

    /// The parameters a fitted profile was built from; nullptr for dipoles.
    const FittedProfileParams *FittedParams() const;

    /// Unreduced coefficients for the single-scattering term, or nullptr if the medium has none
    /// (then single scattering is skipped for it). Dipoles built by Create() from reduced
    /// coefficients carry {sigma_a, sigma_s', g = 0}: the similarity relation sigma_s' =
    /// sigma_s (1 - g) with an isotropic phase function, exact for isotropic media and the
    /// usual stand-in for measured reduced data (Jensen et al. 2001's tables). Fitted profiles
    /// carry none: their fit may already contain single scattering, and they know no
    /// coefficients; attach them with WithScattering() if the medium's are known.
    const ScatteringCoefficients *Scattering() const { return hasScattering ? &scattering : nullptr; }
    /// A copy with the given unreduced coefficients (e.g. sigma_s and g of a pbrt-v4 material).
    /// Throws std::invalid_argument if !c.IsValid(). Does not change R_d.
    DiffusionProfile WithScattering(const ScatteringCoefficients &c) const;
    /// A copy without single-scattering coefficients.
    DiffusionProfile WithoutScattering() const;
    /// The gather kernel of surface samples that stand for a disk of radius `radius` (scene
    /// units, > 0): a copy of this profile whose Rd(d) is, for d below FootprintSwitchDistance(),
    /// the average of the point profile over a disk of radius `radius` whose centre is at
    /// distance d (the disk in the plane through the evaluation point; tabulated by quadrature,
    /// linear interpolation with step radius/32, < 1e-4 relative), and the point profile R_d(d)
    /// beyond. The switch distance is the smallest tabulated d >= 2 radius at which switching
    /// loses at most `switchTolerance` of every channel's total reflectance: for uniform
    /// irradiance on a plane the kernel then integrates to TotalReflectance() within that
    /// fraction (disk averaging preserves the integral; the point tail does not carry the
    /// disk average's excess). RdUpperBound stays a true bound of this kernel, and tight: below the
    /// switch it is the largest table entry at or beyond d's interval, at least the point bound
    /// at the switch distance (which bounds the point tail). RdDouble, MaxRadius and the totals
    /// follow the same kernel (totals: the point profile's). Applying it to a profile with a
    /// footprint replaces the footprint. Throws std::invalid_argument on a non-positive or
    /// non-finite radius or a tolerance outside (0, 1).
    DiffusionProfile WithFootprint(float radius, float switchTolerance = 1e-3f) const;
    /// The same profile without footprint (the point kernel).
    DiffusionProfile PointProfile() const;
    /// Footprint radius (0: point kernel).
    float FootprintRadius() const;
    /// Distance from which the footprint kernel is the point profile (0: point kernel).
    float FootprintSwitchDistance() const;
    /// Relative change of each channel's plane integral caused by the switch (signed, |.| <=
    /// switchTolerance); 0 for the point kernel.
    RGB FootprintSwitchError() const;

  private:
    friend struct detail::ProfileAccess;
    DiffusionProfile() = default;
    float RdChannelFloat(int c, float r) const;
    double RdChannelDouble(int c, double r) const;
    double PointRdChannelDouble(int c, double r) const;  ///< without footprint
    double UpperBoundChannel(int c, double d) const;
    double OrientedBoundChannel(int c, double d) const;
    double OrientedRangeBoundChannel(int c, const KernelPairRange &range) const;

    ProfileModel model = ProfileModel::BetterDipole;
    KernelGeometry geometry = KernelGeometry::Planar;
    MomentsMode moments = MomentsMode::Exact;
    float eta = 1.33f;
    float exitNorm = 1.f;
    RGB mfp, dmfp, total;
    std::array<double, 3> totalD{};
    std::array<detail::DipoleChannelF, 3> dipoleF{};
    std::array<detail::DipoleChannelD, 3> dipoleD{};
    std::shared_ptr<const detail::FittedData> fitted;
    ScatteringCoefficients scattering;
    bool hasScattering = false;
    std::shared_ptr<const detail::FootprintData> footprint;
};

/// The exit factor of Eq. (3), shared by all methods: (1/pi) F_t(eta, cosThetaO), divided by
/// p.ExitNormalizationConstant() if norm == Normalized. cosThetaO: cosine of the outgoing direction
/// with the surface normal (outside, |cos| is used). Units 1/sr.
DMS_DIFFUSION_EXPORT float ExitFactor(const DiffusionProfile &p, float cosThetaO,
                                      ExitNormalization norm);

/// Entry transmittance F_t(eta, w_i) = 1 - F_r for light arriving from outside at cosThetaI
/// (|cos| is used); eta = n_medium / n_outside. Dimensionless, in [0, 1].
DMS_DIFFUSION_EXPORT float EntryTransmittance(float eta, float cosThetaI);

}  // namespace dms

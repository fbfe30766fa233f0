// dms/diffusion/media.h: measured scattering media (Jensen et al. 2001; Narasimhan et al. 2006) with
// pbrt-v4's names, and conversions between coefficient parametrisations.
//
// Table units: mm^-1, reduced coefficients (sigma_s' = sigma_s (1 - g), use g = 0), eta per row as
// published (Jensen rows 1.3 except Marble 1.5; Narasimhan rows 1.33). Scale convention (pbrt-v4
// `scale`, Mitsuba `scale`): coefficient in 1/scene-unit = table value * scale, so a scene
// modelled in metres uses scale = 1000.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>

#include <dms/diffusion/export.h>
#include <dms/diffusion/profile.h>
#include <dms/spectrum.h>

namespace dms {

/// One row of the measured tables.
struct MeasuredMedium {
    std::string_view name;   ///< pbrt-v4 name, e.g. "Marble", "Skin1", "Regular Milk"
    RGB sigma_a;             ///< absorption, mm^-1 (float copy of sigma_a64)
    RGB sigma_s_prime;       ///< reduced scattering, mm^-1 (float copy of sigma_s_prime64)
    float eta = 1.3f;        ///< n_medium / n_outside for this row
    std::string_view source; ///< "Jensen et al. 2001" or "Narasimhan et al. 2006" (+ caveats)
    std::array<double, 3> sigma_a64{};        ///< the table's decimal values in double
    std::array<double, 3> sigma_s_prime64{};  ///< the table's decimal values in double
    double eta64 = 1.3;                       ///< eta in double
};

/// Looks up a medium by its exact (case-sensitive) pbrt-v4 name; nullopt if unknown.
DMS_DIFFUSION_EXPORT std::optional<MeasuredMedium> FindMeasuredMedium(std::string_view name);
/// All rows: the 12 Jensen 2001 media, then the 35 Narasimhan 2006 media (pbrt-v4 values).
DMS_DIFFUSION_EXPORT std::span<const MeasuredMedium> MeasuredMedia();

/// Coefficients in 1/scene-unit: sigma * scale (scale = 1 for a scene in mm, 1000 for metres),
/// eta of the row. Throws std::invalid_argument if scale is not
/// finite or <= 0.
DMS_DIFFUSION_EXPORT MediumCoefficients ScaleCoefficients(const MeasuredMedium &m, float scale);
/// The same in double from the table's decimal values.
DMS_DIFFUSION_EXPORT MediumCoefficientsDouble ScaleCoefficientsDouble(const MeasuredMedium &m,
                                                                      double scale);

/// sigma_s' = sigma_s (1 - g) per channel (g in (-1, 1)).
DMS_DIFFUSION_EXPORT RGB ReducedScattering(RGB sigma_s, RGB g);
/// (sigma_a, sigma_s, g) -> reduced coefficients. Throws std::invalid_argument for |g| >= 1,
/// negative or non-finite inputs.
DMS_DIFFUSION_EXPORT MediumCoefficients FromScatteringAndAnisotropy(RGB sigma_a, RGB sigma_s, RGB g,
                                                                    float eta);

/// Which length "mean free path" means in the appearance parametrisation.
enum class MeanFreePathKind {
    Transport,  ///< 1/sigma_t' (pbrt-v4 SubsurfaceFromDiffuse's "mfp" for reduced coefficients)
    Diffuse     ///< 1/sigma_tr (Jensen & Buhler 2002's diffuse mean free path l_d)
};

/// Options of the appearance inversion.
struct DMS_DIFFUSION_EXPORT DiffuseInversionOptions {
    ProfileModel model = ProfileModel::BetterDipole;  ///< whose total reflectance is inverted
    MomentsMode moments = MomentsMode::Exact;         ///< moments for its boundary condition
    MeanFreePathKind mfpKind = MeanFreePathKind::Transport;  ///< meaning of the given mfp
    bool IsValid(std::string *why) const;
};

/// Total diffuse reflectance of a semi-infinite medium as a function of the reduced albedo alone
/// (it is scale invariant): the closed-form total of `model` at alpha' in [0, 1], eta > 0.
DMS_DIFFUSION_EXPORT double TotalReflectanceFromAlbedo(double alphaPrime, double eta,
                                                       ProfileModel model,
                                                       MomentsMode moments = MomentsMode::Exact);

/// Inverts (diffuse albedo = total reflectance R_d in [0, 1], mean free path > 0) per channel to
/// coefficients, by bisection (64 steps) in u = sqrt(1 - alpha') on the model's closed-form total,
/// which is monotone in alpha' (Jensen et al. 2001; d'Eon 2012). Albedo at or above the model's
/// total at alpha' = 1 (1 for both dipoles) gives alpha' = 1 (sigma_a = 0) with Transport; with
/// Diffuse, alpha' is capped at 1 - 1e-12 so that sigma_tr stays > 0. Albedo 0 gives alpha' = 0.
/// Throws std::invalid_argument on albedo outside [0, 1], mfp <= 0, non-finite input or invalid
/// options.
DMS_DIFFUSION_EXPORT MediumCoefficientsDouble CoefficientsFromDiffuse(
    const std::array<double, 3> &albedo, const std::array<double, 3> &mfp, double eta,
    const DiffuseInversionOptions &options = {});

/// The forward direction: per channel the model's total reflectance and the mean free path of the
/// requested kind (Diffuse: 1/sigma_tr, +inf if sigma_a = 0). Throws like DiffusionProfile::Create.
struct DiffuseAppearance {
    std::array<double, 3> albedo{};  ///< total diffuse reflectance
    std::array<double, 3> mfp{};     ///< mean free path of the requested kind, scene units
};
DMS_DIFFUSION_EXPORT DiffuseAppearance DiffuseFromCoefficients(
    const MediumCoefficientsDouble &c, const DiffuseInversionOptions &options = {});

}  // namespace dms

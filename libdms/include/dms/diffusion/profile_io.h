// dms/diffusion/profile_io.h: reading and writing fitted-profile files (the JSON files `dms_fit fit`
// writes and renderers load: `Material "subsurface" "string profile" "marble.json"`).
//
// File format (JSON object, versioned; docs/profile_format.md has an example):
//   "format": "dms-profile"          required, identifies the file
//   "version": 1                     required integer; files newer than kProfileFileVersion are
//                                    rejected with a clear message
//   "model": "burley"|"exp-sum"|"gauss-sum"               required
//   "eta": n_medium / n_outside                          required, > 0
//   "length_unit": "mm" | "scene" | ...                  unit of every length in the file
//   "channels": [R, G, B] each {                         required, exactly 3
//       "weights": [w_i], "scales": [s_i or v_i],        required (see FittedProfileParams)
//       "mean_free_path": 1/sigma_t' (length unit)       required, > 0
//       "sigma_a", "sigma_s_prime": the fitted medium's coefficients (1/length unit)
//       "reference_total": the reference profile's total diffuse reflectance
//       "fit": {"max_rel_error", "rms_rel_error", "energy_rel_error", "radius_range": [lo, hi],
//               "iterations", "termination"}            quality of the fit (informational)
//   }
//   optional: "medium", "reference_model", "moments", "scale", "generator", "scale_meaning"
// Unknown keys are ignored (forward compatibility within a version).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <dms/diffusion/export.h>
#include <dms/diffusion/profile.h>

namespace dms {

/// The newest profile-file version this library reads and the one it writes.
inline constexpr int kProfileFileVersion = 1;

/// How well one channel was fitted, as measured by dms_fit after solving (informational: a
/// renderer does not need it).
struct ProfileFitQuality {
    double maxRelError = 0;    ///< max |r R_fit(r) / (r R_ref(r)) - 1| over the radius range
    double rmsRelError = 0;    ///< RMS of the same over log-spaced radii of the range
    double energyRelError = 0; ///< (sum of weights - reference total) / reference total
    double radiusMin = 0;      ///< the fitted radius range, length unit of the file
    double radiusMax = 0;
    int iterations = 0;        ///< Ceres iterations
    std::string termination;   ///< Ceres termination type ("CONVERGENCE", ...)
};

/// One channel of a profile file.
struct ProfileFileChannel {
    std::vector<double> weights;  ///< as FittedChannel::weights
    std::vector<double> scales;   ///< as FittedChannel::scales, in the file's length unit (^2)
    double meanFreePath = 1;      ///< 1/sigma_t' of the fitted medium, length unit, > 0
    double sigma_a = 0;           ///< fitted medium, 1/length unit (informational)
    double sigma_s_prime = 0;     ///< fitted medium, 1/length unit (informational)
    double referenceTotal = 0;    ///< total diffuse reflectance of the reference profile
    ProfileFitQuality quality;
};

/// The content of a profile file.
struct DMS_DIFFUSION_EXPORT ProfileFile {
    int version = kProfileFileVersion;
    FittedModel model = FittedModel::GaussSum;
    double eta = 1.33;                      ///< n_medium / n_outside, > 0
    std::string medium;                     ///< measured-medium name; "" for user coefficients
    std::string referenceModel = "better-dipole";  ///< the profile that was fitted
    std::string moments = "exact";          ///< Fresnel moments of the reference ("exact"/"fit")
    std::string lengthUnit = "mm";          ///< unit of all lengths ("scene" if unknown)
    double scale = 1;                       ///< pbrt-style coefficient scale applied to the medium
    std::string generator;                  ///< program that wrote it, e.g. "dms_fit 0.1.0"
    std::array<ProfileFileChannel, 3> channels;

    /// The renderer's view: model, weights, scales, float eta and mean free path.
    FittedProfileParams Params() const;
    /// Params().IsValid(), finite quality numbers, version in [1, kProfileFileVersion].
    bool IsValid(std::string *why) const;
};

/// "burley", "exp-sum", "gauss-sum".
DMS_DIFFUSION_EXPORT const char *FittedModelName(FittedModel m);
/// Parses a FittedModelName; returns false (and leaves *m alone) for anything else.
DMS_DIFFUSION_EXPORT bool ParseFittedModel(std::string_view name, FittedModel *m);

/// Serialises to the JSON text described above (2-space indented, doubles round-trip exactly).
/// Throws std::invalid_argument if !f.IsValid().
DMS_DIFFUSION_EXPORT std::string ProfileFileToJson(const ProfileFile &f);
/// Parses JSON text. `origin` names the source in error messages. Throws std::runtime_error
/// ("<origin>: <what is wrong>") on malformed JSON, a missing/ill-typed required key, a wrong
/// "format", a version newer than kProfileFileVersion, or invalid parameters.
DMS_DIFFUSION_EXPORT ProfileFile ProfileFileFromJson(std::string_view json,
                                                     std::string_view origin = "<string>");
/// Writes ProfileFileToJson(f) to path. Throws std::runtime_error if the file cannot be written.
DMS_DIFFUSION_EXPORT void WriteProfileFile(const std::string &path, const ProfileFile &f);
/// Reads and parses a file. Throws std::runtime_error (with the path) on any failure.
DMS_DIFFUSION_EXPORT ProfileFile ReadProfileFile(const std::string &path);
/// Convenience for renderers: ReadProfileFile(path).Params().
DMS_DIFFUSION_EXPORT FittedProfileParams LoadFittedProfile(const std::string &path);

}  // namespace dms

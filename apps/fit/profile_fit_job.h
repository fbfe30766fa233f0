// profile_fit_job.h: one `dms_fit fit` run as data: the medium and options (FitJob), the three
// channel fits with their quality checks and the profile file to write (FitJobResult). The
// command (fit_command.cpp) only parses, prints and writes; tests drive RunFitJob directly.
#pragma once

#include <array>
#include <limits>
#include <string>

#include <dms/diffusion/profile.h>
#include <dms/diffusion/profile_io.h>

#include "fit_args.h"
#include "fitting.h"

namespace dms::fit {

struct FitJob {
    std::string medium;                     ///< measured-medium name, "" for user coefficients
    MediumCoefficientsDouble coefficients;  ///< reduced coefficients, 1/length unit (scaled)
    double scale = 1;                       ///< the scale already applied to `coefficients`
    std::string lengthUnit = "scene";       ///< "mm" for table media at scale 1
    FitOptions options;                     ///< model, terms, fit range
    /// Acceptance: max relative error of r R_d(r) over the range (NaN: the model's default,
    /// DefaultMaxRelErrorTolerance) and |energy error| (sum w vs the closed-form total).
    double maxRelError = std::numeric_limits<double>::quiet_NaN();
    double maxEnergyError = 0.01;
};

struct FitJobResult {
    FitJob job;
    std::array<ChannelFit, 3> fits;           ///< optical units
    std::array<double, 3> sigma_t_prime{};    ///< 1/length unit
    std::array<double, 3> alphaPrime{};
    /// Max relative error re-measured in scene units through the library: DiffusionProfile::
    /// FromFitted(file.Params()) against DiffusionProfile::Create(BetterDipole, coefficients).
    std::array<double, 3> libraryMaxRelError{};
    double maxRelErrorTolerance = 0;          ///< the tolerance applied
    ProfileFile file;                         ///< what `--out` receives (scene units)
    bool ok = false;                          ///< every channel within the tolerances
    std::string message;                      ///< why not
};

/// Builds a job from parsed `dms_fit fit` options; throws ArgError on bad input.
FitJob FitJobFromArgs(const FitArgs &a);
/// Runs the three fits and the checks. Throws std::invalid_argument for invalid options or a
/// channel without a medium (sigma_a + sigma_s' = 0); a fit outside tolerance is ok = false.
FitJobResult RunFitJob(const FitJob &job);
/// The human-readable report the command prints.
std::string DescribeFitJob(const FitJobResult &r);
/// JSON for scripts/plot_profile.py: per channel r, r R_ref(r), r R_fit(r) on a log grid
/// (scene units), the fit range and the errors.
std::string PlotData(const FitJobResult &r);

}  // namespace dms::fit

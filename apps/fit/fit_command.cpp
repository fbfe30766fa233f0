// dms_fit fit: fits a compact profile (burley, exp-sum, gauss-sum) to the better dipole of a
// medium, per channel, with Ceres (fitting.h), checks the result through the library's fitted
// profile, and writes a versioned profile file (dms/diffusion/profile_io.h).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include <dms/diffusion/media.h>
#include <dms/diffusion/profile.h>
#include <dms/diffusion/profile_io.h>
#include <dms/version.h>

#include "commands.h"
#include "fit_args.h"
#include "fitting.h"
#include "profile_fit_job.h"

namespace dms::fit {
namespace {

constexpr const char *kFooter =
    "Fits, per channel, a compact profile to the better dipole (d'Eon 2012, exact Fresnel\n"
    "moments) of the medium, with Ceres, and writes it as a profile file (JSON; see\n"
    "docs/profile_format.md). The models:\n"
    "  burley:    R = A (e^{-r/d} + e^{-r/(3d)}) / (8 pi d r), A = total\n"
    "  exp-sum:   R = sum w_i e^{-r/s_i} / (2 pi s_i^2)\n"
    "  gauss-sum: R = sum w_i e^{-r^2/(2 v_i)} / (2 pi v_i)\n"
    "The fit works in optical units (rho = sigma_t' r), where the relative error of r R_d(r)\n"
    "at log-spaced radii is minimised and the total is kept exactly (weights on a sphere\n"
    "manifold). Default --max-rel-error: gauss-sum 0.05; exp-sum 0.25, as positive\n"
    "exponentials cannot follow the dipole's flat core; burley 20, its 1/r core makes the max\n"
    "error meaningless (judge it by RMS and energy). Exit status 0 on success; 1 on bad input\n"
    "or a fit outside the tolerances (the file is then not written).";

/// Quotes a path for /bin/sh.
std::string ShellQuote(const std::string &s) {
    std::string out = "'";
    for (char ch : s) {
        if (ch == '\'') out += "'\\''";
        else out += ch;
    }
    return out + "'";
}

/// $DMS_PLOT_SCRIPT, else the installed copy (<prefix>/share/dms/scripts/plot_profile.py, found
/// relative to the running executable), else the source tree's scripts/plot_profile.py.
std::string PlotScriptPath() {
    if (const char *env = std::getenv("DMS_PLOT_SCRIPT")) return env;
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const std::filesystem::path installed =
            exe.parent_path() / ".." / "share" / "dms" / "scripts" / "plot_profile.py";
        if (std::filesystem::exists(installed, ec)) return installed.lexically_normal().string();
    }
    return DMS_SOURCE_SCRIPTS_DIR "/plot_profile.py";
}

/// $DMS_PYTHON, else the system interpreter (which has python3-matplotlib on Debian), else
/// whatever python3 is on PATH.
std::string PythonInterpreter() {
    if (const char *env = std::getenv("DMS_PYTHON")) return env;
    if (std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3";
    return "python3";
}

void Plot(const FitJobResult &job, const std::string &png) {
    const std::string data = PlotData(job);
    std::filesystem::path tmp = std::filesystem::path(png).string() + ".plotdata.json";
    {
        std::ofstream out(tmp);
        out << data;
        if (!out) throw std::runtime_error(tmp.string() + ": cannot write plot data");
    }
    const std::string cmd = ShellQuote(PythonInterpreter()) + " " + ShellQuote(PlotScriptPath()) + " " +
                            ShellQuote(tmp.string()) + " " + ShellQuote(png);
    const int rc = std::system(cmd.c_str());
    std::filesystem::remove(tmp);
    if (rc != 0) throw std::runtime_error("plotting failed (needs python3 with matplotlib; set DMS_PYTHON "
                                 "to choose the interpreter): " + cmd);
}

int Fit(const FitArgs &a) {
    if (a.listMedia) {  // one pbrt-v4 name per line (scripts/make-profiles.sh)
        for (const MeasuredMedium &m : MeasuredMedia())
            std::printf("%.*s\n", int(m.name.size()), m.name.data());
        return 0;
    }
    FitJob job = FitJobFromArgs(a);
    if (!a.out) throw ArgError("--out PROFILE.json is required");

    FitJobResult r = RunFitJob(job);
    std::printf("%s", DescribeFitJob(r).c_str());
    if (!r.ok) {
        std::fprintf(stderr, "dms_fit fit: error: %s\n", r.message.c_str());
        return 1;
    }
    WriteProfileFile(*a.out, r.file);
    std::printf("wrote %s\n", a.out->c_str());
    if (a.plot) {
        Plot(r, *a.plot);
        std::printf("wrote %s\n", a.plot->c_str());
    }
    return 0;
}

}  // namespace

CLI::App *AddFitCommand(CLI::App &app, FitArgs &a) {
    CLI::App *cmd = app.add_subcommand(
        "fit", "fit a compact profile (burley, exp-sum, gauss-sum) with Ceres");
    cmd->footer(kFooter);
    cmd->add_option("--medium", a.medium,
                    "a measured medium by its pbrt-v4 name (e.g. Marble, Skin1, 'Regular Milk'; "
                    "coefficients in mm^-1, eta of the table row)");
    cmd->add_option("--sigma-a", a.sigmaA, "absorption coefficient, 1/scene-unit (r,g,b or one value)")
        ->check(RgbTriple());
    cmd->add_option("--sigma-s-prime", a.sigmaSPrime,
                    "reduced scattering coefficient, 1/scene-unit (r,g,b or one value)")
        ->check(RgbTriple());
    cmd->add_option("--eta", a.eta, "n_medium / n_outside (default: the medium's, else 1.33)")
        ->check(FiniteNumber());
    cmd->add_option("--scale", a.scale,
                    "multiplies the coefficients (pbrt 'scale'; 1000 for a table medium in a "
                    "scene modelled in metres; default 1)")
        ->check(FiniteNumber());
    cmd->add_option("--model", a.model, "burley, exp-sum or gauss-sum")
        ->check(CLI::IsMember({"burley", "exp-sum", "gauss-sum"}));
    cmd->add_option("--terms", a.terms,
                    "terms of exp-sum / gauss-sum, 1..8 (default: gauss-sum 8, exp-sum 6; "
                    "burley: 1)");
    cmd->add_option("--out", a.out, "the profile file to write (JSON)");
    cmd->add_option("--plot", a.plot,
                    "also draw r R_d(r) of reference and fit per channel (log-log) to a PNG "
                    "(python3 + matplotlib, scripts/plot_profile.py or $DMS_PLOT_SCRIPT)");
    cmd->add_option("--energy-range", a.energyRange,
                    "LO,HI: fit radii span the radii enclosing these fractions of each "
                    "channel's total diffuse reflectance (default 0.001,0.999)")
        ->check(NumberList());
    cmd->add_option("--max-rel-error", a.maxRelError,
                    "fail if the max relative error of r R_d(r) over that range exceeds T "
                    "(default: per model, see below)")
        ->check(FiniteNumber());
    cmd->add_option("--max-energy-error", a.maxEnergyError,
                    "fail if |sum w - total| / total exceeds T (default 0.01)")
        ->check(FiniteNumber());
    cmd->add_flag("--list-media", a.listMedia, "print the names of the measured media and exit");
    return cmd;
}

int RunFit(const FitArgs &a) {
    try {
        return Fit(a);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "dms_fit fit: error: %s\n", e.what());
        return 1;
    }
}

}  // namespace dms::fit

// Subcommands of dms_fit. Each has its raw options (filled by CLI11 when the command line is
// parsed), an Add*Command that declares the subcommand and its options on the application, and
// a Run* that checks the options together, does the work, prints its results to stdout and its
// errors (one line, "dms_fit <cmd>: error: ...") to stderr, and returns the process exit code
// (0 success, 1 bad input or failed fit).
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "fit_args.h"

namespace dms::fit {

/// dms_fit eval (eval_command.cpp).
struct EvalArgs {
    std::optional<std::string> medium, profile, sigmaA, sigmaSPrime, model;
    std::optional<double> eta, scale;
    std::string moments = "exact";
    std::string radii;
    bool json = false;
};
CLI::App *AddEvalCommand(CLI::App &app, EvalArgs &a);
int RunEval(const EvalArgs &a);

/// dms_fit fit (fit_command.cpp); FitArgs is in fit_args.h (profile_fit_job.h reads it).
CLI::App *AddFitCommand(CLI::App &app, FitArgs &a);
int RunFit(const FitArgs &a);

/// dms_fit invert (invert_command.cpp).
struct InvertArgs {
    std::string albedo, mfp;
    double eta = 1.3;
    std::string mfpKind = "transport";
    bool json = false;
};
CLI::App *AddInvertCommand(CLI::App &app, InvertArgs &a);
int RunInvert(const InvertArgs &a);

}  // namespace dms::fit

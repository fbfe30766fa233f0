// fit_args.h: the command line of dms_fit, shared by its subcommands. CLI11 does the parsing
// (subcommands, `--name value` and `--name=value`, unknown and repeated options, help); the
// helpers here add what CLI11 does not: strict finite numbers, r,g,b triples ("one value = all
// channels") and comma lists, each as a CLI11 validator and as a parser for the validated text.
// Errors meant for the user are thrown as ArgError.
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace dms::fit {

struct ArgError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Strict double parse of a whole string (finite, no trailing text); throws
/// ArgError("<what>: ...") on failure.
double ParseDoubleStrict(const std::string &text, const std::string &what);
/// "a,b,c,..." of strict doubles (at least one).
std::vector<double> ParseList(const std::string &text, const std::string &what);
/// "r,g,b" (three strict doubles) or a single number used for all three channels.
std::array<double, 3> ParseTriple(const std::string &text, const std::string &what);

/// CLI11 validators for the three forms above (the message names the option).
CLI::Validator FiniteNumber();
CLI::Validator NumberList();
CLI::Validator RgbTriple();

/// The medium options `eval` and `fit` share: a measured medium by name, or its coefficients;
/// eta and a scale of the coefficients. Declares --medium, --sigma-a, --sigma-s-prime, --eta and
/// --scale on `cmd`, with their checks, filling the given fields.
struct MediumOptionFields {
    std::optional<std::string> &medium, &sigmaA, &sigmaSPrime;
    std::optional<double> &eta, &scale;
};
void AddMediumOptions(CLI::App *cmd, const MediumOptionFields &f);

/// The raw options of `dms_fit fit`, as parsed (profile_fit_job.h turns them into a FitJob).
struct FitArgs {
    std::optional<std::string> medium, sigmaA, sigmaSPrime, model, out, plot, energyRange;
    std::optional<double> eta, scale, maxRelError, maxEnergyError;
    std::optional<int> terms;
    bool listMedia = false;
};

}  // namespace dms::fit

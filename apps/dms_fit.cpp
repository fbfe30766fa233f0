// dms_fit: evaluates diffusion profiles, fits compact profiles to them with Ceres, and inverts
// an albedo and mean free path to coefficients. Thin: the command line (CLI11 subcommands
// eval | fit | invert, declared by apps/fit/*_command.cpp) and one call into the command.
#include <cstdio>
#include <cstring>
#include <string>

#include <CLI/CLI.hpp>

#include <dms/version.h>

#include "commands.h"

namespace {

void PrintVersion() {
    std::printf("dms_fit %s\nlibdms %s\nEmbree %s\nOpenEXR %s\n%s\nCeres %s\n", DMS_VERSION_STRING,
                dms::VersionString(), DMS_EMBREE_VERSION, DMS_OPENEXR_VERSION,
                dms::BuildDependencies(), DMS_CERES_VERSION);
}

}  // namespace

int main(int argc, char **argv) {
    CLI::App app{"Evaluates and fits diffusion profiles (run 'dms_fit <command> --help' for a "
                 "command's options).",
                 "dms_fit"};
    app.require_subcommand(1);
    bool version = false;
    app.add_flag("--version", version, "print the versions of libdms and its libraries");
    dms::fit::EvalArgs evalArgs;
    dms::fit::FitArgs fitArgs;
    dms::fit::InvertArgs invertArgs;
    CLI::App *eval = dms::fit::AddEvalCommand(app, evalArgs);
    CLI::App *fit = dms::fit::AddFitCommand(app, fitArgs);
    CLI::App *invert = dms::fit::AddInvertCommand(app, invertArgs);

    // --version alone needs no subcommand.
    if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
        PrintVersion();
        return 0;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp &) {
        std::printf("%s", app.help().c_str());  // the selected subcommand's help, if any
        return 0;
    } catch (const CLI::ParseError &e) {
        std::string who = "dms_fit";
        for (CLI::App *cmd : {eval, fit, invert})
            if (cmd->parsed()) who += " " + cmd->get_name();
        std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
        if (who == "dms_fit") std::fprintf(stderr, "%s", app.help().c_str());
        return 1;
    }
    if (*eval) return dms::fit::RunEval(evalArgs);
    if (*fit) return dms::fit::RunFit(fitArgs);
    return dms::fit::RunInvert(invertArgs);
}

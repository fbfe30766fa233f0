// dms_fit: evaluates diffusion profiles and fits compact profiles to them with Ceres.
#include <cstdio>
#include <string>
#include <vector>

#include <dms/version.h>

#include "commands.h"

namespace {

void PrintUsage(std::FILE *f) {
    std::fprintf(f,
                 "usage: dms_fit <command> [options]\n"
                 "  eval    evaluate R_d(r) and the total diffuse reflectance of a profile\n"
                 "  fit     fit a compact profile (burley, exp-sum, gauss-sum) with Ceres\n"
                 "  invert  find sigma_a, sigma_s' from diffuse albedo and mean free path\n"
                 "  --version, --help\n"
                 "Run 'dms_fit <command> --help' for a command's options.\n");
}

}  // namespace

int main(int argc, char **argv) {
    if (argc < 2) {
        PrintUsage(stderr);
        return 1;
    }
    std::string cmd = argv[1];
    std::vector<std::string> args(argv + 2, argv + argc);
    if (cmd == "--version") {
        std::printf("dms_fit %s\nlibdms %s\nEmbree %s\nOpenEXR %s\n%s\nCeres %s\n",
                    DMS_VERSION_STRING, dms::VersionString(), DMS_EMBREE_VERSION,
                    DMS_OPENEXR_VERSION, dms::BuildDependencies(), DMS_CERES_VERSION);
        return 0;
    }
    if (cmd == "--help" || cmd == "-h") {
        PrintUsage(stdout);
        return 0;
    }
    if (cmd == "eval") return dms::fit::RunEval(args);
    if (cmd == "fit") return dms::fit::RunFit(args);
    if (cmd == "invert") return dms::fit::RunInvert(args);
    std::fprintf(stderr, "dms_fit: error: unknown command '%s'\n", cmd.c_str());
    PrintUsage(stderr);
    return 1;
}

// dms_fit invert: reduced coefficients from a diffuse albedo and a mean free path (inversion.h).
#include <cstdio>
#include <exception>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "fit_args.h"
#include "inversion.h"

namespace dms::fit {
namespace {

constexpr const char *kFooter =
    "Finds, per channel, the reduced coefficients sigma_a, sigma_s' of a semi-infinite medium\n"
    "whose better-dipole total diffuse reflectance (exact Fresnel moments) equals --albedo and\n"
    "whose mean free path equals --mfp. Solved with Ceres (automatic derivatives) in\n"
    "x = logit(alpha'), then checked by evaluating the library's profile forward.\n"
    "--mfp-kind transport: mfp = 1/sigma_t' = 1/(sigma_a + sigma_s'), the 'mfp' of pbrt-v4's\n"
    "subsurface material for reduced coefficients (g = 0); diffuse: mfp = 1/sigma_tr, Jensen &\n"
    "Buhler 2002's diffuse mean free path (sigma_tr = sqrt(sigma_a / D),\n"
    "D = (2 sigma_a + sigma_s') / (3 sigma_t'^2)).\n"
    "Exit status 0 on success, 1 on bad input or a failed forward check.";

int Invert(const InvertArgs &a) {
    const auto albedo = ParseTriple(a.albedo, "--albedo");
    const auto mfp = ParseTriple(a.mfp, "--mfp");
    const double eta = a.eta;
    const MeanFreePathKind kind =
        a.mfpKind == "diffuse" ? MeanFreePathKind::Diffuse : MeanFreePathKind::Transport;
    const std::string &kindName = a.mfpKind;
    InversionResult r;
    try {
        r = InvertAppearance(albedo, mfp, eta, kind);
    } catch (const std::invalid_argument &e) {
        throw ArgError(e.what());
    }
    if (!r.ok) {
        std::fprintf(stderr, "dms_fit invert: error: %s\n", r.message.c_str());
        return 1;
    }
    if (a.json) {
        nlohmann::json j;
        j["model"] = "better-dipole";
        j["eta"] = eta;
        j["mfp_kind"] = kindName;
        for (const auto &ch : r.channels) {
            j["alpha_prime"].push_back(ch.alphaPrime);
            j["sigma_a"].push_back(ch.sigma_a);
            j["sigma_s_prime"].push_back(ch.sigma_s_prime);
            j["forward"]["albedo"].push_back(ch.albedoForward);
            j["forward"]["mfp"].push_back(ch.mfpForward);
            j["forward"]["albedo_error"].push_back(ch.albedoError);
            j["forward"]["mfp_rel_error"].push_back(ch.mfpRelError);
            j["alpha_prime_bisection"].push_back(ch.alphaPrimeBisection);
            j["iterations"].push_back(ch.iterations);
            j["termination"].push_back(ch.termination);
        }
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("better dipole, eta %.9g, exact Fresnel moments; mfp = %s\n", eta,
                kind == MeanFreePathKind::Transport ? "1/sigma_t' (transport)"
                                                    : "1/sigma_tr (diffuse)");
    const char *names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        const InversionChannel &ch = r.channels[c];
        std::printf("%s: albedo %.9g mfp %.9g -> alpha' %.17g sigma_a %.9g sigma_s' %.9g\n"
                    "   forward: albedo %.12g (error %.2g) mfp %.12g (rel. error %.2g); "
                    "bisection alpha' %.17g; %d iterations, %s\n",
                    names[c], albedo[c], mfp[c], ch.alphaPrime, ch.sigma_a,
                    ch.sigma_s_prime, ch.albedoForward, ch.albedoError, ch.mfpForward,
                    ch.mfpRelError, ch.alphaPrimeBisection, ch.iterations,
                    ch.termination.c_str());
    }
    return 0;
}

}  // namespace

CLI::App *AddInvertCommand(CLI::App &app, InvertArgs &a) {
    CLI::App *cmd = app.add_subcommand(
        "invert", "find sigma_a, sigma_s' from diffuse albedo and mean free path");
    cmd->footer(kFooter);
    cmd->add_option("--albedo", a.albedo,
                    "total diffuse reflectance R_d per channel in [0, 1] (r,g,b or one value; "
                    "0 gives sigma_s' = 0, 1 gives sigma_a = 0 exactly)")
        ->required()
        ->check(RgbTriple());
    cmd->add_option("--mfp", a.mfp,
                    "mean free path per channel, > 0, any length unit (the coefficients come "
                    "out in its inverse)")
        ->required()
        ->check(RgbTriple());
    cmd->add_option("--eta", a.eta, "n_medium / n_outside, > 0 (default 1.3)")
        ->check(FiniteNumber());
    cmd->add_option("--mfp-kind", a.mfpKind, "transport (default) or diffuse, see below")
        ->check(CLI::IsMember({"transport", "diffuse"}));
    cmd->add_flag("--json", a.json, "print the result as JSON");
    return cmd;
}

int RunInvert(const InvertArgs &a) {
    try {
        return Invert(a);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "dms_fit invert: error: %s\n", e.what());
        return 1;
    }
}

}  // namespace dms::fit

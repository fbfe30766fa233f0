// dms_fit invert: reduced coefficients from a diffuse albedo and a mean free path (inversion.h).
#include <cstdio>
#include <exception>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "fit_args.h"
#include "inversion.h"

namespace dms::fit {
namespace {

void PrintInvertUsage(std::FILE *f) {
    std::fprintf(
        f,
        "usage: dms_fit invert --albedo r,g,b --mfp r,g,b [--eta E] [--mfp-kind transport|diffuse]\n"
        "                      [--json]\n"
        "Finds, per channel, the reduced coefficients sigma_a, sigma_s' of a semi-infinite medium\n"
        "whose better-dipole total diffuse reflectance (exact Fresnel moments) equals --albedo and\n"
        "whose mean free path equals --mfp. Solved with Ceres (automatic derivatives) in\n"
        "x = logit(alpha'), then checked by evaluating the library's profile forward.\n"
        "  --albedo   total diffuse reflectance R_d per channel, in [0, 1] (one value = all)\n"
        "             0 gives sigma_s' = 0, 1 gives sigma_a = 0 exactly\n"
        "  --mfp      mean free path per channel, > 0, any length unit (the coefficients come out\n"
        "             in its inverse)\n"
        "  --mfp-kind transport (default): mfp = 1/sigma_t' = 1/(sigma_a + sigma_s'), the\n"
        "             'mfp' of pbrt-v4's subsurface material for reduced coefficients (g = 0)\n"
        "             diffuse: mfp = 1/sigma_tr, Jensen & Buhler 2002's diffuse mean free path\n"
        "             (sigma_tr = sqrt(sigma_a / D), D = (2 sigma_a + sigma_s') / (3 sigma_t'^2))\n"
        "  --eta      n_medium / n_outside, > 0 (default 1.3)\n"
        "  --json     print the result as JSON\n"
        "Exit status 0 on success, 1 on bad input or a failed forward check.\n");
}

int Invert(std::span<const std::string> args) {
    ParsedArgs a(args, {"albedo", "mfp", "eta", "mfp-kind"}, {"json", "help"});
    if (a.Has("help")) {
        PrintInvertUsage(stdout);
        return 0;
    }
    auto albedo = a.GetTriple("albedo");
    auto mfp = a.GetTriple("mfp");
    if (!albedo || !mfp) throw ArgError("--albedo and --mfp are required (see --help)");
    const double eta = a.GetDouble("eta").value_or(1.3);
    MeanFreePathKind kind = MeanFreePathKind::Transport;
    const std::string kindName = a.Get("mfp-kind").value_or("transport");
    if (kindName == "diffuse") kind = MeanFreePathKind::Diffuse;
    else if (kindName != "transport")
        throw ArgError("--mfp-kind must be 'transport' or 'diffuse', got '" + kindName + "'");
    InversionResult r;
    try {
        r = InvertAppearance(*albedo, *mfp, eta, kind);
    } catch (const std::invalid_argument &e) {
        throw ArgError(e.what());
    }
    if (!r.ok) {
        std::fprintf(stderr, "dms_fit invert: error: %s\n", r.message.c_str());
        return 1;
    }
    if (a.Has("json")) {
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
                    names[c], (*albedo)[c], (*mfp)[c], ch.alphaPrime, ch.sigma_a,
                    ch.sigma_s_prime, ch.albedoForward, ch.albedoError, ch.mfpForward,
                    ch.mfpRelError, ch.alphaPrimeBisection, ch.iterations,
                    ch.termination.c_str());
    }
    return 0;
}

}  // namespace

int RunInvert(std::span<const std::string> args) {
    try {
        return Invert(args);
    } catch (const ArgError &e) {
        std::fprintf(stderr, "dms_fit invert: error: %s\n", e.what());
        return 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "dms_fit invert: error: %s\n", e.what());
        return 1;
    }
}

}  // namespace dms::fit

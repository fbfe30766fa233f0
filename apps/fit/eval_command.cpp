// dms_fit eval: evaluates R_d(r) of a diffusion profile at given radii and its total diffuse
// reflectance, using the library's accurate double path.
//
//   dms_fit eval (--medium NAME | --sigma-a r,g,b --sigma-s-prime r,g,b) [--eta E] [--scale S]
//                --model dipole|better-dipole [--moments exact|fit] --radii r1,r2,... [--json]
//
// Structure: ParseEvalArgs (strings -> EvalArgs), BuildProfile (EvalArgs -> DiffusionProfile; the
// one place a new profile source such as --profile FILE.json plugs in), then Print*.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include <dms/media.h>
#include <dms/profile.h>
#include <dms/profile_io.h>

#include "commands.h"

namespace dms::fit {
namespace {

constexpr const char *kUsage =
    "usage: dms_fit eval (--medium NAME | --sigma-a r,g,b --sigma-s-prime r,g,b)\n"
    "                    [--eta E] [--scale S] --model dipole|better-dipole\n"
    "                    [--moments exact|fit] --radii r1,r2,... [--json]\n"
    "       dms_fit eval --profile PROFILE.json --radii r1,r2,... [--json]\n"
    "Evaluates R_d(r) per channel at each radius and the total diffuse reflectance.\n"
    "  --medium NAME         measured medium (pbrt-v4 name: Marble, Skin1, \"Regular Milk\");\n"
    "                        coefficients in mm^-1, its table eta unless --eta is given\n"
    "  --sigma-a r,g,b       absorption coefficient (1/length)\n"
    "  --sigma-s-prime r,g,b reduced scattering coefficient sigma_s (1 - g) (1/length)\n"
    "  --eta E               n_medium / n_outside (default: the table's, or 1.33)\n"
    "  --scale S             multiply the coefficients by S (pbrt-v4 'scale'; default 1)\n"
    "  --model M             dipole (Jensen 2001) or better-dipole (d'Eon 2012)\n"
    "  --moments exact|fit   Fresnel moments by quadrature (default) or the published fits\n"
    "  --profile FILE        a fitted profile written by 'dms_fit fit' (model, eta and length\n"
    "                        unit come from the file; \"model\" is its burley/exp-sum/gauss-sum)\n"
    "  --radii r1,r2,...     radii in the length unit of the inputs (mm for table media)\n"
    "  --json                print {\"model\",\"eta\",\"radii\",\"Rd\",\"total\"} as JSON\n"
    "Output units: R_d in 1/length^2, total dimensionless.\n";

/// Thrown for bad command-line input; the message becomes "dms_fit eval: error: <msg>".
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct EvalArgs {
    std::optional<std::string> medium;
    std::optional<std::string> profile;  ///< --profile FILE.json (a fitted profile)
    std::optional<std::array<double, 3>> sigma_a, sigma_s_prime;
    std::optional<double> eta;
    double scale = 1;
    std::optional<ProfileModel> model;
    std::string modelName;
    MomentsMode moments = MomentsMode::Exact;
    std::vector<double> radii;
    bool json = false;
    bool help = false;
};

double ParseDouble(const std::string &s, const std::string &option) {
    double v = 0;
    const char *b = s.data(), *e = s.data() + s.size();
    if (!s.empty() && *b == '+') ++b;
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || p != e || b == e || !std::isfinite(v))
        throw UsageError(option + ": '" + s + "' is not a finite number");
    return v;
}

std::vector<double> ParseList(const std::string &s, const std::string &option) {
    std::vector<double> out;
    size_t start = 0;
    while (true) {
        size_t comma = s.find(',', start);
        out.push_back(ParseDouble(s.substr(start, comma - start), option));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

std::array<double, 3> ParseTriple(const std::string &s, const std::string &option) {
    std::vector<double> v = ParseList(s, option);
    if (v.size() != 3) throw UsageError(option + " needs exactly three values r,g,b");
    return {v[0], v[1], v[2]};
}

EvalArgs ParseEvalArgs(std::span<const std::string> args) {
    EvalArgs a;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string &opt = args[i];
        auto value = [&]() -> const std::string & {
            if (i + 1 >= args.size()) throw UsageError(opt + " needs a value");
            return args[++i];
        };
        if (opt == "--help" || opt == "-h") a.help = true;
        else if (opt == "--json") a.json = true;
        else if (opt == "--medium") a.medium = value();
        else if (opt == "--profile") a.profile = value();
        else if (opt == "--sigma-a") a.sigma_a = ParseTriple(value(), opt);
        else if (opt == "--sigma-s-prime") a.sigma_s_prime = ParseTriple(value(), opt);
        else if (opt == "--eta") a.eta = ParseDouble(value(), opt);
        else if (opt == "--scale") a.scale = ParseDouble(value(), opt);
        else if (opt == "--radii") a.radii = ParseList(value(), opt);
        else if (opt == "--model") {
            a.modelName = value();
            if (a.modelName == "dipole") a.model = ProfileModel::Dipole;
            else if (a.modelName == "better-dipole") a.model = ProfileModel::BetterDipole;
            else
                throw UsageError("--model must be dipole or better-dipole, got '" + a.modelName +
                                 "'");
        } else if (opt == "--moments") {
            const std::string &m = value();
            if (m == "exact") a.moments = MomentsMode::Exact;
            else if (m == "fit") a.moments = MomentsMode::Fit;
            else throw UsageError("--moments must be exact or fit, got '" + m + "'");
        } else {
            throw UsageError("unknown option '" + opt + "' (see dms_fit eval --help)");
        }
    }
    if (a.help) return a;
    if (a.profile) {
        if (a.medium || a.sigma_a || a.sigma_s_prime || a.model || a.eta || a.scale != 1)
            throw UsageError("--profile takes the model, eta and units from the file; do not "
                             "combine it with --medium, --sigma-*, --model, --eta or --scale");
        if (a.radii.empty()) throw UsageError("--radii r1,r2,... is required");
        for (double r : a.radii)
            if (r < 0) throw UsageError("--radii must be >= 0");
        return a;
    }
    if (a.medium && (a.sigma_a || a.sigma_s_prime))
        throw UsageError("give either --medium or --sigma-a/--sigma-s-prime, not both");
    if (!a.medium && !(a.sigma_a && a.sigma_s_prime))
        throw UsageError("need --medium NAME or both --sigma-a and --sigma-s-prime");
    if (!a.model) throw UsageError("--model dipole|better-dipole is required");
    if (a.radii.empty()) throw UsageError("--radii r1,r2,... is required");
    for (double r : a.radii)
        if (r < 0) throw UsageError("--radii must be >= 0");
    if (!(a.scale > 0)) throw UsageError("--scale must be > 0");
    if (a.eta && !(*a.eta > 0)) throw UsageError("--eta must be > 0");
    return a;
}

/// The medium coefficients in the inputs' length unit (mm^-1 for table media), scaled.
MediumCoefficientsDouble CoefficientsFromArgs(const EvalArgs &a) {
    MediumCoefficientsDouble c;
    if (a.medium) {
        std::optional<MeasuredMedium> m = FindMeasuredMedium(*a.medium);
        if (!m) throw UsageError("unknown medium '" + *a.medium + "' (names as in pbrt-v4)");
        c = ScaleCoefficientsDouble(*m, a.scale);
    } else {
        for (int i = 0; i < 3; ++i) {
            c.sigma_a[i] = (*a.sigma_a)[i] * a.scale;
            c.sigma_s_prime[i] = (*a.sigma_s_prime)[i] * a.scale;
        }
    }
    if (a.eta) c.eta = *a.eta;
    return c;
}

/// EvalArgs -> profile. A fitted-profile source (--profile FILE.json) adds a branch here.
DiffusionProfile BuildProfile(const EvalArgs &a, double *etaOut) {
    MediumCoefficientsDouble c = CoefficientsFromArgs(a);
    *etaOut = c.eta;
    try {
        return DiffusionProfile::Create(*a.model, c, a.moments);
    } catch (const std::invalid_argument &e) {
        throw UsageError(e.what());
    }
}

/// --profile FILE.json -> the fitted profile; sets the printed model name and eta from the file.
DiffusionProfile LoadFittedForEval(EvalArgs *a, double *etaOut) {
    const ProfileFile f = ReadProfileFile(*a->profile);  // throws with the path on any problem
    a->modelName = FittedModelName(f.model);
    *etaOut = f.eta;
    return DiffusionProfile::FromFitted(f.Params());
}

void PrintJson(const EvalArgs &a, const DiffusionProfile &p, double eta) {
    nlohmann::ordered_json j;
    j["model"] = a.modelName;
    j["eta"] = eta;
    j["radii"] = a.radii;
    nlohmann::ordered_json rd = nlohmann::ordered_json::array();
    for (double r : a.radii) {
        std::array<double, 3> v = p.RdDouble(r);
        rd.push_back({v[0], v[1], v[2]});
    }
    j["Rd"] = rd;
    std::array<double, 3> t = p.TotalReflectanceDouble();
    j["total"] = {t[0], t[1], t[2]};
    std::printf("%s\n", j.dump().c_str());
}

void PrintTable(const EvalArgs &a, const DiffusionProfile &p, double eta) {
    std::printf("model %s, eta %.17g, moments %s\n", a.modelName.c_str(), eta,
                a.moments == MomentsMode::Exact ? "exact" : "fit");
    std::printf("%-24s %-24s %-24s %-24s\n", "r", "Rd_R", "Rd_G", "Rd_B");
    for (double r : a.radii) {
        std::array<double, 3> v = p.RdDouble(r);
        std::printf("%-24.17g %-24.17g %-24.17g %-24.17g\n", r, v[0], v[1], v[2]);
    }
    std::array<double, 3> t = p.TotalReflectanceDouble();
    std::printf("%-24s %-24.17g %-24.17g %-24.17g\n", "total", t[0], t[1], t[2]);
}

}  // namespace

int RunEval(std::span<const std::string> args) {
    try {
        EvalArgs a = ParseEvalArgs(args);
        if (a.help) {
            std::fputs(kUsage, stdout);
            return 0;
        }
        double eta = 0;
        DiffusionProfile p = a.profile ? LoadFittedForEval(&a, &eta) : BuildProfile(a, &eta);
        if (a.json) PrintJson(a, p, eta);
        else PrintTable(a, p, eta);
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "dms_fit eval: error: %s\n", e.what());
        return 1;
    }
}

}  // namespace dms::fit

// dms_fit eval: evaluates R_d(r) of a diffusion profile at given radii and its total diffuse
// reflectance, using the library's accurate double path.
//
//   dms_fit eval (--medium NAME | --sigma-a r,g,b --sigma-s-prime r,g,b) [--eta E] [--scale S]
//                --model dipole|better-dipole [--moments exact|fit] --radii r1,r2,... [--json]
//
// Structure: AddEvalCommand (the CLI11 options -> EvalArgs), Validate, BuildProfile or
// LoadFittedForEval (EvalArgs -> DiffusionProfile), then Print*.
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <dms/diffusion/media.h>
#include <dms/diffusion/profile.h>
#include <dms/diffusion/profile_io.h>

#include "commands.h"
#include "fit_args.h"

namespace dms::fit {
namespace {

constexpr const char *kFooter =
    "Evaluates R_d(r) per channel at each radius and the total diffuse reflectance, with the\n"
    "library's accurate double path. Either a medium (--medium, or --sigma-a with\n"
    "--sigma-s-prime) with --model, or a fitted profile file (--profile). Radii are in the\n"
    "length unit of the inputs (mm for table media); R_d comes out in 1/length^2, the total\n"
    "is dimensionless.";

/// Thrown for bad command-line input; the message becomes "dms_fit eval: error: <msg>".
using UsageError = ArgError;

/// Post-parse checks that involve several options.
void Validate(const EvalArgs &a) {
    if (a.profile) {
        if (a.medium || a.sigmaA || a.sigmaSPrime || a.model || a.eta || a.scale)
            throw UsageError("--profile takes the model, eta and units from the file; do not "
                             "combine it with --medium, --sigma-*, --model, --eta or --scale");
    } else {
        if (a.medium && (a.sigmaA || a.sigmaSPrime))
            throw UsageError("give either --medium or --sigma-a/--sigma-s-prime, not both");
        if (!a.medium && !(a.sigmaA && a.sigmaSPrime))
            throw UsageError("need --medium NAME or both --sigma-a and --sigma-s-prime");
        if (!a.model) throw UsageError("--model dipole|better-dipole is required");
        if (a.scale && !(*a.scale > 0)) throw UsageError("--scale must be > 0");
        if (a.eta && !(*a.eta > 0)) throw UsageError("--eta must be > 0");
    }
    for (double r : ParseList(a.radii, "--radii"))
        if (r < 0) throw UsageError("--radii must be >= 0");
}

ProfileModel ModelOf(const std::string &name) {
    return name == "dipole" ? ProfileModel::Dipole : ProfileModel::BetterDipole;
}

/// The medium coefficients in the inputs' length unit (mm^-1 for table media), scaled.
MediumCoefficientsDouble CoefficientsFromArgs(const EvalArgs &a) {
    MediumCoefficientsDouble c;
    const double scale = a.scale.value_or(1.0);
    if (a.medium) {
        std::optional<MeasuredMedium> m = FindMeasuredMedium(*a.medium);
        if (!m) throw UsageError("unknown medium '" + *a.medium + "' (names as in pbrt-v4)");
        c = ScaleCoefficientsDouble(*m, scale);
    } else {
        const std::array<double, 3> sa = ParseTriple(*a.sigmaA, "--sigma-a");
        const std::array<double, 3> ss = ParseTriple(*a.sigmaSPrime, "--sigma-s-prime");
        for (int i = 0; i < 3; ++i) {
            c.sigma_a[i] = sa[i] * scale;
            c.sigma_s_prime[i] = ss[i] * scale;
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
        return DiffusionProfile::Create(ModelOf(*a.model), c,
                                        a.moments == "fit" ? MomentsMode::Fit : MomentsMode::Exact);
    } catch (const std::invalid_argument &e) {
        throw UsageError(e.what());
    }
}

/// --profile FILE.json -> the fitted profile; sets the printed model name and eta from the file.
DiffusionProfile LoadFittedForEval(const EvalArgs &a, std::string *modelName, double *etaOut) {
    const ProfileFile f = ReadProfileFile(*a.profile);  // throws with the path on any problem
    *modelName = FittedModelName(f.model);
    *etaOut = f.eta;
    return DiffusionProfile::FromFitted(f.Params());
}

void PrintJson(const std::string &model, const std::vector<double> &radii,
               const DiffusionProfile &p, double eta) {
    nlohmann::ordered_json j;
    j["model"] = model;
    j["eta"] = eta;
    j["radii"] = radii;
    nlohmann::ordered_json rd = nlohmann::ordered_json::array();
    for (double r : radii) {
        std::array<double, 3> v = p.RdDouble(r);
        rd.push_back({v[0], v[1], v[2]});
    }
    j["Rd"] = rd;
    std::array<double, 3> t = p.TotalReflectanceDouble();
    j["total"] = {t[0], t[1], t[2]};
    std::printf("%s\n", j.dump().c_str());
}

void PrintTable(const std::string &model, const std::string &moments,
                const std::vector<double> &radii, const DiffusionProfile &p, double eta) {
    std::printf("model %s, eta %.17g, moments %s\n", model.c_str(), eta, moments.c_str());
    std::printf("%-24s %-24s %-24s %-24s\n", "r", "Rd_R", "Rd_G", "Rd_B");
    for (double r : radii) {
        std::array<double, 3> v = p.RdDouble(r);
        std::printf("%-24.17g %-24.17g %-24.17g %-24.17g\n", r, v[0], v[1], v[2]);
    }
    std::array<double, 3> t = p.TotalReflectanceDouble();
    std::printf("%-24s %-24.17g %-24.17g %-24.17g\n", "total", t[0], t[1], t[2]);
}

}  // namespace

CLI::App *AddEvalCommand(CLI::App &app, EvalArgs &a) {
    CLI::App *cmd = app.add_subcommand("eval", "evaluate R_d(r) and the total diffuse "
                                               "reflectance of a profile");
    cmd->footer(kFooter);
    cmd->add_option("--medium", a.medium,
                    "measured medium by its pbrt-v4 name (Marble, Skin1, \"Regular Milk\"); "
                    "coefficients in mm^-1, the table's eta unless --eta is given");
    cmd->add_option("--sigma-a", a.sigmaA, "absorption coefficient r,g,b (1/length)")
        ->check(RgbTriple());
    cmd->add_option("--sigma-s-prime", a.sigmaSPrime,
                    "reduced scattering coefficient sigma_s (1 - g), r,g,b (1/length)")
        ->check(RgbTriple());
    cmd->add_option("--eta", a.eta, "n_medium / n_outside (default: the table's, or 1.33)")
        ->check(FiniteNumber());
    cmd->add_option("--scale", a.scale,
                    "multiply the coefficients by S (pbrt-v4 'scale'; default 1)")
        ->check(FiniteNumber());
    cmd->add_option("--model", a.model, "dipole (Jensen 2001) or better-dipole (d'Eon 2012)")
        ->check(CLI::IsMember({"dipole", "better-dipole"}));
    cmd->add_option("--moments", a.moments,
                    "Fresnel moments by quadrature (exact, default) or the published fits")
        ->check(CLI::IsMember({"exact", "fit"}));
    cmd->add_option("--profile", a.profile,
                    "a fitted profile written by 'dms_fit fit' (model, eta and length unit "
                    "come from the file)");
    cmd->add_option("--radii", a.radii, "radii r1,r2,... in the length unit of the inputs")
        ->required()
        ->check(NumberList());
    cmd->add_flag("--json", a.json, "print {\"model\",\"eta\",\"radii\",\"Rd\",\"total\"} as JSON");
    return cmd;
}

int RunEval(const EvalArgs &a) {
    try {
        Validate(a);
        const std::vector<double> radii = ParseList(a.radii, "--radii");
        double eta = 0;
        std::string model = a.model.value_or("");
        DiffusionProfile p = a.profile ? LoadFittedForEval(a, &model, &eta) : BuildProfile(a, &eta);
        if (a.json) PrintJson(model, radii, p, eta);
        else PrintTable(model, a.moments, radii, p, eta);
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "dms_fit eval: error: %s\n", e.what());
        return 1;
    }
}

}  // namespace dms::fit

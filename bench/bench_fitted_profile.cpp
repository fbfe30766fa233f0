// bench_fitted_profile: evaluation cost of fitted compact profiles (gauss-sum, exp-sum, burley)
// against the better dipole they were fitted to, in ns per RGB evaluation, for the float fast
// path DiffusionProfile::Rd(float) (the gathers' inner loop) and the double path RdDouble.
//
// usage: bench_fitted_profile [PROFILE.json ...] [--csv out.csv]   (support/bench_cli.h)
// Default profiles: data/profiles/marble.json (gauss-sum, 8 terms, shipped) plus an exp-sum
// (6 terms) and a Burley profile with representative Marble-like parameters (the cost of an
// evaluation does not depend on the parameter values, only on the number of terms). The better
// dipole is Marble's (Jensen 2001 coefficients, eta 1.5, exact moments). Radii: 2^20 pseudo-random
// values in [0, MaxRadius(1e-4)] of the dipole, the same for every profile.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <dms/diffusion/media.h>
#include <dms/diffusion/profile.h>
#include <dms/diffusion/profile_io.h>

#include "bench_cli.h"

namespace {

struct Timing {
    double nsFloat = 0, nsDouble = 0, checksum = 0;
};

Timing Time(const dms::DiffusionProfile &p, const std::vector<float> &radii, int repeats) {
    using Clock = std::chrono::steady_clock;
    Timing t;
    float sumF = 0;
    auto t0 = Clock::now();
    for (int k = 0; k < repeats; ++k)
        for (float r : radii) {
            dms::RGB v = p.Rd(r);
            sumF += v.r + v.g + v.b;
        }
    auto t1 = Clock::now();
    double sumD = 0;
    for (int k = 0; k < repeats; ++k)
        for (float r : radii) {
            std::array<double, 3> v = p.RdDouble(r);
            sumD += v[0] + v[1] + v[2];
        }
    auto t2 = Clock::now();
    const double n = double(radii.size()) * repeats;
    t.nsFloat = std::chrono::duration<double, std::nano>(t1 - t0).count() / n;
    t.nsDouble = std::chrono::duration<double, std::nano>(t2 - t1).count() / n;
    t.checksum = sumF + sumD;
    return t;
}

/// Representative fitted profile of `terms` terms for Marble-like lengths (mm).
dms::FittedProfileParams Synthetic(dms::FittedModel model, int terms) {
    dms::FittedProfileParams p;
    p.model = model;
    p.eta = 1.5f;
    for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < terms; ++i) {
            const double len = 0.05 * std::pow(3.0, i);
            p.channels[c].weights.push_back(0.8 / terms);
            p.channels[c].scales.push_back(model == dms::FittedModel::GaussSum ? len * len : len);
        }
        p.meanFreePath[c] = 0.4f;
    }
    return p;
}

}  // namespace

int main(int argc, char **argv) {
    std::vector<std::string> files;
    std::string csv = "bench_fitted_profile.csv";
    CLI::App app{"Fitted profiles against the better dipole: ns per RGB evaluation.",
                 "bench_fitted_profile"};
    app.add_option("profiles", files, "profile files (default: data/profiles/marble.json)");
    dms_bench::AddCsvOption(app, &csv);
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
    if (files.empty()) files.push_back(std::string(DMS_SOURCE_DIR) + "/data/profiles/marble.json");

    const auto marble = dms::FindMeasuredMedium("Marble");
    const dms::DiffusionProfile dipole = dms::DiffusionProfile::Create(
        dms::ProfileModel::BetterDipole, dms::ScaleCoefficientsDouble(*marble, 1));
    const float rMax = dipole.MaxRadius(1e-4f);
    std::vector<float> radii(1 << 20);
    uint64_t state = 0x9E3779B97F4A7C15ull;
    for (float &r : radii) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        r = rMax * float(double(state >> 11) * 0x1p-53);
    }

    struct Case {
        std::string name;
        dms::DiffusionProfile profile;
    };
    std::vector<Case> cases{{"better-dipole", dipole}};
    for (const std::string &f : files) {
        const dms::ProfileFile pf = dms::ReadProfileFile(f);
        cases.push_back({std::string(dms::FittedModelName(pf.model)) + "-" +
                             std::to_string(pf.channels[0].weights.size()) + " (" + f + ")",
                         dms::DiffusionProfile::FromFitted(pf.Params())});
    }
    cases.push_back({"exp-sum-6 (synthetic)",
                     dms::DiffusionProfile::FromFitted(Synthetic(dms::FittedModel::ExpSum, 6))});
    cases.push_back({"gauss-sum-4 (synthetic)",
                     dms::DiffusionProfile::FromFitted(Synthetic(dms::FittedModel::GaussSum, 4))});
    cases.push_back({"burley (synthetic)",
                     dms::DiffusionProfile::FromFitted(Synthetic(dms::FittedModel::Burley, 1))});

    std::FILE *out = std::fopen(csv.c_str(), "w");
    if (out) std::fprintf(out, "profile,ns_per_rgb_eval_float,ns_per_rgb_eval_double\n");
    std::printf("radii: %zu in [0, %.4g] mm (Marble better dipole MaxRadius(1e-4))\n",
                radii.size(), rMax);
    std::printf("%-60s %14s %14s\n", "profile", "ns/eval float", "ns/eval double");
    double check = 0;
    for (const Case &c : cases) {
        Time(c.profile, radii, 1);  // warm-up
        const Timing t = Time(c.profile, radii, 5);
        check += t.checksum;
        std::printf("%-60s %14.2f %14.2f\n", c.name.c_str(), t.nsFloat, t.nsDouble);
        if (out) std::fprintf(out, "\"%s\",%.3f,%.3f\n", c.name.c_str(), t.nsFloat, t.nsDouble);
    }
    if (out) std::fclose(out);
    std::printf("(checksum %.6g) wrote %s\n", check, csv.c_str());
    return 0;
}

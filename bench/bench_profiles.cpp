// bench_profiles: ns per R_d evaluation (all three channels) for the float fast path, the double
// path and the upper bound, per profile kind, on radii a gather would see (uniform in
// [0, MaxRadius(1e-4)]) and on tail radii (up to 30x MaxRadius, which exercises the double
// fallback). Times are thread CPU time (min of 3 runs).
// Usage: bench_profiles [--csv=bench_profiles.csv] [--evaluations=2000000]   (support/bench_cli.h)
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <dms/diffusion/media.h>
#include <dms/diffusion/profile.h>

#include "bench_cli.h"

namespace {

using namespace dms;

struct Named {
    std::string name;
    DiffusionProfile profile;
};

std::vector<Named> Profiles() {
    std::vector<Named> out;
    for (const char *medium : {"Marble", "Skin1", "Ketchup", "Spectralon"}) {
        MediumCoefficientsDouble c = ScaleCoefficientsDouble(*FindMeasuredMedium(medium), 1);
        out.push_back({std::string(medium) + " dipole",
                       DiffusionProfile::Create(ProfileModel::Dipole, c)});
        out.push_back({std::string(medium) + " better-dipole",
                       DiffusionProfile::Create(ProfileModel::BetterDipole, c)});
    }
    FittedProfileParams g;
    g.model = FittedModel::GaussSum;
    const std::vector<double> v = {0.0064, 0.0484, 0.187, 0.567, 1.99, 7.41};
    g.channels[0] = {{0.233, 0.100, 0.118, 0.113, 0.358, 0.078}, v};
    g.channels[1] = {{0.455, 0.336, 0.198, 0.007, 0.004, 0}, v};
    g.channels[2] = {{0.649, 0.344, 0, 0.007, 0, 0}, v};
    out.push_back({"gauss-sum x6", DiffusionProfile::FromFitted(g)});
    FittedProfileParams e;
    e.model = FittedModel::ExpSum;
    for (int c = 0; c < 3; ++c) e.channels[c] = {{0.2, 0.3, 0.3, 0.1}, {0.1, 0.5, 2.0, 8.0}};
    out.push_back({"exp-sum x4", DiffusionProfile::FromFitted(e)});
    FittedProfileParams b;
    b.model = FittedModel::Burley;
    for (int c = 0; c < 3; ++c) b.channels[c] = {{0.8}, {1.0 + c}};
    out.push_back({"burley", DiffusionProfile::FromFitted(b)});
    return out;
}

/// This thread's CPU time in ns (less sensitive than wall time to other processes on a shared
/// machine).
double ThreadCpuNs() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e9 + double(ts.tv_nsec);
}

/// Minimum over 3 runs of the thread CPU time per call, in ns.
template <typename Body>
double TimeNs(const Body &body, size_t n, float *sink) {
    double best = 1e300;
    for (int run = 0; run < 3; ++run) {
        const double t0 = ThreadCpuNs();
        float acc = 0;
        for (size_t i = 0; i < n; ++i) acc += body(i);
        const double t1 = ThreadCpuNs();
        *sink += acc;
        best = std::min(best, (t1 - t0) / double(n));
    }
    return best;
}

}  // namespace

int main(int argc, char **argv) {
    std::string csvPath = "bench_profiles.csv";
    size_t n = 2000000;
    CLI::App app{"ns per R_d evaluation per profile kind: float path, double path, upper bound.",
                 "bench_profiles"};
    dms_bench::AddCsvOption(app, &csvPath);
    app.add_option("--evaluations", n, "evaluations per run")->capture_default_str();
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
    std::FILE *csv = std::fopen(csvPath.c_str(), "w");
    if (!csv) {
        std::fprintf(stderr, "bench_profiles: error: cannot write %s\n", csvPath.c_str());
        return 1;
    }
    std::fprintf(csv, "profile,radii,rd_float_ns,rd_double_ns,upper_bound_ns,max_radius\n");
    std::printf("%-26s %-6s %12s %12s %12s %12s\n", "profile", "radii", "Rd float", "RdDouble",
                "RdUpperBnd", "MaxRadius");
    std::printf("%-26s %-6s %12s %12s %12s %12s\n", "", "", "ns/eval", "ns/eval", "ns/eval", "");
    float sink = 0;
    for (const Named &p : Profiles()) {
        const float rmax = p.profile.MaxRadius(1e-4f);
        for (int tail = 0; tail < 2; ++tail) {
            std::mt19937 rng(42);
            std::uniform_real_distribution<float> u(tail ? rmax : 0.f, tail ? 30 * rmax : rmax);
            std::vector<float> r(n);
            for (float &x : r) x = u(rng);
            const DiffusionProfile &prof = p.profile;
            double tf = TimeNs([&](size_t i) { return Luminance(prof.Rd(r[i])); }, n, &sink);
            double td = TimeNs([&](size_t i) { return float(prof.RdDouble(r[i])[1]); }, n, &sink);
            double tb = TimeNs([&](size_t i) { return prof.RdUpperBound(r[i]).g; }, n, &sink);
            const char *radii = tail ? "tail" : "gather";
            std::printf("%-26s %-6s %12.1f %12.1f %12.1f %12.4g\n", p.name.c_str(), radii, tf, td,
                        tb, rmax);
            std::fprintf(csv, "%s,%s,%.2f,%.2f,%.2f,%.6g\n", p.name.c_str(), radii, tf, td, tb,
                         rmax);
        }
    }
    std::fclose(csv);
    std::printf("wrote %s (checksum %g)\n", csvPath.c_str(), double(sink));
    return 0;
}

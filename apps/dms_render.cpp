// dms_render: renders a pbrt-v4-format scene with translucent materials through libdms.
// Thin: parses the command line (CLI11; pbrt-v4's flag names where pbrt-v4 has them, and
// `--flag=value` as well as `--flag value`) into a RenderJob and runs it (dms_pbrt/render_job.h).
#include <array>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <dms/version.h>
#include <dms_pbrt/build_info.h>
#include <dms_pbrt/render_job.h>

namespace {

/// "name=value" with both parts non-empty (the value is checked by the integrator).
std::string CheckNameValue(const std::string &kv) {
    const size_t eq = kv.find('=');
    if (eq == 0 || eq == std::string::npos || eq + 1 == kv.size())
        return "expects name=value, not \"" + kv + "\"";
    return {};
}

/// The command line as parsed: the job plus what still needs checking or belongs to main.
struct CommandLine {
    dms::pbrt::RenderJob job;
    bool quiet = false, printStats = false, version = false;
    std::vector<std::string> sets;
    std::vector<float> crop;
    std::vector<int> bounds;
};

/// Declares every option on `app`, filling `cl`.
void DeclareOptions(CLI::App &app, CommandLine &cl) {
    dms::pbrt::RenderJob &job = cl.job;
    app.add_option("scene", job.sceneFile, "pbrt-v4 scene file (default: the bundled scene)");
    app.add_option("--method", job.method,
                   "multiple-scattering method (default: the scene's Integrator)")
        ->check(CLI::IsMember({"dms", "jb", "arbree", "reference"}));
    app.add_option("--outfile", job.outFile,
                   "output image: .exr, .pfm or .png (default: the Film's filename)");
    app.add_flag("--png", job.png, "also write a tonemapped PNG preview beside the .exr/.pfm");
    app.add_option("--spp", job.spp, "pixel samples (default: the scene's pixelsamples)")
        ->check(CLI::Range(1, 1 << 16));
    app.add_option("--nthreads", job.nthreads, "worker threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    app.add_option("--seed", job.seed, "random seed (default 0)")
        ->check(CLI::Range(uint64_t(0), uint64_t(1) << 62));
    app.add_option("--set", cl.sets, "override an integrator parameter, name=value (repeatable)")
        ->check(CheckNameValue)
        ->expected(1)
        ->take_all();
    app.add_option("--cropwindow", cl.crop, "render a part of the image: x0 x1 y0 y1 in [0, 1]")
        ->expected(4)
        ->check(CLI::Range(0.f, 1.f));
    app.add_option("--pixelbounds", cl.bounds,
                   "render the pixels [x0, x1) x [y0, y1) of the full image (wins over "
                   "--cropwindow)")
        ->expected(4)
        ->check(CLI::NonNegativeNumber);
    app.add_option("--mse-reference-image", job.mseReference,
                   "print the image's mean squared error against this image (same size)");
    app.add_flag("--stats", cl.printStats, "print the statistics (as --stats-json writes them)");
    app.add_option("--stats-json", job.statsJson, "write per-stage seconds and counters as JSON");
    app.add_flag("--permissive", job.permissive,
                 "unknown scene parameters are warnings, not errors");
    app.add_flag("--quiet", cl.quiet, "no progress bars or summary");
    app.add_flag("--version", cl.version, "print the versions of libdms and its libraries");
}

/// Checks the options together and moves them into the job; false (after printing the error)
/// on a bad combination.
bool FinishJob(CommandLine &cl) {
    dms::pbrt::RenderJob &job = cl.job;
    if (!cl.crop.empty()) {
        if (!(cl.crop[0] < cl.crop[1] && cl.crop[2] < cl.crop[3])) {
            std::fprintf(stderr, "dms_render: error: --cropwindow needs x0 < x1 and y0 < y1\n");
            return false;
        }
        job.cropWindow = std::array<float, 4>{cl.crop[0], cl.crop[1], cl.crop[2], cl.crop[3]};
    }
    if (!cl.bounds.empty()) {
        if (!(cl.bounds[0] < cl.bounds[1] && cl.bounds[2] < cl.bounds[3])) {
            std::fprintf(stderr, "dms_render: error: --pixelbounds needs x0 < x1 and y0 < y1\n");
            return false;
        }
        job.pixelBounds = std::array<int, 4>{cl.bounds[0], cl.bounds[1], cl.bounds[2], cl.bounds[3]};
    }
    for (const std::string &kv : cl.sets) {
        const size_t eq = kv.find('=');
        job.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
    job.progress = !cl.quiet;
    return true;
}

/// Runs the job and prints its results; the process exit code.
int Run(const CommandLine &cl) {
    try {
        auto warn = [](const std::string &w) { std::fprintf(stderr, "%s\n", w.c_str()); };
        dms::pbrt::RenderJobResult r = dms::pbrt::RunRenderJob(cl.job, warn);
        if (cl.printStats) std::printf("%s", r.statsJson.c_str());
        if (r.mse) std::printf("MSE %.9g against %s\n", *r.mse, cl.job.mseReference.c_str());
        if (!cl.quiet) {
            std::fprintf(stderr, "%s\n", r.summary.c_str());
            for (const auto &f : r.written) std::fprintf(stderr, "dms_render: wrote %s\n", f.c_str());
        }
    } catch (const std::exception &e) {
        std::string msg = e.what();
        if (msg.find("error:") == std::string::npos) msg = "dms_render: error: " + msg;
        std::fprintf(stderr, "%s\n", msg.c_str());
        return 1;
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    CommandLine cl;
    CLI::App app{"Renders SCENE (default: the bundled default scene) to an EXR, PFM or PNG with\n"
                 "Dual-Matrix Sampling or one of its baselines.",
                 "dms_render"};
    DeclareOptions(app, cl);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp &) {
        std::printf("%s", app.help().c_str());
        return 0;
    } catch (const CLI::ParseError &e) {
        std::fprintf(stderr, "dms_render: error: %s\nRun with --help for the options.\n",
                     e.what());
        return 1;
    }
    if (cl.version) {
        std::printf("dms_render %s\n%sCeres %s\ndefault scene: %s\n", DMS_VERSION_STRING,
                    dms::pbrt::BuildInfo().c_str(), DMS_CERES_VERSION,
                    dms::pbrt::DefaultScenePath().c_str());
        return 0;
    }
    if (!FinishJob(cl)) return 1;
    return Run(cl);
}

// dms_render: renders a pbrt-v4-format scene with translucent materials through libdms.
// Thin: parses the command line into a RenderJob and runs it (dms_pbrt/render_job.h).
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <dms/version.h>
#include <dms_pbrt/build_info.h>
#include <dms_pbrt/render_job.h>

namespace {

const char *kUsage =
    "usage: dms_render [SCENE.pbrt] [options]\n"
    "Renders SCENE (default: the bundled default scene) to an EXR (and a PNG preview).\n"
    "  --method dms|jb|arbree|reference\n"
    "                             multiple-scattering method (default: the scene's Integrator)\n"
    "  --outfile F                output .exr, or .png (the EXR is written beside it)\n"
    "  --png                      also write a tonemapped PNG preview beside the EXR\n"
    "  --spp N                    sub-pixel samples (default: the scene's pixelsamples)\n"
    "  --nthreads N               worker threads (default: all cores)\n"
    "  --seed N                   random seed (default 0)\n"
    "  --set name=value           override an integrator parameter (repeatable)\n"
    "  --stats-json F             write per-stage seconds and counters as JSON\n"
    "  --cropwindow x0 x1 y0 y1   render a part of the image (fractions in [0,1])\n"
    "  --permissive               unknown scene parameters are warnings, not errors\n"
    "  --quiet                    no progress bars or summary\n"
    "  --version, --help\n";

[[noreturn]] void Usage(const std::string &msg) {
    std::fprintf(stderr, "dms_render: error: %s\n%s", msg.c_str(), kUsage);
    std::exit(1);
}

long long ParseInteger(const std::string &flag, const char *text, long long lo, long long hi) {
    char *end = nullptr;
    errno = 0;
    long long v = std::strtoll(text, &end, 10);
    if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi)
        Usage(flag + " expects an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
              "], not \"" + text + "\"");
    return v;
}

float ParseFraction(const char *text) {
    char *end = nullptr;
    float v = std::strtof(text, &end);
    if (end == text || *end != '\0' || !std::isfinite(v) || v < 0 || v > 1)
        Usage(std::string("--cropwindow expects four numbers in [0, 1], not \"") + text + "\"");
    return v;
}

}  // namespace

int main(int argc, char **argv) {
    dms::pbrt::RenderJob job;
    bool quiet = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&](const char *what) -> const char * {
            if (i + 1 >= argc) Usage(a + " expects " + what);
            return argv[++i];
        };
        if (a == "--version") {
            std::printf("dms_render %s\n%sCeres %s\ndefault scene: %s\n", DMS_VERSION_STRING,
                        dms::pbrt::BuildInfo().c_str(), DMS_CERES_VERSION,
                        dms::pbrt::DefaultScenePath().c_str());
            return 0;
        } else if (a == "--help" || a == "-h") {
            std::printf("%s", kUsage);
            return 0;
        } else if (a == "--method") {
            job.method = next("a method name");
        } else if (a == "--outfile") {
            job.outFile = next("a file name");
        } else if (a == "--png") {
            job.png = true;
        } else if (a == "--spp") {
            job.spp = int(ParseInteger(a, next("a number"), 1, 1 << 16));
        } else if (a == "--nthreads") {
            job.nthreads = int(ParseInteger(a, next("a number"), 1, 4096));
        } else if (a == "--seed") {
            job.seed = uint64_t(ParseInteger(a, next("a number"), 0, (1LL << 62)));
        } else if (a == "--set") {
            std::string kv = next("name=value");
            size_t eq = kv.find('=');
            if (eq == 0 || eq == std::string::npos || eq + 1 == kv.size())
                Usage("--set expects name=value, not \"" + kv + "\"");
            job.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
        } else if (a == "--stats-json") {
            job.statsJson = next("a file name");
        } else if (a == "--cropwindow") {
            std::array<float, 4> c;
            for (float &v : c) v = ParseFraction(next("four numbers"));
            if (!(c[0] < c[1] && c[2] < c[3])) Usage("--cropwindow needs x0 < x1 and y0 < y1");
            job.cropWindow = c;
        } else if (a == "--permissive") {
            job.permissive = true;
        } else if (a == "--quiet") {
            quiet = true;
        } else if (!a.empty() && a[0] == '-') {
            Usage("unknown option \"" + a + "\"");
        } else if (job.sceneFile.empty()) {
            job.sceneFile = a;
        } else {
            Usage("more than one scene file given (\"" + job.sceneFile + "\", \"" + a + "\")");
        }
    }
    job.progress = !quiet;
    try {
        auto warn = [](const std::string &w) { std::fprintf(stderr, "%s\n", w.c_str()); };
        dms::pbrt::RenderJobResult r = dms::pbrt::RunRenderJob(job, warn);
        if (!quiet) {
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

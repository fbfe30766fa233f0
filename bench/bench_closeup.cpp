// bench_closeup: the paper's "Sculpture" situation through the whole host. A bunny-sized marble
// object seen close up (most of it off screen or facing away), a few thousand VPLs, ~100k
// surface samples. Renders with every method on the same samples and VPLs and reports, against
// the exact reference: time of the multiple-scattering part (libdms) and of the whole render,
// RMSE/mean over the translucent pixels, the fraction of samples given accurate irradiance and
// the Table 2 breakdown (bench_embree gives the raw Embree ray rate on the same machine).
//
// usage: bench_closeup [--bunny] [--samples N] [--csv out.csv] [--methods dms,jb,reference]
//   --bunny uses ../shared/data/meshes/stanford_bunny.ply (skipped if absent) instead of the
//   project's own sphere.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <dms_pbrt/image.h>
#include <dms_pbrt/render_job.h>

namespace fs = std::filesystem;

namespace {

std::string SceneText(bool bunny, long samples) {
    std::ostringstream s;
    s << "Scale -1 1 1\n";
    if (bunny)
        s << "LookAt -0.35 1.15 0.75   0.05 0.95 0.1   0 1 0\n";
    else
        s << "LookAt -0.55 0.75 1.05   -0.1 0.35 0.45   0 1 0\n";
    s << "Camera \"perspective\" \"float fov\" [ 30 ]\n"
         "Film \"rgb\" \"integer xresolution\" [ 160 ] \"integer yresolution\" [ 120 ]\n"
         "Sampler \"zsobol\" \"integer pixelsamples\" [ 2 ]\n"
         "Integrator \"dms\" \"integer envvpls\" [ 2048 ] \"integer areavpls\" [ 512 ]\n"
         "  \"integer indirectvpls\" [ 1024 ] \"integer surfacesamples\" [ "
      << samples << " ]\nWorldBegin\n"
         "LightSource \"infinite\" \"rgb L\" [ 0.3 0.35 0.45 ]\n"
         "AttributeBegin\n  AreaLightSource \"diffuse\" \"rgb L\" [ 20 18 16 ]\n"
         "  Shape \"trianglemesh\" \"point3 P\" [ 1.5 3 -1.5  2.5 3 -1.5  2.5 3 -0.5  1.5 3 -0.5 ]\n"
         "      \"integer indices\" [ 0 1 2 0 2 3 ]\nAttributeEnd\n"
         "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n"
         "Shape \"trianglemesh\" \"point3 P\" [ -8 0 -8  -8 0 8  8 0 8  8 0 -8 ]\n"
         "    \"integer indices\" [ 0 1 2 0 2 3 ]\n"
         "Material \"subsurface\" \"string name\" [ \"Marble\" ] \"float scale\" [ 100 ]\n";
    if (bunny)
        s << "AttributeBegin\n  Translate 0 -0.33 0\n  Scale 10 10 10\n"
             "  Shape \"plymesh\" \"string filename\" [ \"" DMS_SHARED_DATA_DIR
             "/meshes/stanford_bunny.ply\" ]\nAttributeEnd\n";
    else
        s << "AttributeBegin\n  Translate 0 0.75 0\n  Shape \"sphere\" \"float radius\" [ 0.75 ]\n"
             "AttributeEnd\n";
    return s.str();
}

struct MethodRun {
    std::string method;
    nlohmann::json stats;
    dms::pbrt::Image image;
    double wall = 0;
};

double MsSeconds(const nlohmann::json &s) {
    const auto &t = s["seconds"];
    return t["surface_samples"].get<double>() + t["ls_sampling"].get<double>() +
           t["sc_sampling"].get<double>() + t["irradiance"].get<double>() +
           t["rendering"].get<double>();
}

}  // namespace

int main(int argc, char **argv) {
    bool bunny = false;
    long samples = 100000;
    std::string csv = "bench_closeup.csv";
    std::vector<std::string> methods = {"reference", "dms", "jb"};
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--bunny")) bunny = true;
        else if (!std::strcmp(argv[i], "--samples") && i + 1 < argc) samples = std::atol(argv[++i]);
        else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
        else if (!std::strcmp(argv[i], "--methods") && i + 1 < argc) {
            methods.clear();
            std::stringstream ss(argv[++i]);
            for (std::string m; std::getline(ss, m, ',');) methods.push_back(m);
        } else {
            std::fprintf(stderr, "usage: bench_closeup [--bunny] [--samples N] [--csv F] [--methods a,b]\n");
            return 1;
        }
    }
    if (methods.empty() || methods[0] != "reference") methods.insert(methods.begin(), "reference");
    if (bunny && !fs::exists(DMS_SHARED_DATA_DIR "/meshes/stanford_bunny.ply")) {
        std::printf("bench_closeup: %s/meshes/stanford_bunny.ply not found; skipped\n",
                    DMS_SHARED_DATA_DIR);
        return 0;
    }
    fs::path dir = fs::temp_directory_path() / ("bench_closeup_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    fs::path scene = dir / "closeup.pbrt";
    std::ofstream(scene) << SceneText(bunny, samples);

    std::vector<MethodRun> runs;
    for (const std::string &m : methods) {
        dms::pbrt::RenderJob job;
        job.sceneFile = scene.string();
        job.method = m;
        job.outFile = (dir / (m + ".exr")).string();
        job.statsJson = (dir / (m + ".json")).string();
        job.progress = false;
        auto t0 = std::chrono::steady_clock::now();
        dms::pbrt::RunRenderJob(job);
        MethodRun r;
        r.method = m;
        r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::ifstream f(job.statsJson);
        r.stats = nlohmann::json::parse(f);
        r.image = dms::pbrt::ReadImage(job.outFile);
        runs.push_back(std::move(r));
        std::fprintf(stderr, "bench_closeup: %s done in %.1f s\n", m.c_str(), runs.back().wall);
    }

    const MethodRun &ref = runs[0];
    std::FILE *out = std::fopen(csv.c_str(), "w");
    std::fprintf(out, "method,ms_seconds,total_seconds,ms_time_ratio,rmse_over_mean,"
                      "surface_samples,irradiance_full,fraction_full,ls_sampling,sc_sampling,"
                      "irradiance,rendering,shadow_rays\n");
    std::printf("%-10s %9s %9s %7s %10s %9s %8s %8s %8s %8s %8s\n", "method", "ms[s]", "total[s]",
                "t/tref", "rmse/mean", "samples", "full", "ls[s]", "sc[s]", "irr[s]", "pass2[s]");
    for (const MethodRun &r : runs) {
        double se = 0, sum = 0;
        for (size_t i = 0; i < ref.image.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                double d = r.image.pixels[i][c] - ref.image.pixels[i][c];
                se += d * d;
                sum += ref.image.pixels[i][c];
            }
        double n = 3.0 * ref.image.pixels.size();
        double rel = std::sqrt(se / n) / (sum / n);
        const auto &c = r.stats["counts"];
        const auto &t = r.stats["seconds"];
        double ms = MsSeconds(r.stats), msRef = MsSeconds(ref.stats);
        double full = c["irradiance_full"].get<double>() / std::max(1.0, c["surface_samples"].get<double>());
        std::printf("%-10s %9.2f %9.2f %7.3f %10.5f %9lld %8lld %8.2f %8.2f %8.2f %8.2f\n",
                    r.method.c_str(), ms, t["total"].get<double>(), ms / msRef, rel,
                    (long long)c["surface_samples"].get<int64_t>(),
                    (long long)c["irradiance_full"].get<int64_t>(), t["ls_sampling"].get<double>(),
                    t["sc_sampling"].get<double>(), t["irradiance"].get<double>(),
                    t["rendering"].get<double>());
        std::fprintf(out, "%s,%g,%g,%g,%g,%lld,%lld,%g,%g,%g,%g,%g,%lld\n", r.method.c_str(), ms,
                     t["total"].get<double>(), ms / msRef, rel,
                     (long long)c["surface_samples"].get<int64_t>(),
                     (long long)c["irradiance_full"].get<int64_t>(), full,
                     t["ls_sampling"].get<double>(), t["sc_sampling"].get<double>(),
                     t["irradiance"].get<double>(), t["rendering"].get<double>(),
                     (long long)c["shadow_rays"].get<int64_t>());
    }
    std::fclose(out);
    std::printf("bench_closeup: wrote %s (images and stats in %s)\n", csv.c_str(), dir.c_str());
    return 0;
}

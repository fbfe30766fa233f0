// bench_grain: the reconstruction grain of the flat slab through the whole host (issue 13).
//
// The validation slab (data/scenes/validation/slab.pbrt: 60 x 60 x 20 mm, sigma_a 0.05 /mm,
// sigma_s 1 /mm, g 0, eta 1.3, uniform sky of radiance 1, seen from straight above; the image
// covers the central 17.5 mm of the top face). The exact answer is the same value at every
// pixel, so the pixel-to-pixel spread is reconstruction grain. Prints, per method and sample
// spacing (radiuspermfp), the mean, the pixel std/mean, min and max, the time of the surface
// samples (incl. areas and kernel tables) and of libdms in total, and writes CSV.
// --inline uses a built-in variant instead (camera 400 mm away, 5 degrees, centre half of the
// image), with --res and --spp.
//
// usage: bench_grain [--methods reference,dms,jb,arbree] [--spacings 0.5,0.25,0.2] [--inline]
//                    [--res N] [--spp N] [--csv F] [--set name=value]...   (support/bench_cli.h)
//                    [--res 64] [--spp 4] [--csv out.csv] [--set name=value]...
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <dms_pbrt/image.h>
#include <dms_pbrt/render_job.h>

#include "bench_cli.h"

namespace fs = std::filesystem;

namespace {

std::string SlabScene(int res, int spp) {
    std::ostringstream s;
    s << "LookAt 0 400 0   0 0 0   0 0 1\n"
         "Camera \"perspective\" \"float fov\" [ 5 ]\n"
         "Film \"rgb\" \"integer xresolution\" [ "
      << res << " ] \"integer yresolution\" [ " << res
      << " ]\n"
         "Sampler \"zsobol\" \"integer pixelsamples\" [ "
      << spp
      << " ]\n"
         "Integrator \"reference\" \"integer envvpls\" [ 1024 ] \"integer indirectvpls\" [ 0 ]\n"
         "  \"integer areavpls\" [ 0 ]\n"
         "WorldBegin\n"
         "LightSource \"infinite\" \"rgb L\" [ 1 1 1 ]\n"
         "Material \"subsurface\" \"rgb sigma_a\" [ 0.05 0.05 0.05 ] \"rgb sigma_s\" [ 1 1 1 ]\n"
         "  \"float g\" [ 0 ] \"float eta\" [ 1.3 ] \"float scale\" [ 1 ]\n"
         "Shape \"trianglemesh\" \"point3 P\" [ -30 0 -30  30 0 -30  30 0 30  -30 0 30\n"
         "  -30 -20 -30  30 -20 -30  30 -20 30  -30 -20 30 ]\n"
         "  \"integer indices\" [ 0 2 1  0 3 2  4 5 6  4 6 7  0 1 5  0 5 4  1 2 6  1 6 5\n"
         "  2 3 7  2 7 6  3 0 4  3 4 7 ]\n";
    return s.str();
}

}  // namespace

int main(int argc, char **argv) {
    std::vector<std::string> methods = {"reference", "dms", "jb", "arbree"};
    std::vector<std::string> spacings = {"0.5", "0.25", "0.2"};
    std::vector<std::pair<std::string, std::string>> sets;
    int res = 64, spp = 4;
    bool inlineScene = false;
    std::string csv;
    CLI::App app{"Reconstruction grain of the validation slab through the whole host.",
                 "bench_grain"};
    dms_bench::AddListOption(app, "--methods", &methods, "methods");
    dms_bench::AddListOption(app, "--spacings", &spacings, "sample spacings (radiuspermfp)");
    app.add_option("--res", res, "--inline: image resolution")->capture_default_str();
    app.add_option("--spp", spp, "--inline: pixel samples")->capture_default_str();
    app.add_option("--csv", csv, "CSV file to write (default: none)");
    app.add_flag("--inline", inlineScene, "a built-in variant of the slab scene");
    dms_bench::AddSetOption(app, &sets);
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
    const fs::path dir = fs::temp_directory_path() / ("bench_grain_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    fs::path scene = fs::path(DMS_SOURCE_DIR) / "data/scenes/validation/slab.pbrt";
    if (inlineScene) {
        scene = dir / "slab.pbrt";
        std::ofstream(scene) << SlabScene(res, spp);
    }
    std::ofstream out;
    if (!csv.empty()) {
        out.open(csv);
        out << "method,radiuspermfp,samples,mean,std_over_mean,min,max,t_samples,t_irradiance,"
               "t_ls,t_sc,t_rendering,t_libdms\n";
    }
    std::printf("%-10s %8s %9s %9s %9s %9s %9s %9s %9s\n", "method", "spacing", "samples", "mean",
                "std/mean", "min/mean", "max/mean", "t_samp", "t_libdms");
    int status = 0;
    for (const std::string &sp : spacings)
        for (const std::string &m : methods) {
            dms::pbrt::RenderJob job;
            job.sceneFile = scene.string();
            job.method = m;
            job.outFile = (dir / (m + "_" + sp + ".exr")).string();
            job.statsJson = (dir / (m + "_" + sp + ".json")).string();
            job.progress = false;
            job.sets = sets;
            job.sets.emplace_back("radiuspermfp", sp);
            if (inlineScene) job.cropWindow = std::array<float, 4>{0.25f, 0.75f, 0.25f, 0.75f};
            try {
                dms::pbrt::RunRenderJob(job);
                dms::pbrt::Image img = dms::pbrt::ReadImage(job.outFile);
                nlohmann::json js;
                std::ifstream(job.statsJson) >> js;
                double sum = 0, sum2 = 0, mn = 1e30, mx = -1e30;
                int n = 0;
                // The crop window: the central half of the image (if the film kept the full
                // size, its centre).
                const bool full = inlineScene && img.width == res;
                const int x0 = full ? res / 4 : 0, x1 = full ? res * 3 / 4 : img.width;
                const int y0 = full ? res / 4 : 0, y1 = full ? res * 3 / 4 : img.height;
                for (int y = y0; y < y1; ++y)
                    for (int x = x0; x < x1; ++x) {
                        double v = img.At(x, y).g;
                        sum += v;
                        sum2 += v * v;
                        mn = std::min(mn, v);
                        mx = std::max(mx, v);
                        ++n;
                    }
                const double mean = sum / n;
                const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
                auto sec = [&](const char *k) {
                    return js["seconds"].contains(k) ? js["seconds"][k].get<double>() : 0.0;
                };
                const double tLib = sec("surface_samples") + sec("irradiance") + sec("ls_sampling") +
                                    sec("sc_sampling") + sec("rendering");
                const long samples = js["counts"].value("surface_samples", 0L);
                std::printf("%-10s %8s %9ld %9.5f %8.3f%% %9.4f %9.4f %8.3fs %8.3fs\n", m.c_str(),
                            sp.c_str(), samples, mean, 100 * sd / mean, mn / mean, mx / mean,
                            sec("surface_samples"), tLib);
                std::fflush(stdout);
                if (out)
                    out << m << ',' << sp << ',' << samples << ',' << mean << ',' << sd / mean << ','
                        << mn << ',' << mx << ',' << sec("surface_samples") << ','
                        << sec("irradiance") << ',' << sec("ls_sampling") << ','
                        << sec("sc_sampling") << ',' << sec("rendering") << ',' << tLib << '\n';
            } catch (const std::exception &e) {
                std::fprintf(stderr, "bench_grain: %s at %s: %s\n", m.c_str(), sp.c_str(), e.what());
                status = 1;
            }
        }
    fs::remove_all(dir);
    return status;
}

// bench_whole_image: where the time of a whole image goes, and what the diffuse shading costs
// and how accurate it is (issue 15, "the whole image, fast").
//
// 1. Renders the scene through the host (SubsurfaceIntegrator, the scene's own integrator
//    settings) with `diffuseshading "mrcspersample"` (every eye sample pays every light cluster)
//    and `"mrcs"` (a pixel's samples share the clusters), and prints the split of the image
//    loop: translucent part (the multiple-scattering call: surface samples, pass 1, pass 2) vs
//    non-translucent part (eye/mirror rays + diffuse shading), and the diffuse shadow rays per
//    pixel sample.
// 2. The diffuse surfaces' error against `diffuseshading "exact"` (every VPL at every sample):
//    both MRCS variants render the full image without the multiple-scattering term (the same
//    eye rays, VPLs and seed), the exact shading renders a crop window (it costs one shadow ray
//    per VPL per sample); RMSE/mean is taken over the crop's pixels whose every sub-pixel sample
//    sees a diffuse surface ("floor" pixels) and over all of the crop's pixels.
//
// usage: bench_whole_image [scene.pbrt] [--res N] [--spp N] [--clusters N] [--crop x0 x1 y0 y1]
//                          [--nthreads N] [--csv out.csv] [--no-exact] [--exact-cache F.exr]
//   default: data/scenes/validation/skin_sphere.pbrt (a Skin1 sphere on a diffuse floor under a
//   2x2 area light and a dim sky) at 256x256 (--res, 0: the scene's), 16 spp, crop
//   0.15 0.85 0.6 1 (the floor in front of the sphere, its shadow). --clusters overrides
//   mrcsclusters; --exact-cache reads the exact crop from F.exr if it exists, else writes it;
//   --interleaved-only skips the per-sample variant (it costs mrcsclusters rays per sample).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/integrator.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/render.h>
#include <dms_pbrt/vpls.h>

#include "bench_cli.h"

using namespace dms;
using namespace dms::pbrt;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
    std::string scene = DMS_SOURCE_DIR "/data/scenes/validation/skin_sphere.pbrt";
    int res = 256;
    int spp = 16;
    int clusters = 0;
    std::string exactCache;
    int nthreads = 0;
    std::array<float, 4> crop{0.15f, 0.85f, 0.6f, 1.f};
    std::string csv = "bench_whole_image.csv";
    bool exact = true;
    bool interleavedOnly = false;
};

/// Parses the command line (support/bench_cli.h); returns -1 to go on, else the exit code.
int Parse(int argc, char **argv, Args *a) {
    CLI::App app{"Where the time of a whole image goes; the diffuse shading's cost and error.",
                 "bench_whole_image"};
    app.add_option("scene", a->scene, "pbrt-v4 scene file")->capture_default_str();
    app.add_option("--res", a->res, "image resolution")->capture_default_str();
    app.add_option("--spp", a->spp, "pixel samples")->capture_default_str();
    app.add_option("--clusters", a->clusters, "MRCS light clusters (0: the scene's)");
    std::vector<float> crop;
    app.add_option("--crop", crop, "crop window of the exact shading: x0 x1 y0 y1")->expected(4);
    dms_bench::AddThreadsOption(app, &a->nthreads);
    dms_bench::AddCsvOption(app, &a->csv);
    app.add_flag("!--no-exact", a->exact, "skip the exact diffuse shading");
    app.add_option("--exact-cache", a->exactCache, "EXR that caches the exact shading");
    app.add_flag("--interleaved-only", a->interleavedOnly, "only the interleaved MRCS variant");
    const int rc = dms_bench::ParseCommandLine(app, argc, argv);
    if (crop.size() == 4) std::copy(crop.begin(), crop.end(), a->crop.begin());
    return rc;
}

std::unique_ptr<SubsurfaceIntegrator> MakeIntegrator(const SceneDescription &desc, const std::string &shading) {
    SceneEntity e = desc.integrator;
    e.parameters.Override("diffuseshading", shading, "string");
    std::vector<std::string> warnings;
    return SubsurfaceIntegrator::Create(e, "", true, &warnings);
}

/// True for pixels whose 4x4 grid of eye rays all hit a diffuse, non-emitting surface.
std::vector<uint8_t> FloorMask(const HostScene &s) {
    const Film &f = s.GetFilm();
    std::vector<uint8_t> mask(size_t(f.Width()) * size_t(f.Height()), 1);
    for (int y = 0; y < f.Height(); ++y)
        for (int x = 0; x < f.Width(); ++x)
            for (int k = 0; k < 16; ++k) {
                Ray r = s.Camera().GenerateRay(float(f.x0 + x) + (float(k % 4) + 0.5f) / 4,
                                               float(f.y0 + y) + (float(k / 4) + 0.5f) / 4);
                SurfaceHit h;
                if (!s.Geometry().Intersect(r, &h) || h.areaLight >= 0 ||
                    s.MaterialOf(h).kind != MaterialKind::Diffuse)
                    mask[size_t(y) * size_t(f.Width()) + size_t(x)] = 0;
            }
    return mask;
}

struct Error {
    double floor = 0, all = 0;
    int floorPixels = 0;
};

/// RMSE/mean of `img` (full image) against `ref` (crop of `crop`), over the mask and all pixels.
Error CropError(const Image &img, const Image &ref, const Film &crop, const Film &full,
                const std::vector<uint8_t> &mask) {
    double se[2] = {0, 0}, sum[2] = {0, 0};
    int n[2] = {0, 0};
    for (int y = 0; y < ref.height; ++y)
        for (int x = 0; x < ref.width; ++x) {
            RGB a = img.At(crop.x0 - full.x0 + x, crop.y0 - full.y0 + y), b = ref.At(x, y);
            bool fl = mask[size_t(y) * size_t(ref.width) + size_t(x)] != 0;
            for (int k = 0; k < 2; ++k) {
                if (k == 0 && !fl) continue;
                for (int c = 0; c < 3; ++c) {
                    se[k] += double(a[c] - b[c]) * double(a[c] - b[c]);
                    sum[k] += b[c];
                }
                n[k] += 3;
            }
        }
    Error e;
    for (int k = 0; k < 2; ++k) {
        double v = n[k] && sum[k] > 0 ? std::sqrt(se[k] / n[k]) / (sum[k] / n[k]) : 0;
        (k == 0 ? e.floor : e.all) = v;
    }
    e.floorPixels = n[0] / 3;
    return e;
}

}  // namespace

int main(int argc, char **argv) {
    Args args;
    if (int rc = Parse(argc, argv, &args); rc >= 0) return rc;
    SceneDescription desc;
    try {
        desc = ParseSceneFile(args.scene);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "bench_whole_image: %s\n", e.what());
        return 1;
    }
    if (args.res > 0) {
        desc.film.parameters.Override("xresolution", std::to_string(args.res), "integer");
        desc.film.parameters.Override("yresolution", std::to_string(args.res), "integer");
    }
    if (args.clusters > 0)
        desc.integrator.parameters.Override("mrcsclusters", std::to_string(args.clusters), "integer");
    HostSceneOptions ho;
    ho.permissive = true;
    auto scene = HostScene::Build(desc, ho);
    const Film &film = scene->GetFilm();
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    std::printf("scene %s: %dx%d, %d spp, mrcsclusters %d, threads %d\n", args.scene.c_str(), film.Width(),
                film.Height(), args.spp, args.clusters > 0 ? args.clusters : 300, args.nthreads > 0 ? args.nthreads : int(std::thread::hardware_concurrency()));
    FILE *csv = std::fopen(args.csv.c_str(), "w");
    if (csv)
        std::fprintf(csv, "shading,tracing_s,diffuse_s,multiple_scattering_s,nontranslucent_over_translucent,"
                          "diffuse_rays_per_sample,shadow_rays_per_sample,floor_rmse_over_mean,"
                          "crop_rmse_over_mean\n");

    RenderSettings rs;
    rs.spp = args.spp;
    rs.nthreads = args.nthreads;
    const char *shadings[2] = {"mrcspersample", "mrcs"};
    struct Row {
        double tracing = 0, diffuse = 0, ms = 0, diffuseRays = 0, allRays = 0;
    } rows[2];
    const int first = args.interleavedOnly ? 1 : 0;
    // 1. The time split through the host, with the translucent part.
    for (int k = first; k < 2; ++k) {
        auto integ = MakeIntegrator(desc, shadings[k]);
        IntegratorStats st = integ->Render(*scene, rs);
        const RenderOutput &o = st.render;
        rows[k] = {o.seconds.tracing, o.seconds.diffuse, o.seconds.multipleScattering,
                   double(o.counts.diffuseShadowRays) / double(o.counts.eyeRays),
                   double(st.shadowRays) / double(o.counts.eyeRays)};
        std::printf("%-14s tracing %6.2f s  diffuse %6.2f s  translucent (libdms) %6.2f s  "
                    "non-translucent / translucent %.2f  diffuse shadow rays per pixel sample %.1f "
                    "(all: %.1f)\n",
                    shadings[k], rows[k].tracing, rows[k].diffuse, rows[k].ms,
                    (rows[k].tracing + rows[k].diffuse) / rows[k].ms, rows[k].diffuseRays, rows[k].allRays);
    }
    // 2. The diffuse shading's error against every VPL at every sample.
    Error err[2];
    if (args.exact) {
        auto integ = MakeIntegrator(desc, "exact");
        const IntegratorSettings &is = integ->Settings();
        VplSet vpls = GenerateVpls(*scene, is.vpl);
        RenderSettings full = rs;
        full.bandRows = film.Height();  // one MRCS matrix over the image, as the integrator does
        Image img[2];
        for (int k = first; k < 2; ++k)
            img[k] = RenderImage(*scene, vpls, full, {},
                                 MrcsDiffuseShading(*scene, vpls.vpls, vpls.clampDistance, is.mrcs, k == 1))
                         .image;
        HostSceneOptions co = ho;
        co.cropWindow = args.crop;
        auto cropScene = HostScene::Build(desc, co);
        auto t0 = Clock::now();
        RenderOutput ref;
        if (!args.exactCache.empty() && std::filesystem::exists(args.exactCache)) {
            ref.image = ReadImage(args.exactCache);
            std::printf("exact reference on crop read from %s\n", args.exactCache.c_str());
        } else {
            ref = RenderImage(*cropScene, vpls, rs, {},
                              ExactDiffuseShading(*cropScene, vpls.vpls, vpls.clampDistance));
            std::printf("exact reference on crop [%.2f %.2f]x[%.2f %.2f]: %dx%d pixels, %.1f s, %.0f shadow "
                        "rays per pixel sample\n",
                        args.crop[0], args.crop[1], args.crop[2], args.crop[3], ref.image.width,
                        ref.image.height, std::chrono::duration<double>(Clock::now() - t0).count(),
                        double(ref.counts.diffuseShadowRays) / double(ref.counts.eyeRays));
            if (!args.exactCache.empty()) WriteImage(ref.image, args.exactCache);
        }
        if (ref.image.width != cropScene->GetFilm().Width() || ref.image.height != cropScene->GetFilm().Height()) {
            std::fprintf(stderr, "bench_whole_image: %s does not match the crop\n", args.exactCache.c_str());
            return 1;
        }
        std::vector<uint8_t> mask = FloorMask(*cropScene);
        for (int k = first; k < 2; ++k) {
            err[k] = CropError(img[k], ref.image, cropScene->GetFilm(), film, mask);
            std::printf("%-14s vs exact: RMSE/mean %.4f over %d floor pixels, %.4f over the crop\n",
                        shadings[k], err[k].floor, err[k].floorPixels, err[k].all);
        }
    }
    if (csv) {
        for (int k = first; k < 2; ++k)
            std::fprintf(csv, "%s,%.4f,%.4f,%.4f,%.4f,%.2f,%.2f,%.5f,%.5f\n", shadings[k], rows[k].tracing,
                         rows[k].diffuse, rows[k].ms, (rows[k].tracing + rows[k].diffuse) / rows[k].ms,
                         rows[k].diffuseRays, rows[k].allRays, err[k].floor, err[k].all);
        std::fclose(csv);
        std::printf("wrote %s\n", args.csv.c_str());
    }
    return 0;
}

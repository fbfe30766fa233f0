// Arbree et al. 2008 subsurface lightcuts vs the reference on the synthetic sphere scene of the
// tests (dms_test_scene.h): time, relative RMSE, triples per camera sample, form-factor cache hit
// rate and shadow rays for several relative errors and cache sizes. Prints a table and writes CSV.
//
// usage: bench_arbree [--csv=bench_arbree.csv] [--samples=20000] [--camera-samples=4000]
//                     [--threads=2] [--occluder=1]   (support/bench_cli.h: the convention)
#include <dms/arbree.h>
#include <dms/reference.h>
#include <dms/sampling/surface_samples.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench_cli.h"
#include "dms_test_scene.h"

using namespace dms;
using namespace dms_test;

int main(int argc, char **argv) {
    std::string csv = "bench_arbree.csv";
    int64_t nSamples = 20000;
    int nCamera = 4000, threads = 2;
    bool occluder = true;
    CLI::App app{"Arbree et al. 2008 against the reference on the synthetic sphere scene.",
                 "bench_arbree"};
    dms_bench::AddCsvOption(app, &csv);
    app.add_option("--samples", nSamples, "surface samples")->capture_default_str();
    app.add_option("--camera-samples", nCamera, "camera samples")->capture_default_str();
    dms_bench::AddThreadsOption(app, &threads);
    app.add_option("--occluder", occluder, "a sphere occluder in front of the object (0|1)")
        ->capture_default_str();
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;

    TestScene ts = MakeSphereScene(4, 0.03f, 512, 256, 0.2f, nCamera, Normalize(Vec3f(0.3f, 0, 1)), 0.2f, occluder, 2);
    SceneInput scene = ts.Input();
    CommonOptions common;
    common.surfaceSamplesPerObject = nSamples;
    common.nthreads = threads;
    common.seed = 1;
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, common);

    auto t0 = std::chrono::steady_clock::now();
    Result ref = RenderReference(scene, common, set);
    const double refSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double mean = Mean(ref.radiance);
    std::printf("scene: %zu surface samples, %zu VPLs, %zu camera samples, %d threads\n", set.size(),
                ts.lights.size(), ts.cameraSamples.size(), threads);
    std::printf("reference: %.3f s, %lld shadow rays\n", refSeconds, (long long)ref.stats.counts.shadowRays);

    FILE *f = std::fopen(csv.c_str(), "w");
    if (f) std::fprintf(f, "method,relerror,maxcut,cache,seconds,rel_rmse,triples_per_pixel,cache_hit_rate,shadow_rays,irradiance_full\n");
    if (f) std::fprintf(f, "reference,0,0,0,%.6f,0,%.1f,0,%lld,%lld\n", refSeconds,
                        double(ref.stats.counts.gatherNodes) / double(std::max<size_t>(1, ts.cameraSamples.size())),
                        (long long)ref.stats.counts.shadowRays, (long long)ref.stats.counts.irradianceFull);
    std::printf("%9s %7s %8s %8s %9s %10s %8s %11s %10s\n", "relerror", "maxcut", "cache", "seconds", "rel_rmse",
                "triples/px", "hit_rate", "shadow_rays", "irr_full");
    struct Config {
        float relErr;
        int maxCut;
        int64_t cache;
    };
    for (Config c : {Config{0.1f, 1000, 1'000'000}, Config{0.02f, 1000, 1'000'000}, Config{0.02f, 1000, 0},
                     Config{0.02f, 100000, 1'000'000}, Config{0.005f, 100000, 1'000'000}}) {
        ArbreeOptions o;
        o.relativeError = c.relErr;
        o.maxCut = c.maxCut;
        o.cacheEntries = c.cache;
        t0 = std::chrono::steady_clock::now();
        Result r = RenderArbree(scene, common, o, set);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rmse = Rmse(r.radiance, ref.radiance) / mean;
        const double tpp = double(r.stats.counts.gatherNodes) / double(std::max<int64_t>(1, r.stats.counts.cameraSamples));
        double worst = 0;
        for (size_t i = 0; i < r.radiance.size(); ++i)
            worst = std::max(worst, double(std::abs(r.radiance[i].r - ref.radiance[i].r)) / std::max(1e-3 * mean, double(ref.radiance[i].r)));
        std::printf("  mean ratio %.4f, worst red relative error %.3f\n", Mean(r.radiance) / mean, worst);
        const double hit = double(r.stats.counts.cacheHits) / double(std::max<int64_t>(1, r.stats.counts.cacheLookups));
        std::printf("%9.3f %7d %8lld %8.3f %9.5f %10.1f %8.3f %11lld %10lld\n", c.relErr, c.maxCut, (long long)c.cache, s,
                    rmse, tpp, hit, (long long)r.stats.counts.shadowRays, (long long)r.stats.counts.irradianceFull);
        if (f)
            std::fprintf(f, "arbree,%g,%d,%lld,%.6f,%.6f,%.1f,%.4f,%lld,%lld\n", c.relErr, c.maxCut, (long long)c.cache, s,
                         rmse, tpp, hit, (long long)r.stats.counts.shadowRays, (long long)r.stats.counts.irradianceFull);
    }
    if (f) std::fclose(f);
    return 0;
}

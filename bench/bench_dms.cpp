// bench_dms: the paper's Sculpture situation on a synthetic scene - a close-up where most of a
// translucent object is off screen. An icosphere with ~100k surface samples, camera samples only
// on a small patch of it, a few thousand VPLs (directional + omni, from one side) and a sphere
// occluder. Compares DMS (defaults), DMS without selective reconstruction, the Jensen-Buhler
// baseline (MSA 0.05, same LightSlice budget) and the exact reference: wall time, RMSE and
// RMSE/mean against the reference, the fraction of surface samples given accurate irradiance,
// and Table 2's breakdown. Prints a table and writes CSV.
//
// Usage: bench_dms [--csv=bench_dms.csv] [--samples=100000] [--threads=0]   (support/bench_cli.h)
#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/lights/light_clusters.h>
#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>
#if __has_include(<dms/reference.h>)
#include <dms/reference.h>
#define DMS_HAVE_REFERENCE 1
#endif

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "bench_cli.h"
#include "dms_test_scene.h"

using namespace dms;
using namespace dms_test;

namespace {

struct Row {
    std::string method;
    double seconds = 0;
    Result result;
};

double Now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char **argv) {
    std::string csv = "bench_dms.csv";
    int64_t nSamples = 100000;
    int threads = 0;
    CLI::App app{"Dual-Matrix Sampling, its variants, Jensen-Buhler and the reference on the "
                 "close-up sphere scene.",
                 "bench_dms"};
    dms_bench::AddCsvOption(app, &csv);
    app.add_option("--samples", nSamples, "surface samples")->capture_default_str();
    dms_bench::AddThreadsOption(app, &threads);
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;

    // Close-up (dms_test_scene.h): camera samples on ~2.5% of the sphere, 3000 VPLs, an occluder.
    TestScene ts = CloseUpSphereScene();
    SceneInput scene = ts.Input();
    CommonOptions common;
    common.surfaceSamplesPerObject = nSamples;
    common.nthreads = threads;
    common.seed = 11;

    double t0 = Now();
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, common);
    const double tSamples = Now() - t0;
    std::printf("scene: %zu surface samples (%.2f s), %zu VPLs, %zu camera samples, %zu triangles\n",
                set.size(), tSamples, scene.lights.size(), scene.cameraSamples.size(),
                ts.mesh.indices.size() / 3);

    // Raw visibility throughput on this scene (the irradiance stage is shadow-ray bound).
    {
        std::vector<ShadowRay> rays;
        std::vector<uint8_t> occ;
        for (size_t j = 0; j < set.size(); j += 7)
            for (size_t k = 0; k < scene.lights.size(); k += 97) {
                ShadowRay r;
                VplIrradiance(scene.lights[k], set.samples[j].p, set.samples[j].n, 0, 1e-4f, &r);
                rays.push_back(r);
            }
        occ.resize(rays.size());
        double a = Now();
        for (size_t b = 0; b < rays.size(); b += 4096) {
            size_t e = std::min(rays.size(), b + 4096);
            ts.visibility.Occluded(std::span<const ShadowRay>(rays.data() + b, e - b),
                                   std::span<uint8_t>(occ.data() + b, e - b));
        }
        double dt = Now() - a;
        std::printf("raw visibility (1 thread, test sphere occluder): %.1f Mrays/s\n",
                    double(rays.size()) / dt / 1e6);
    }

    // Profile of the LightSlice estimator on this scene, as DMS uses it (slices = 4096 surface
    // clusters, default budget): Prepare's stages, then Estimate at every sample (JB's irradiance
    // stage) for its shadow-ray throughput.
    {
        SurfaceSampleSet copy = set;
        SampleHierarchy h = SampleHierarchy::Build(&copy);
        std::vector<Slice> slices;
        for (uint32_t node : h.SurfaceClusters(DualMatrixOptions{}.surfaceClusters))
            slices.push_back({h.Node(node).first, h.Node(node).first + h.Node(node).count});
        std::vector<Vec3f> p, n;
        std::vector<float> eta;
        for (const SurfaceSample &smp : copy.samples) {
            p.push_back(smp.p);
            n.push_back(smp.n);
            eta.push_back(ts.media[0].Eta());
        }
        ReceiverSet rs;
        rs.p = p;
        rs.n = n;
        rs.eta = eta;
        LightSliceOptions lo;
        lo.budget = DualMatrixOptions{}.lightClusters;
        LightSliceEstimator est(lo);
        IrradiancePrepareStats ps;
        double a = Now();
        est.Prepare(rs, slices, scene.lights, ts.visibility, &ps);
        double tPrep = Now() - a;
        std::vector<RGB> e(copy.size());
        int64_t rays = 0;
        a = Now();
        for (size_t sl = 0; sl < slices.size(); ++sl) {
            std::vector<uint32_t> idx;
            for (uint32_t j = slices[sl].begin; j < slices[sl].end; ++j) idx.push_back(j);
            rays += est.Estimate(rs, idx, uint32_t(sl),
                                 std::span<RGB>(e.data() + slices[sl].begin, idx.size()));
        }
        double tEst = Now() - a;
        std::printf("LightSlice profile: %zu slices, Prepare %.2f s (reduced matrix %.2f s, %lld rays;"
                    " global clustering %.2f s; refinement %.2f s), %lld light clusters in all\n",
                    slices.size(), tPrep, ps.seconds.reducedMatrix, (long long)ps.shadowRays,
                    ps.seconds.globalClustering, ps.seconds.refinement,
                    (long long)ps.lightClusters);
        std::printf("LightSlice Estimate at every sample: %.2f s, %lld rays, %.1f Mrays/s "
                    "(all threads) vs raw visibility above\n",
                    tEst, (long long)rays, double(rays) / tEst / 1e6);
        std::fflush(stdout);
    }

    std::vector<Row> rows;
    auto run = [&](const std::string &name, auto f) {
        double a = Now();
        Result r = f();
        rows.push_back({name, Now() - a, std::move(r)});
        std::printf("  ran %-22s %.2f s\n", name.c_str(), rows.back().seconds);
        std::fflush(stdout);
    };
#ifdef DMS_HAVE_REFERENCE
    run("reference", [&] { return RenderReference(scene, common, set); });
#else
    run("reference(dms-exact)", [&] {
        DualMatrixOptions o;
        o.epsilon = 0;
        o.delta = 0;
        o.exactLights = true;
        o.selective = false;
        return RenderDualMatrix(scene, common, o, set);
    });
#endif
    DualMatrixOptions dmsDefaults;
    run("dms", [&] { return RenderDualMatrix(scene, common, dmsDefaults, set); });
    {
        DualMatrixOptions o = dmsDefaults;
        o.selective = false;
        run("dms-noselective", [&] { return RenderDualMatrix(scene, common, o, set); });
    }
    for (float t : {0.03f, 0.003f}) {  // threshold sweep around the defaults
        DualMatrixOptions o = dmsDefaults;
        o.epsilon = t;
        o.delta = t;
        char name[64];
        std::snprintf(name, sizeof name, "dms-eps=delta=%g", double(t));
        run(name, [&] { return RenderDualMatrix(scene, common, o, set); });
    }
    {
        // At this scale (~24 samples per cluster) LightSlice's per-slice refinement dominates
        // pass 1; fewer, larger surface clusters trade it against coarser selection.
        DualMatrixOptions o = dmsDefaults;
        o.surfaceClusters = 1024;
        run("dms-surfaceclusters=1024", [&] { return RenderDualMatrix(scene, common, o, set); });
    }
    JensenBuhlerOptions jbo;
    jbo.lightClusters = dmsDefaults.lightClusters;
    run("jb", [&] { return RenderJensenBuhler(scene, common, jbo, set); });
    {
        DualMatrixOptions o = dmsDefaults;
        o.exactLights = true;
        run("dms-exactlights", [&] { return RenderDualMatrix(scene, common, o, set); });
    }

    const std::vector<RGB> &ref = rows[0].result.radiance;
    const double mean = Mean(ref);
    std::ofstream out(csv);
    out << "method,seconds,rmse,rmse_over_mean,accurate_fraction,surface_samples,irradiance_full,"
           "ls_sampling_s,sc_sampling_s,irradiance_s,rendering_s,hierarchy_s,shadow_rays,"
           "gather_nodes,gather_nodes_per_camera_sample,irradiance_mrays_per_s\n";
    std::printf("\n%-26s %8s %10s %9s %8s | %7s %7s %8s %8s | %10s %9s\n", "method", "time[s]",
                "RMSE", "RMSE/mean", "accur.%", "LS[s]", "SC[s]", "irr[s]", "rend[s]",
                "shadowrays", "nodes/cs");
    for (const Row &r : rows) {
        const Stats &s = r.result.stats;
        double rmse = Rmse(r.result.radiance, ref);
        double frac = s.counts.surfaceSamples ? double(s.counts.irradianceFull) / double(s.counts.surfaceSamples) : 0;
        double npc = double(s.counts.gatherNodes) / double(std::max<int64_t>(1, s.counts.cameraSamples));
        double mrs = s.seconds.irradiance > 0 ? double(s.counts.shadowRays) / (s.seconds.irradiance + s.seconds.lsSampling) / 1e6 : 0;
        std::printf("%-26s %8.3f %10.3e %9.4f %8.1f | %7.3f %7.3f %8.3f %8.3f | %10lld %9.1f\n",
                    r.method.c_str(), r.seconds, rmse, rmse / mean, 100 * frac, s.seconds.lsSampling,
                    s.seconds.scSampling, s.seconds.irradiance, s.seconds.rendering,
                    (long long)s.counts.shadowRays, npc);
        out << r.method << ',' << r.seconds << ',' << rmse << ',' << rmse / mean << ',' << frac << ','
            << s.counts.surfaceSamples << ',' << s.counts.irradianceFull << ',' << s.seconds.lsSampling
            << ',' << s.seconds.scSampling << ',' << s.seconds.irradiance << ','
            << s.seconds.rendering << ',' << s.seconds.surfaceSamples << ',' << s.counts.shadowRays
            << ',' << s.counts.gatherNodes << ',' << npc << ',' << mrs << '\n';
    }
    std::printf("\nmean radiance of the reference: %.4e; CSV written to %s\n", mean, csv.c_str());
    return 0;
}

// bench_surface_samples: time to generate ~100k and ~1M Poisson-disk surface samples on an
// icosphere (327,680 triangles), with 1 and all threads. Prints wall and process CPU seconds
// (the CPU time tells the cost when the machine is shared) and writes CSV.
// Also times the sample hierarchy (build, refit) on the 1M set and the exact reference method for a
// few sample / VPL / camera-sample counts (all-visible visibility: the host's ray tracing is not
// part of libdms). usage: bench_surface_samples [--csv=bench_surface_samples.csv] [--quick]
// [--areas]   (support/bench_cli.h)
// --areas: only the cost of the area modes (Monte Carlo, uniform, exact Voronoi).
// --bunny / --mesh=F.ply [--samples=N] [--threads=T]: only the sampler on that mesh (the Stanford
// bunny of DMS_SHARED_DATA_DIR, the issue-11 close-up's object; skipped if absent), N samples
// (default 1e5) with the uniform and the Voronoi areas (their difference is the Voronoi cost),
// wall and process CPU seconds, best of 3 (needs the host's PLY reader).
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include <tbb/task_arena.h>

#include <dms/diffusion/profile.h>
#include <dms/reference.h>
#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>

#include "bench_cli.h"
#include "samples_test_meshes.h"
#include "shared_data.h"
#ifdef DMS_BENCH_HAVE_PLY
#include <dms_pbrt/ply.h>
#endif

namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
double Cpu(std::clock_t c0) { return double(std::clock() - c0) / CLOCKS_PER_SEC; }

class AllVisible final : public dms::Visibility {
  public:
    void Occluded(std::span<const dms::ShadowRay> rays, std::span<uint8_t> occ) const override {
        for (size_t i = 0; i < rays.size(); ++i) occ[i] = 0;
    }
};

void BenchHierarchy(const dms::test::OwnedMesh &mesh, float r, std::ofstream &csv) {
    dms::SurfaceSampleSet set;
    set.samples = dms::SampleMeshPoissonDisk(mesh.View(), r, 0, {});
    set.objects = {{0, uint32_t(set.size()), r, 0, false}};
    std::clock_t c0 = std::clock();
    auto t0 = std::chrono::steady_clock::now();
    dms::SampleHierarchy h = dms::SampleHierarchy::Build(&set);
    double build = Seconds(t0), buildCpu = Cpu(c0);
    std::vector<dms::RGB> e(set.size(), dms::RGB(1.f));
    c0 = std::clock();
    t0 = std::chrono::steady_clock::now();
    h.Refit(set.samples, e);
    double refit = Seconds(t0), refitCpu = Cpu(c0);
    std::printf("hierarchy: %zu samples, %zu nodes: build %.3f s (cpu %.3f), refit %.3f s (cpu %.3f)\n",
                set.size(), h.Nodes().size(), build, buildCpu, refit, refitCpu);
    csv << "hierarchy_build," << set.size() << ',' << build << ',' << buildCpu << '\n';
    csv << "hierarchy_refit," << set.size() << ',' << refit << ',' << refitCpu << '\n';
}

void BenchReference(const dms::test::OwnedMesh &mesh, double samples, int nVpl, int nCam, std::ofstream &csv) {
    dms::MediumCoefficients mc{dms::RGB(0.05f, 0.1f, 0.2f), dms::RGB(5.f), 1.3f};
    std::vector<dms::DiffusionProfile> media{dms::DiffusionProfile::Create(dms::ProfileModel::BetterDipole, mc)};
    std::vector<dms::TranslucentObject> objects{{mesh.View(), 0}};
    std::vector<dms::Vpl> lights;
    for (int i = 0; i < nVpl; ++i) {
        float phi = 2.f * float(M_PI) * (i + 0.5f) / nVpl, z = 1.f - 2.f * (i + 0.5f) / nVpl;
        float s = std::sqrt(1 - z * z);
        lights.push_back({dms::VplType::Directional, {s * std::cos(phi), s * std::sin(phi), z}, {}, dms::RGB(1.f / nVpl)});
    }
    std::vector<dms::CameraSample> cams;
    for (int i = 0; i < nCam; ++i) {
        float phi = 2.4f * i, z = 1.f - 2.f * (i + 0.5f) / nCam, s = std::sqrt(1 - z * z);
        dms::Vec3f n{s * std::cos(phi), s * std::sin(phi), z};
        cams.push_back({n, n, n, 0});
    }
    AllVisible vis;
    dms::SceneInput scene;
    scene.objects = objects;
    scene.media = media;
    scene.lights = lights;
    scene.cameraSamples = cams;
    scene.visibility = &vis;
    dms::CommonOptions o;
    o.surfaceSamplesPerObject = int64_t(samples);
    std::clock_t c0 = std::clock();
    dms::Result r = dms::RenderReference(scene, o);
    double cpu = Cpu(c0);
    const dms::Stats &st = r.stats;
    std::printf("reference: %lld samples, %d VPLs, %d camera samples: samples %.3f s, irradiance %.3f s, "
                "rendering %.3f s (process cpu %.2f s), %lld rays, %lld terms\n",
                (long long)st.counts.surfaceSamples, nVpl, nCam, st.seconds.surfaceSamples, st.seconds.irradiance,
                st.seconds.rendering, cpu, (long long)st.counts.shadowRays, (long long)st.counts.gatherNodes);
    csv << "reference," << st.counts.surfaceSamples << ',' << nVpl << ',' << nCam << ',' << st.seconds.surfaceSamples
        << ',' << st.seconds.irradiance << ',' << st.seconds.rendering << ',' << cpu << '\n';
}

/// Cost of the sample areas (issue 13): the same samples with Monte Carlo, uniform (A/N) and
/// exact restricted Voronoi areas, one thread, CPU seconds, on the icosphere (small triangles)
/// and on a square of two triangles (large triangles), ~1e5 samples each.
void BenchAreas(std::ofstream &csv) {
    struct Case {
        const char *name;
        dms::test::OwnedMesh mesh;
    };
    Case cases[] = {{"icosphere", dms::test::MakeIcosphere(7)}, {"square", dms::test::MakeSquare(1.f, 1)}};
    for (Case &c : cases) {
        const double area = dms::MeshArea(c.mesh.View());
        const float r = float(std::sqrt(area / (dms::kAreaPerSampleFactor * 1e5)));
        double mc = 0;
        for (auto [mode, name] : {std::pair{dms::SampleAreas::MonteCarlo, "montecarlo"},
                                  std::pair{dms::SampleAreas::Uniform, "uniform"},
                                  std::pair{dms::SampleAreas::Voronoi, "voronoi"}}) {
            tbb::task_arena arena(1);
            dms::SurfaceSamplerOptions o;
            o.seed = 1;
            o.areas = mode;
            size_t n = 0;
            double best = 1e30;
            for (int rep = 0; rep < 2; ++rep) {
                std::clock_t c0 = std::clock();
                arena.execute([&] { n = dms::SampleMeshPoissonDisk(c.mesh.View(), r, 0, o).size(); });
                best = std::min(best, Cpu(c0));
            }
            if (mode == dms::SampleAreas::MonteCarlo) mc = best;
            std::printf("areas %-10s %-10s %zu samples: %.3f cpu s (x%.2f of montecarlo)\n", c.name, name, n,
                        best, best / mc);
            csv << "areas_" << name << ',' << c.name << ',' << n << ',' << best << '\n';
        }
    }
}

/// The sampler alone on one mesh: uniform areas (Poisson disk only) and Voronoi areas.
int BenchMesh(const std::string &path, double target, int threads, std::ofstream &csv) {
#ifdef DMS_BENCH_HAVE_PLY
    dms::pbrt::PlyMesh ply = dms::pbrt::ReadPly(path);
    const dms::TriangleMeshView view{ply.p, ply.indices, ply.n};
    const double area = dms::MeshArea(view);
    const float r = float(std::sqrt(area / (dms::kAreaPerSampleFactor * target)));
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    std::printf("%s: %zu triangles, radius %g, %d threads\n", path.c_str(), ply.indices.size() / 3, r,
                arena.max_concurrency());
    csv << "mode,triangles,samples,threads,seconds,cpu_seconds\n";
    for (auto [mode, name] : {std::pair{dms::SampleAreas::Uniform, "uniform"},
                              std::pair{dms::SampleAreas::Voronoi, "voronoi"}}) {
        dms::SurfaceSamplerOptions o;
        o.areas = mode;
        size_t n = 0;
        double best = 1e30, cpu = 0;
        for (int rep = 0; rep < 3; ++rep) {
            std::clock_t c0 = std::clock();
            auto t0 = std::chrono::steady_clock::now();
            arena.execute([&] { n = dms::SampleMeshPoissonDisk(view, r, 0, o).size(); });
            const double wall = Seconds(t0);
            if (wall < best) { best = wall; cpu = Cpu(c0); }
        }
        std::printf("%-8s %zu samples: %.3f s (cpu %.3f)\n", name, n, best, cpu);
        csv << name << ',' << ply.indices.size() / 3 << ',' << n << ',' << arena.max_concurrency() << ','
            << best << ',' << cpu << '\n';
    }
    return 0;
#else
    (void)target; (void)threads; (void)csv;
    std::printf("bench_surface_samples: built without the host's PLY reader; %s skipped\n", path.c_str());
    return 0;
#endif
}

}  // namespace

int main(int argc, char **argv) {
    std::string csvPath = "bench_surface_samples.csv";
    bool quick = false, areasOnly = false;
    CLI::App app{"Poisson-disk surface samples, sample hierarchy and exact reference: time.",
                 "bench_surface_samples"};
    dms_bench::AddCsvOption(app, &csvPath);
    app.add_flag("--quick", quick, "smaller problems");
    app.add_flag("--areas", areasOnly, "only the cost of the area modes");
    bool bunny = false;
    std::string meshPath;
    double meshTarget = 1e5;
    int meshThreads = 0;
    app.add_flag("--bunny", bunny, "only the sampler on the Stanford bunny (shared data)");
    app.add_option("--mesh", meshPath, "only the sampler on this PLY mesh");
    app.add_option("--samples", meshTarget, "target sample count of --bunny / --mesh")->capture_default_str();
    dms_bench::AddThreadsOption(app, &meshThreads);
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
    if (bunny && meshPath.empty()) {
        const std::filesystem::path p = dms_test::SharedData("meshes/stanford_bunny.ply");
        if (p.empty()) {
            std::printf("bench_surface_samples: %s\n",
                        dms_test::SharedDataMissing("meshes/stanford_bunny.ply").c_str());
            return 0;
        }
        meshPath = p.string();
    }
    if (!meshPath.empty()) {
        std::ofstream csv(csvPath);
        return BenchMesh(meshPath, meshTarget, meshThreads, csv);
    }
    if (areasOnly) {
        std::ofstream csv(csvPath);
        csv << "mode,mesh,samples,cpu_seconds\n";
        BenchAreas(csv);
        return 0;
    }
    const int subdiv = 7;  // 327,680 triangles
    dms::test::OwnedMesh mesh = dms::test::MakeIcosphere(subdiv);
    const double area = dms::MeshArea(mesh.View());
    std::ofstream csv(csvPath);
    csv << "target,threads,triangles,radius,samples,seconds,cpu_seconds,samples_per_second,area_per_sample_over_r2\n";
    std::printf("%10s %8s %10s %10s %10s %10s %14s\n", "target", "threads", "radius", "samples", "seconds",
                "cpu_s", "samples/s");
    const int hw = tbb::this_task_arena::max_concurrency();
    for (double target : {1e5, 1e6}) {
        if (quick && target > 1e5) break;
        float r = float(std::sqrt(area / (dms::kAreaPerSampleFactor * target)));
        for (int threads : {1, hw}) {
            tbb::task_arena arena(threads);
            dms::SurfaceSamplerOptions o;
            o.seed = 1;
            size_t n = 0;
            double best = 1e30, cpu = 0;
            for (int rep = 0; rep < 2; ++rep) {
                std::clock_t c0 = std::clock();
                auto t0 = std::chrono::steady_clock::now();
                arena.execute([&] { n = dms::SampleMeshPoissonDisk(mesh.View(), r, 0, o).size(); });
                double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                if (wall < best) { best = wall; cpu = double(std::clock() - c0) / CLOCKS_PER_SEC; }
            }
            std::printf("%10.0f %8d %10.5f %10zu %10.3f %10.3f %14.0f\n", target, threads, r, n, best, cpu, n / best);
            csv << target << ',' << threads << ',' << mesh.NumTriangles() << ',' << r << ',' << n << ','
                << best << ',' << cpu << ',' << n / best << ',' << area / n / (double(r) * r) << '\n';
            if (hw == 1) break;
        }
    }
    csv << "# stage,samples,[vpls,cameras,]seconds...,cpu_seconds\n";
    BenchHierarchy(mesh, float(std::sqrt(area / (dms::kAreaPerSampleFactor * (quick ? 1e5 : 1e6)))), csv);
    BenchReference(mesh, 1e5, 64, 1000, csv);
    if (!quick) BenchReference(mesh, 1e5, 1024, 10000, csv);
    std::printf("CSV: %s\n", csvPath.c_str());
    return 0;
}

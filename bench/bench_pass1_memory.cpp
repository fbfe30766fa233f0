// bench_pass1_memory: heap memory of DMS's pass 1 (and of JB's irradiance pass) against the size
// of the surface sample set (issue 11's memory target: at 1M samples, pass 1's peak stays below
// twice the size of the sample set itself, and nothing of size S x L is stored beyond what the
// estimator needs).
//
// Every operator new / delete of the process is counted (bytes live and their peak); the
// methods' progress callback marks the stage boundaries, so the table gives, per stage, the live
// bytes when it starts and the peak while it runs, relative to the live bytes when the method is
// called (the scene, the lights and the caller's sample set already exist then). The hierarchy
// (a private reordered copy of the samples plus its nodes, shared by both passes) is measured on
// its own first, so that pass 1 proper = the stages after it. Allocations that bypass operator
// new (TBB's internal pools) are not counted; the synthetic scene has no Embree.
//
// Scene: the close-up of bench_dms (icosphere, camera samples on ~2.5% of it, 2000 directional +
// 1000 omni VPLs, an occluder sphere), at N surface samples (default 1M).
//
// usage: bench_pass1_memory [--samples N=1000000] [--threads N=0] [--runs=dms,dmsmoved,dmsall,jb]
//                           [--csv FILE]  (--help: the options)
//   runs: dms (defaults, on a private copy of the set), dmsmoved (defaults, the set handed over:
//   RenderDualMatrix(..., SurfaceSampleSet &&), as the overload without prebuilt samples does),
//   dmsall (selective false: every sample gets light, nothing culled; lightclusters 30 so that
//   its irradiance stage stays short - the setup's reduced matrix is the same rows x L), jb.
//   The CSV has one row per run and stage: MB at its start and peak, and peak / sample set.
//   Pass 1 ends with the Refit of the hierarchy (its allocation counts in the last pass-1 stage).
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>

#include "bench_cli.h"
#include "dms_test_scene.h"

namespace {

std::atomic<int64_t> gLive{0}, gPeak{0};

void Count(int64_t bytes) {
    int64_t now = gLive.fetch_add(bytes, std::memory_order_relaxed) + bytes;
    int64_t peak = gPeak.load(std::memory_order_relaxed);
    while (now > peak && !gPeak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
    }
}

// Each block carries its size in a 16-byte header (keeps the alignment malloc gives).
constexpr size_t kHeader = 16;

void *Allocate(size_t n) {
    void *p = std::malloc(n + kHeader);
    if (!p) throw std::bad_alloc();
    *static_cast<size_t *>(p) = n;
    Count(int64_t(n));
    return static_cast<char *>(p) + kHeader;
}

void Free(void *q) {
    if (!q) return;
    void *p = static_cast<char *>(q) - kHeader;
    Count(-int64_t(*static_cast<size_t *>(p)));
    std::free(p);
}

double Mb(int64_t b) { return double(b) / (1024.0 * 1024.0); }

/// Live bytes at the start of each stage and the peak while it runs, from the progress callback.
/// "sc_sampling" and "ls_setup" tick once when done (the segment that just ended was theirs);
/// the other stages tick while they run (a segment takes the name of its first tick).
struct StageMemory {
    struct Stage {
        std::string name;
        int64_t liveAtStart = 0, peak = 0;
    };
    std::vector<Stage> stages;
    int64_t base = 0;
    void Begin(const std::string &name) {
        Close();
        stages.push_back({name, gLive.load(), 0});
        gPeak.store(gLive.load());
    }
    void Close() {
        if (!stages.empty()) stages.back().peak = std::max(stages.back().peak, gPeak.load());
    }
    void OnProgress(const char *stage, int64_t, int64_t) {
        std::string s = stage;
        if (s == "sc_sampling" || s == "ls_setup") {
            if (stages.back().name.empty() || stages.back().name == "hierarchy +")
                stages.back().name += s;
            else
                stages.back().name = s;
            Begin("");
        } else if (stages.back().name.empty()) {
            stages.back().name = s;
        } else if (stages.back().name != s) {
            Begin(s);
        }
    }
};

void PrintStages(const char *who, StageMemory &m, int64_t sampleBytes, std::ofstream *csv,
                 const std::string &run) {
    m.Close();
    std::printf("%s: live bytes relative to the call (MB), sample set %.1f MB\n", who,
                Mb(sampleBytes));
    std::printf("  %-26s %10s %10s %14s\n", "stage (up to its end)", "at start", "peak",
                "peak/sampleset");
    int64_t pass1Peak = 0;
    for (const auto &s : m.stages) {
        if (s.name.empty()) continue;
        std::printf("  %-26s %10.1f %10.1f %14.2f\n", s.name.c_str(), Mb(s.liveAtStart - m.base),
                    Mb(s.peak - m.base), double(s.peak - m.base) / double(sampleBytes));
        if (s.name != "rendering") pass1Peak = std::max(pass1Peak, s.peak - m.base);
        if (*csv)
            *csv << run << ',' << s.name << ',' << Mb(s.liveAtStart - m.base) << ','
                 << Mb(s.peak - m.base) << ',' << double(s.peak - m.base) / double(sampleBytes) << '\n';
    }
    if (*csv)
        *csv << run << ",pass1_peak,," << Mb(pass1Peak) << ',' << double(pass1Peak) / double(sampleBytes)
             << '\n';
    std::printf("  peak before pass 2: %.1f MB = %.2f x the sample set\n", Mb(pass1Peak),
                double(pass1Peak) / double(sampleBytes));
}

}  // namespace

void *operator new(size_t n) { return Allocate(n); }
void *operator new[](size_t n) { return Allocate(n); }
void operator delete(void *p) noexcept { Free(p); }
void operator delete[](void *p) noexcept { Free(p); }
void operator delete(void *p, size_t) noexcept { Free(p); }
void operator delete[](void *p, size_t) noexcept { Free(p); }

using namespace dms;
using namespace dms_test;

int main(int argc, char **argv) {
    int64_t nSamples = 1000000;
    int threads = 0;
    std::vector<std::string> runs = {"dms", "dmsmoved", "dmsall", "jb"};
    std::string csvPath;
    CLI::App app{"Heap memory of DMS's pass 1 (and JB's irradiance pass) against the size of the "
                 "surface sample set (every operator new counted).",
                 "bench_pass1_memory"};
    app.add_option("--samples", nSamples, "surface samples of the close-up")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    dms_bench::AddThreadsOption(app, &threads);
    dms_bench::AddListOption(app, "--runs", &runs, "runs: dms, dmsmoved, dmsall, jb")
        ->check(CLI::IsMember({"dms", "dmsmoved", "dmsall", "jb"}));
    app.add_option("--csv", csvPath, "CSV file to write (run,stage,start_mb,peak_mb,peak_ratio)");
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
    auto wanted = [&](const std::string &r) { return std::find(runs.begin(), runs.end(), r) != runs.end(); };
    std::ofstream csv;
    if (!csvPath.empty()) {
        csv.open(csvPath);
        csv << "run,stage,start_mb,peak_mb,peak_ratio\n";
    }
    TestScene ts = CloseUpSphereScene();
    SceneInput scene = ts.Input();
    CommonOptions common;
    common.surfaceSamplesPerObject = nSamples;
    common.nthreads = threads;
    common.seed = 11;
    common.singleScattering = false;
    SurfaceSampleSet set = GenerateSurfaceSamples(scene, common);
    const int64_t sampleBytes = int64_t(set.samples.capacity() * sizeof(SurfaceSample));
    std::printf("scene: %zu surface samples (%zu bytes each), %zu VPLs, %zu camera samples\n",
                set.size(), sizeof(SurfaceSample), scene.lights.size(),
                scene.cameraSamples.size());
    std::printf("S x L: %zu x %zu x 12 bytes = %.1f MB (never stored whole)\n", set.size(),
                scene.lights.size(), Mb(int64_t(set.size() * scene.lights.size() * 12)));

    {  // The hierarchy both passes share: a reordered copy of the samples and its nodes.
        int64_t base = gLive.load();
        gPeak.store(base);
        SurfaceSampleSet copy = set;
        SampleHierarchy h = SampleHierarchy::Build(&copy);
        std::printf("hierarchy (copy + nodes): live %.1f MB (%.2f x), peak while built %.1f MB (%.2f x)\n",
                    Mb(gLive.load() - base), double(gLive.load() - base) / double(sampleBytes),
                    Mb(gPeak.load() - base), double(gPeak.load() - base) / double(sampleBytes));
    }
    {  // The same built in place on the caller's set (the overloads taking the samples over),
       // without the permutation (as the methods build it), then refit (pass 2's gather data).
        SurfaceSampleSet own = set;
        int64_t base = gLive.load();
        gPeak.store(base);
        SampleHierarchyOptions ho;
        ho.keepPermutation = false;
        SampleHierarchy h = SampleHierarchy::Build(&own, ho);
        std::printf("hierarchy in place (nodes, no permutation): live %.1f MB (%.2f x), peak while "
                    "built %.1f MB (%.2f x), %zu nodes of %zu bytes\n",
                    Mb(gLive.load() - base), double(gLive.load() - base) / double(sampleBytes),
                    Mb(gPeak.load() - base), double(gPeak.load() - base) / double(sampleBytes),
                    h.Nodes().size(), sizeof(SampleNode));
        std::vector<RGB> e(own.size(), RGB(1.f));
        const int64_t beforeRefit = gLive.load();
        h.Refit(own.samples, e);
        std::printf("  Refit adds the gather data: %.1f MB (%zu of %zu bytes)\n",
                    Mb(gLive.load() - beforeRefit), h.GatherNodes().size(), sizeof(GatherNode));
    }

    auto measure = [&](const char *run, const char *who, auto render, SurfaceSampleSet *moved = nullptr) {
        SurfaceSampleSet own;
        if (moved) own = set;  // the caller's set, handed over (made before the base)
        StageMemory m;
        m.base = gLive.load();
        m.Begin("hierarchy +");
        CommonOptions c = common;
        c.progress = [&](const char *stage, int64_t done, int64_t total) {
            m.OnProgress(stage, done, total);
        };
        Result r = moved ? render(c, std::move(own)) : render(c, SurfaceSampleSet());
        PrintStages(who, m, sampleBytes, &csv, run);
        std::printf("  irradiance_full %lld of %lld samples, shadow rays %lld\n",
                    (long long)r.stats.counts.irradianceFull,
                    (long long)r.stats.counts.surfaceSamples, (long long)r.stats.counts.shadowRays);
        std::fflush(stdout);
    };
    if (wanted("dms")) measure("dms", "dms (defaults)", [&](const CommonOptions &c, SurfaceSampleSet &&) {
        return RenderDualMatrix(scene, c, DualMatrixOptions{}, set);
    });
    SurfaceSampleSet handedOver;
    if (wanted("dmsmoved"))
        measure("dmsmoved", "dms (defaults), the sample set handed over (reordered in place, no copy)",
                [&](const CommonOptions &c, SurfaceSampleSet &&own) {
                    return RenderDualMatrix(scene, c, DualMatrixOptions{}, std::move(own));
                }, &handedOver);
    if (wanted("dmsall")) measure("dmsall", "dms selective=false lightclusters=30 (every sample gets light)", [&](const CommonOptions &c, SurfaceSampleSet &&) {
        DualMatrixOptions o;
        o.selective = false;
        o.lightClusters = 30;
        return RenderDualMatrix(scene, c, o, set);
    });
    if (wanted("jb")) measure("jb", "jb (defaults)", [&](const CommonOptions &c, SurfaceSampleSet &&) {
        return RenderJensenBuhler(scene, c, JensenBuhlerOptions{}, set);
    });
    return 0;
}

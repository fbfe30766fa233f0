// bench_arbree_scene: the Arbree et al. 2008 baseline on a scene file through the host, against
// the exact reference on the SAME camera samples, surface samples and VPLs, with dms and jb for
// comparison. Measures the multiple-scattering radiance per camera sample (the part the methods
// compute; diffuse shading is skipped): RMSE/mean, the largest |error| / mean, mean ratio, time
// (wall and process CPU), cut sizes (mean and largest per camera sample) and the form-factor cache
// hit rate.
//
// usage: bench_arbree_scene SCENE.pbrt [--spp N] [--threads N] [--refcache FILE]
//                           [--relerrors 0.05,0.02,0.01] [--maxcut N] [--cache N]
//                           [--treeseeds 0,1,2] [--methods arbree,dms,jb] [--set name=value]...
//                           [--csv out.csv] [--dump PREFIX]   (support/bench_cli.h: --name=value
//                           works too)
//   --refcache stores the reference radiance (binary) and reuses it only when its key matches: a
//   hash of everything the reference depends on (the scene file's text, the --set values, the
//   camera samples, surface samples, VPLs, media (Rd and eta), the common options and the version
//   of the reference's code, DMS_REFERENCE_CODE_HASH); otherwise it renders and overwrites it
//   (the reference is by far the slowest run).
//   --dump writes PREFIXcameras.bin (per camera sample p, n, wo: 9 floats), PREFIXreference.bin
//   and PREFIX<method>_<setting>.bin (per camera sample RGB, 3 floats), to locate bad pixels.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>

#include <dms/arbree.h>
#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/reference.h>
#include <dms/sampling/surface_samples.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/integrator.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/render.h>
#include <dms_pbrt/vpls.h>

#include "bench_cli.h"
#include "reference_code_hash.h"

using namespace dms;
using namespace dms::pbrt;

namespace {

double Now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// CPU seconds of this process (user + system, all threads): less sensitive than wall time to
/// other load on a shared machine.
double CpuNow() {
    struct rusage ru {};
    ::getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

struct Error {
    double rmseOverMean = 0, maxOverMean = 0, meanRatio = 0;
};

Error Compare(const std::vector<RGB> &img, const std::vector<RGB> &ref) {
    double se = 0, sum = 0, sumImg = 0, maxAbs = 0;
    for (size_t i = 0; i < ref.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double d = double(img[i][c]) - double(ref[i][c]);
            se += d * d;
            sum += ref[i][c];
            sumImg += img[i][c];
            maxAbs = std::max(maxAbs, std::abs(d));
        }
    const double n = 3.0 * double(std::max<size_t>(1, ref.size()));
    const double mean = sum / n;
    Error e;
    e.rmseOverMean = mean > 0 ? std::sqrt(se / n) / mean : 0;
    e.maxOverMean = mean > 0 ? maxAbs / mean : 0;
    e.meanRatio = sum > 0 ? sumImg / sum : 0;
    return e;
}

/// FNV-1a over values, field by field (no padding bytes), stable across runs.
struct KeyHash {
    uint64_t h = 1469598103934665603ull;
    void Bytes(const void *p, size_t n) {
        const unsigned char *c = static_cast<const unsigned char *>(p);
        for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
    }
    template <typename T> void Pod(T v) { Bytes(&v, sizeof v); }
    void Str(const std::string &s) {
        Pod(uint64_t(s.size()));
        Bytes(s.data(), s.size());
    }
    void V(Vec3f v) { Pod(v.x), Pod(v.y), Pod(v.z); }
    void C(RGB c) { Pod(c[0]), Pod(c[1]), Pod(c[2]); }
};

/// The reference cache key (see the usage above).
uint64_t ReferenceKey(const std::string &sceneText, const std::vector<std::pair<std::string, std::string>> &sets,
                      const SceneInput &in, const CommonOptions &common, const SurfaceSampleSet &set) {
    KeyHash k;
    k.Str("bench_arbree_scene reference v2|code " DMS_REFERENCE_CODE_HASH);
    k.Str(sceneText);
    for (const auto &[n, v] : sets) k.Str(n + "=" + v);
    k.Pod(uint64_t(in.cameraSamples.size()));
    for (const CameraSample &c : in.cameraSamples) k.V(c.p), k.V(c.n), k.V(c.wo), k.Pod(c.object);
    k.Pod(uint64_t(set.samples.size()));
    for (const SurfaceSample &x : set.samples) k.V(x.p), k.V(x.n), k.Pod(x.area), k.Pod(x.object);
    for (const ObjectSampleRange &o : set.objects) k.Pod(o.first), k.Pod(o.count);
    k.Pod(uint64_t(in.lights.size()));
    for (const Vpl &l : in.lights)
        k.Pod(int(l.type)), k.V(l.p), k.V(l.n), k.C(l.intensity), k.Pod(l.cosFalloffStart), k.Pod(l.cosFalloffEnd);
    for (const TranslucentObject &o : in.objects) k.Pod(o.medium);
    for (const DiffusionProfile &m : in.media) {  // a fingerprint: Rd over 1e-4 .. 1e2 scene units
        k.Pod(m.Eta());
        for (int i = 0; i <= 48; ++i) k.C(m.Rd(1e-4f * std::pow(10.f, float(i) / 8)));
        for (float cosO : {0.f, 0.5f, 1.f}) k.C(RGB(ExitFactor(m, cosO, common.exitNormalization)));
    }
    k.Pod(in.rayEpsilon);
    k.Pod(common.vplClampDistance), k.Pod(int(common.exitNormalization)), k.Pod(common.singleScattering);
    k.Pod(common.singleScatteringSamples), k.Pod(common.seed);
    return k.h;
}

}  // namespace

int main(int argc, char **argv) {
    std::string scenePath;
    int spp = 0, threads = 2, maxCut = 0;
    std::vector<std::string> treeSeeds = {"0"};
    long long cache = -1;
    std::string refCache, dump, csv = "bench_arbree_scene.csv";
    std::vector<std::string> relErrors = {"0.05", "0.02", "0.01"}, methods = {"arbree", "dms", "jb"};
    std::vector<std::pair<std::string, std::string>> sets;
    CLI::App app{"Arbree et al. 2008 on a scene file against the exact reference on the same "
                 "samples, with dms and jb for comparison.",
                 "bench_arbree_scene"};
    app.add_option("scene", scenePath, "pbrt-v4 scene file")->required();
    app.add_option("--spp", spp, "pixel samples (0: the scene's)");
    dms_bench::AddThreadsOption(app, &threads);
    app.add_option("--refcache", refCache, "file that caches the reference radiance");
    dms_bench::AddListOption(app, "--relerrors", &relErrors, "Arbree relative errors");
    app.add_option("--maxcut", maxCut, "Arbree maximal cut (0: default)");
    app.add_option("--cache", cache, "form-factor cache entries (-1: default)");
    dms_bench::AddListOption(app, "--treeseeds", &treeSeeds, "light-tree seeds");
    dms_bench::AddListOption(app, "--methods", &methods, "methods besides the reference");
    dms_bench::AddSetOption(app, &sets);
    dms_bench::AddCsvOption(app, &csv);
    app.add_option("--dump", dump, "write the camera samples and every result as PREFIX*.bin");
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;

    std::string sceneText;
    {
        std::ifstream f(scenePath, std::ios::binary);
        sceneText.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
    SceneDescription desc = ParseSceneFile(scenePath);
    for (const auto &[k, v] : sets)
        desc.integrator.parameters.Override(k, v, SubsurfaceIntegrator::ParameterType(k));
    auto integrator = SubsurfaceIntegrator::Create(desc.integrator, "arbree", false, nullptr);
    const IntegratorSettings &settings = integrator->Settings();
    std::unique_ptr<HostScene> host = HostScene::Build(desc, {});
    VplSet vpls = GenerateVpls(*host, settings.vpl);
    CommonOptions common = settings.common;
    common.nthreads = threads;
    common.vplClampDistance = vpls.clampDistance;

    std::FILE *out = std::fopen(csv.c_str(), "w");
    if (out)
        std::fprintf(out, "method,setting,seconds,cpu_seconds,rmse_over_mean,max_over_mean,mean_ratio,mean_cut,max_cut,"
                          "cache_hit_rate,shadow_rays\n");

    MultipleScatteringFn ms = [&](std::span<const CameraSample> cameraSamples) {
        SceneInput in = host->MakeSceneInput(vpls.vpls, cameraSamples);
        SurfaceSampleSet set = GenerateSurfaceSamples(in, common);
        std::printf("scene %s: %zu camera samples, %zu surface samples, %zu VPLs, %d threads\n",
                    scenePath.c_str(), cameraSamples.size(), set.size(), vpls.vpls.size(), threads);
        std::vector<RGB> ref;
        const uint64_t key = ReferenceKey(sceneText, sets, in, common, set);
        static constexpr char kMagic[8] = {'D', 'M', 'S', 'R', 'E', 'F', '2', '\0'};
        if (!refCache.empty()) {
            std::ifstream f(refCache, std::ios::binary);
            char magic[8] = {};
            uint64_t fileKey = 0, n = 0;
            if (f.read(magic, sizeof magic) && std::equal(magic, magic + 8, kMagic) &&
                f.read(reinterpret_cast<char *>(&fileKey), sizeof fileKey) &&
                f.read(reinterpret_cast<char *>(&n), sizeof n) && fileKey == key && n == cameraSamples.size()) {
                ref.resize(n);
                f.read(reinterpret_cast<char *>(ref.data()), std::streamsize(n * sizeof(RGB)));
                if (!f) ref.clear();
                else std::printf("reference: read from %s (key %016llx)\n", refCache.c_str(), (unsigned long long)key);
            } else if (f.is_open()) {
                std::printf("reference: %s is for other inputs or code (key %016llx, this run %016llx): "
                            "rendering it again\n", refCache.c_str(), (unsigned long long)fileKey,
                            (unsigned long long)key);
            }
        }
        if (ref.empty()) {
            const double t0 = Now();
            ref = RenderReference(in, common, set).radiance;
            std::printf("reference: %.2f s\n", Now() - t0);
            if (!refCache.empty()) {
                std::ofstream f(refCache, std::ios::binary);
                const uint64_t n = ref.size();
                f.write(kMagic, sizeof kMagic);
                f.write(reinterpret_cast<const char *>(&key), sizeof key);
                f.write(reinterpret_cast<const char *>(&n), sizeof n);
                f.write(reinterpret_cast<const char *>(ref.data()), std::streamsize(n * sizeof(RGB)));
            }
        }
        std::printf("%-8s %-9s %8s %8s %10s %10s %8s %9s %8s %8s %11s\n", "method", "setting", "seconds", "cpu_s",
                    "rmse/mean", "max/mean", "mean", "mean_cut", "max_cut", "hit_rate", "shadow_rays");
        auto write = [&](const std::string &name, const void *data, size_t bytes) {
            if (dump.empty()) return;
            std::ofstream f(dump + name + ".bin", std::ios::binary);
            f.write(static_cast<const char *>(data), std::streamsize(bytes));
        };
        if (!dump.empty()) {
            std::vector<float> cams;
            for (const CameraSample &c : in.cameraSamples)
                for (float v : {c.p.x, c.p.y, c.p.z, c.n.x, c.n.y, c.n.z, c.wo.x, c.wo.y, c.wo.z}) cams.push_back(v);
            write("cameras", cams.data(), cams.size() * sizeof(float));
            write("reference", ref.data(), ref.size() * sizeof(RGB));
        }
        auto report = [&](const std::string &m, const std::string &setting, double s, double cpu, const Result &r) {
            write(m + "_" + setting, r.radiance.data(), r.radiance.size() * sizeof(RGB));
            const Error e = Compare(r.radiance, ref);
            const Stats::Counts &c = r.stats.counts;
            const double hit = c.cacheLookups > 0 ? double(c.cacheHits) / double(c.cacheLookups) : 0.0;
            const double meanCut = c.cameraSamples > 0 ? double(c.cutSizeTotal) / double(c.cameraSamples) : 0.0;
            std::printf("%-8s %-9s %8.2f %8.2f %10.5f %10.5f %8.4f %9.1f %8lld %8.3f %11lld\n", m.c_str(), setting.c_str(), s, cpu,
                        e.rmseOverMean, e.maxOverMean, e.meanRatio, meanCut, (long long)c.cutSizeMax, hit,
                        (long long)c.shadowRays);
            std::fflush(stdout);
            if (out)
                std::fprintf(out, "%s,%s,%.4f,%.4f,%.6f,%.6f,%.6f,%.2f,%lld,%.4f,%lld\n", m.c_str(), setting.c_str(), s, cpu,
                             e.rmseOverMean, e.maxOverMean, e.meanRatio, meanCut, (long long)c.cutSizeMax, hit,
                             (long long)c.shadowRays);
        };
        for (const std::string &m : methods) {
            if (m == "arbree") {
                for (const std::string &ts : treeSeeds)
                for (const std::string &re : relErrors) {
                    CommonOptions ac = common;  // the samples are built; the seed picks the representatives
                    if (ts != "0") ac.seed = std::stoull(ts);
                    ArbreeOptions o = settings.arbree;
                    o.relativeError = std::stof(re);
                    if (maxCut > 0) o.maxCut = maxCut;
                    if (cache >= 0) o.cacheEntries = cache;
                    const double t0 = Now(), c0 = CpuNow();
                    Result r = RenderArbree(in, ac, o, set);
                    report(m, ts == "0" ? re : re + "/s" + ts, Now() - t0, CpuNow() - c0, r);
                }
            } else if (m == "dms") {
                const double t0 = Now(), c0 = CpuNow();
                Result r = RenderDualMatrix(in, common, settings.dualMatrix, set);
                report(m, "default", Now() - t0, CpuNow() - c0, r);
            } else if (m == "jb") {
                const double t0 = Now(), c0 = CpuNow();
                Result r = RenderJensenBuhler(in, common, settings.jensenBuhler, set);
                report(m, "default", Now() - t0, CpuNow() - c0, r);
            } else {
                std::fprintf(stderr, "bench_arbree_scene: unknown method %s\n", m.c_str());
            }
        }
        return ref;
    };
    RenderSettings rs;
    rs.spp = spp;
    rs.nthreads = threads;
    DiffuseShadingFn noDiffuse = [](std::span<const ShadingPoint> p, const ShadingGroups &) {
        return std::vector<RGB>(p.size());
    };
    RenderImage(*host, vpls, rs, ms, noDiffuse);
    if (out) std::fclose(out);
    return 0;
}

// bench_closeup: the paper's "Sculpture" situation through the whole host. A bunny-sized marble
// object seen close up (most of it off screen or facing away), a few thousand VPLs, ~100k
// surface samples. Renders with every method on the same samples and VPLs and reports, against
// the exact reference: time of the multiple-scattering part (libdms) and of the whole render,
// RMSE/mean over the translucent pixels, the fraction of samples given accurate irradiance and
// the Table 2 breakdown (bench_embree gives the raw Embree ray rate on the same machine).
//
// Every run renders in its own child process (its peak RSS is reported); the reference image is
// cached (DMS_BENCH_CACHE or --cache, default $TMPDIR/dms_bench_cache) because it takes minutes
// at 400k samples. Its key hashes the scene text, the --set values, the mesh file's contents and
// the code that renders it: the contents of this executable (libdms and the host are linked in
// statically), so any change of the kernel, the samples or the lights makes a new key instead of
// a stale image.
//
// usage: bench_closeup [--bunny] [--samples N] [--threads T] [--csv out.csv] [--cache DIR]
//                      [--runs 'dms;dms:epsilon=0.003,delta=0.003;jb;jb:slices=1024']
//   --runs: ';'-separated methods, each with optional ','-separated --set name=value pairs.
//   --set: an integrator parameter for every run, the reference included (part of the cache key).
//   --reference F.exr: use F.exr and F.json (a reference of the same scene rendered earlier, e.g.
//   from the cache) instead of the cache key: for comparing code changes that leave the
//   reference's code (samples, lights, kernel) alone. The sample and VPL counts are still checked.
//   --bunny uses the Stanford bunny of the public data set (CMake cache variable
//   DMS_SHARED_DATA_DIR, meshes/stanford_bunny.ply; skipped if absent) instead of the project's
//   own sphere.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <dms_pbrt/image.h>
#include <dms_pbrt/render_job.h>

namespace fs = std::filesystem;

namespace {

std::string SceneText(bool bunny, const std::string &bunnyPath, long samples) {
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
             "  Shape \"plymesh\" \"string filename\" [ \""
          << bunnyPath << "\" ]\nAttributeEnd\n";
    else
        s << "AttributeBegin\n  Translate 0 0.75 0\n  Shape \"sphere\" \"float radius\" [ 0.75 ]\n"
             "AttributeEnd\n";
    return s.str();
}

struct MethodRun {
    std::string label;   ///< method[:name=value,...] as given on the command line
    std::string method;
    std::vector<std::pair<std::string, std::string>> sets;
    nlohmann::json stats;
    dms::pbrt::Image image;
    double wall = 0;
    long peakRssKb = 0;  ///< peak resident set of the process that rendered it
    bool cached = false;
};

/// "jb:slices=1024,maxerror=0.02" -> method "jb" and its --set pairs.
MethodRun ParseRun(const std::string &label) {
    MethodRun r;
    r.label = label;
    size_t colon = label.find(':');
    r.method = label.substr(0, colon);
    if (colon != std::string::npos) {
        std::stringstream ss(label.substr(colon + 1));
        for (std::string kv; std::getline(ss, kv, ',');) {
            size_t eq = kv.find('=');
            if (eq == std::string::npos) throw std::invalid_argument("bad setting '" + kv + "'");
            r.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
        }
    }
    return r;
}

/// FNV-1a, stable across runs and compilers (the reference cache key).
uint64_t Fnv1a(const std::string &s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

/// FNV-1a of a file's contents (the executable: the code version of the cache key; the mesh
/// the scene reads); 0 if unreadable.
uint64_t FileFingerprint(const std::string &path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return 0;
    uint64_t h = 1469598103934665603ull;
    std::vector<char> buf(1 << 16);
    while (f.read(buf.data(), std::streamsize(buf.size())) || f.gcount() > 0) {
        for (std::streamsize i = 0; i < f.gcount(); ++i)
            h = (h ^ (unsigned char)buf[size_t(i)]) * 1099511628211ull;
        if (!f) break;
    }
    return h;
}

/// Renders one run in a child process (its own peak RSS, a fresh TBB) and waits for it.
/// The parent never starts TBB or OpenEXR threads before the last fork.
bool RenderInChild(const fs::path &scene, MethodRun &r, const fs::path &exr, const fs::path &json,
                   int threads) {
    auto t0 = std::chrono::steady_clock::now();
    pid_t pid = ::fork();
    if (pid < 0) return false;
    if (pid == 0) {
        try {
            dms::pbrt::RenderJob job;
            job.sceneFile = scene.string();
            job.method = r.method;
            job.sets = r.sets;
            job.nthreads = threads;
            job.outFile = exr.string();
            job.statsJson = json.string();
            job.progress = false;
            dms::pbrt::RunRenderJob(job);
        } catch (const std::exception &e) {
            std::fprintf(stderr, "bench_closeup: %s: %s\n", r.label.c_str(), e.what());
            std::_Exit(2);
        }
        std::_Exit(0);
    }
    int status = 0;
    struct rusage ru {};
    if (::wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return false;
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.peakRssKb = ru.ru_maxrss;
    return true;
}

double Get(const nlohmann::json &j, const char *k) { return j.contains(k) ? j[k].get<double>() : 0.0; }

double MsSeconds(const nlohmann::json &s) {
    const auto &t = s["seconds"];
    return Get(t, "surface_samples") + Get(t, "ls_setup") + Get(t, "ls_sampling") +
           Get(t, "sc_sampling") + Get(t, "irradiance") + Get(t, "rendering");
}

}  // namespace

int main(int argc, char **argv) {
    bool bunny = false;
    long samples = 100000;
    int threads = 0;
    std::string csv = "bench_closeup.csv";
    std::string cacheDir, refGiven;
    if (const char *c = std::getenv("DMS_BENCH_CACHE")) cacheDir = c;
    if (cacheDir.empty()) cacheDir = (fs::temp_directory_path() / "dms_bench_cache").string();
    std::vector<std::string> labels = {"dms", "jb"};
    std::vector<std::pair<std::string, std::string>> common;  // --set for every run
    std::string commonKey;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--bunny")) bunny = true;
        else if (!std::strcmp(argv[i], "--samples") && i + 1 < argc) samples = std::atol(argv[++i]);
        else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
        else if (!std::strcmp(argv[i], "--cache") && i + 1 < argc) cacheDir = argv[++i];
        else if (!std::strcmp(argv[i], "--reference") && i + 1 < argc) refGiven = argv[++i];
        else if (!std::strcmp(argv[i], "--set") && i + 1 < argc) {
            std::string kv = argv[++i];
            size_t eq = kv.find('=');
            if (eq == std::string::npos) {
                std::fprintf(stderr, "bench_closeup: --set needs name=value\n");
                return 1;
            }
            common.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
            commonKey += "|" + kv;
        }
        else if ((!std::strcmp(argv[i], "--methods") || !std::strcmp(argv[i], "--runs")) && i + 1 < argc) {
            labels.clear();
            std::stringstream ss(argv[++i]);
            for (std::string m; std::getline(ss, m, ';');)
                if (!m.empty() && m != "reference") labels.push_back(m);
        } else {
            std::fprintf(stderr,
                         "usage: bench_closeup [--bunny] [--samples N] [--threads T] [--csv F]\n"
                         "       [--cache DIR] [--reference F.exr] [--set name=value]... [--runs 'dms;dms:epsilon=0.003;jb']\n");
            return 1;
        }
    }
#ifdef DMS_SHARED_DATA_DIR
    const std::string bunnyPath = DMS_SHARED_DATA_DIR "/meshes/stanford_bunny.ply";
#else
    const std::string bunnyPath;
#endif
    if (bunny && (bunnyPath.empty() || !fs::exists(bunnyPath))) {
        std::printf("bench_closeup: the bunny mesh (DMS_SHARED_DATA_DIR/meshes/stanford_bunny.ply) "
                    "was not found; skipped\n");
        return 0;
    }
    fs::path dir = fs::temp_directory_path() / ("bench_closeup_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    fs::path scene = dir / "closeup.pbrt";
    const std::string text = SceneText(bunny, bunnyPath, samples);
    std::ofstream(scene) << text;

    // The reference depends on the scene text, the --set values for every run (the seed is 0)
    // the mesh and the code: cache it under a key of them all. A rebuilt executable gets a new key even
    // when only the benchmark changed (a needless re-render, never a stale image).
    const uint64_t code = FileFingerprint("/proc/self/exe");
    const uint64_t mesh = bunny ? FileFingerprint(bunnyPath) : 0;
    if (code == 0) {
        std::fprintf(stderr, "bench_closeup: cannot read /proc/self/exe; the reference is not "
                             "cached\n");
        cacheDir = (dir / "nocache").string();
    }
    char key[32];
    std::snprintf(key, sizeof key, "%016llx",
                  (unsigned long long)Fnv1a(text + "|reference|v2|" + std::to_string(code) +
                                            "|" + std::to_string(mesh) + commonKey));
    fs::create_directories(cacheDir);
    MethodRun ref = ParseRun("reference");
    ref.sets = common;
    fs::path refExr = fs::path(cacheDir) / (std::string("closeup_") + key + ".exr");
    fs::path refJson = fs::path(cacheDir) / (std::string("closeup_") + key + ".json");
    if (!refGiven.empty()) {
        refExr = refGiven;
        refJson = fs::path(refGiven).replace_extension(".json");
        if (!fs::exists(refExr) || !fs::exists(refJson)) {
            std::fprintf(stderr, "bench_closeup: %s or %s not found\n", refExr.c_str(), refJson.c_str());
            return 1;
        }
        ref.cached = true;
        std::fprintf(stderr, "bench_closeup: reference given: %s\n", refExr.c_str());
    } else if (fs::exists(refExr) && fs::exists(refJson)) {
        ref.cached = true;
        std::fprintf(stderr, "bench_closeup: reference from the cache %s\n", refExr.c_str());
    } else {
        std::fprintf(stderr, "bench_closeup: rendering the reference (cached as %s)\n", refExr.c_str());
        fs::path tmpExr = dir / "reference.exr", tmpJson = dir / "reference.json";
        if (!RenderInChild(scene, ref, tmpExr, tmpJson, threads)) {
            std::fprintf(stderr, "bench_closeup: the reference failed\n");
            return 1;
        }
        fs::copy_file(tmpExr, refExr, fs::copy_options::overwrite_existing);
        fs::copy_file(tmpJson, refJson, fs::copy_options::overwrite_existing);
    }

    std::vector<MethodRun> runs;
    runs.push_back(ref);
    for (size_t k = 0; k < labels.size(); ++k) {
        MethodRun r = ParseRun(labels[k]);
        r.sets.insert(r.sets.begin(), common.begin(), common.end());
        fs::path exr = dir / ("run" + std::to_string(k) + ".exr");
        fs::path json = dir / ("run" + std::to_string(k) + ".json");
        if (!RenderInChild(scene, r, exr, json, threads)) {
            std::fprintf(stderr, "bench_closeup: %s failed\n", r.label.c_str());
            return 1;
        }
        std::fprintf(stderr, "bench_closeup: %s done in %.1f s\n", r.label.c_str(), r.wall);
        runs.push_back(std::move(r));
    }
    // Images and stats are read only after the last child (no threads before fork).
    for (size_t k = 0; k < runs.size(); ++k) {
        fs::path exr = k == 0 ? refExr : dir / ("run" + std::to_string(k - 1) + ".exr");
        fs::path json = k == 0 ? refJson : dir / ("run" + std::to_string(k - 1) + ".json");
        std::ifstream f(json);
        runs[k].stats = nlohmann::json::parse(f);
        runs[k].image = dms::pbrt::ReadImage(exr.string());
    }

    const MethodRun &refRun = runs[0];
    for (const MethodRun &r : runs)
        for (const char *k : {"vpls", "surface_samples"})
            if (Get(r.stats["counts"], k) != Get(refRun.stats["counts"], k))
                std::printf("bench_closeup: WARNING: %s has %s %.0f, the reference %.0f (stale "
                            "cache?)\n", r.label.c_str(), k, Get(r.stats["counts"], k),
                            Get(refRun.stats["counts"], k));
    std::FILE *out = std::fopen(csv.c_str(), "w");
    std::fprintf(out, "run,ms_seconds,total_seconds,ms_time_ratio,rmse_over_mean,surface_samples,"
                      "irradiance_full,fraction_full,surface_samples_s,ls_setup_s,ls_sampling_s,"
                      "sc_sampling_s,irradiance_s,rendering_s,rays_setup,rays_sparse,"
                      "rays_irradiance,shadow_rays,peak_rss_mb\n");
    std::printf("uptime:");
    std::fflush(stdout);
    if (std::system("uptime") != 0) std::printf("\n");
    std::printf("%-34s %7s %7s %9s %7s %7s %6s %6s %6s %6s %6s %6s %7s %7s %7s %6s\n", "run",
                "ms[s]", "total", "rmse/mean", "samples", "full", "hier", "setup", "sparse", "sc",
                "irr", "pass2", "Mr_set", "Mr_spar", "Mr_irr", "rssMB");
    std::vector<double> relOf;  // RMSE/mean of each run, for the summary
    for (const MethodRun &r : runs) {
        double se = 0, sum = 0;
        for (size_t i = 0; i < refRun.image.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                double d = r.image.pixels[i][c] - refRun.image.pixels[i][c];
                se += d * d;
                sum += refRun.image.pixels[i][c];
            }
        double n = 3.0 * refRun.image.pixels.size();
        double rel = std::sqrt(se / n) / (sum / n);
        relOf.push_back(rel);
        const auto &c = r.stats["counts"];
        const auto &t = r.stats["seconds"];
        const nlohmann::json rays = c.contains("shadow_rays_per_stage") ? c["shadow_rays_per_stage"]
                                                                         : nlohmann::json::object();
        double ms = MsSeconds(r.stats), msRef = MsSeconds(refRun.stats);
        double nS = std::max(1.0, Get(c, "surface_samples"));
        std::string label = r.label + (r.cached ? " (cached)" : "");
        std::printf("%-34s %7.2f %7.2f %9.5f %7.0f %7.0f %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f %7.2f "
                    "%7.2f %7.2f %6.0f\n",
                    label.c_str(), ms, Get(t, "total"), rel, Get(c, "surface_samples"),
                    Get(c, "irradiance_full"), Get(t, "surface_samples"), Get(t, "ls_setup"),
                    Get(t, "ls_sampling"), Get(t, "sc_sampling"), Get(t, "irradiance"),
                    Get(t, "rendering"), Get(rays, "ls_setup") / 1e6, Get(rays, "ls_sampling") / 1e6,
                    Get(rays, "irradiance") / 1e6, r.peakRssKb / 1024.0);
        std::fprintf(out, "%s,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g\n",
                     r.label.c_str(), ms, Get(t, "total"), ms / msRef, rel,
                     Get(c, "surface_samples"), Get(c, "irradiance_full"),
                     Get(c, "irradiance_full") / nS, Get(t, "surface_samples"), Get(t, "ls_setup"),
                     Get(t, "ls_sampling"), Get(t, "sc_sampling"), Get(t, "irradiance"),
                     Get(t, "rendering"), Get(rays, "ls_setup"), Get(rays, "ls_sampling"),
                     Get(rays, "irradiance"), Get(c, "shadow_rays"), r.peakRssKb / 1024.0);
    }
    std::fclose(out);
    // Issue 11's ratios: every run against the first plain "jb" run (time of the
    // multiple-scattering part, RMSE/mean), and the share of the pass-1 setup in its time.
    size_t jb = 0;
    for (size_t k = 1; k < runs.size() && !jb; ++k)
        if (runs[k].label == "jb") jb = k;
    if (jb) {
        std::printf("%-34s %12s %12s %12s\n", "run vs jb", "time ratio", "error ratio",
                    "setup share");
        for (size_t k = 1; k < runs.size(); ++k) {
            double ms = MsSeconds(runs[k].stats);
            std::printf("%-34s %12.3f %12.3f %12.3f\n", runs[k].label.c_str(),
                        ms / MsSeconds(runs[jb].stats), relOf[k] / relOf[jb],
                        Get(runs[k].stats["seconds"], "ls_setup") / ms);
        }
    }
    std::printf("bench_closeup: wrote %s (images and stats in %s)\n", csv.c_str(), dir.c_str());
    return 0;
}

#include <dms_pbrt/render_job.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include <dms/multiple_scattering.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/integrator.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/progress.h>

namespace fs = std::filesystem;

namespace dms::pbrt {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string ExecutableDirectory() {
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? std::string() : exe.parent_path().string();
}

void ApplySets(const RenderJob &job, ParameterDictionary *integrator) {
    const auto &known = SubsurfaceIntegrator::ParameterNames();
    for (const auto &[name, value] : job.sets) {
        if (std::find(known.begin(), known.end(), name) == known.end()) {
            std::string list;
            for (const auto &k : known) list += (list.empty() ? "" : ", ") + k;
            throw std::invalid_argument("dms_render: error: --set: unknown integrator parameter \"" +
                                        name + "\" (known: " + list + ")");
        }
        try {
            integrator->Override(name, value, SubsurfaceIntegrator::ParameterType(name));
        } catch (const std::invalid_argument &e) {
            throw std::invalid_argument("dms_render: error: --set " + name + "=" + value + ": " +
                                        e.what());
        }
    }
}

struct OutputPaths {
    std::string exr, png;
};

OutputPaths ResolveOutputs(const RenderJob &job, const std::string &filmFilename) {
    fs::path out = job.outFile.empty() ? fs::path(filmFilename) : fs::path(job.outFile);
    std::string ext = out.extension().string();
    OutputPaths paths;
    if (ext == ".png") {
        paths.png = out.string();
        paths.exr = fs::path(out).replace_extension(".exr").string();
    } else if (ext == ".exr") {
        paths.exr = out.string();
        if (job.png) paths.png = fs::path(out).replace_extension(".png").string();
    } else {
        throw std::invalid_argument("dms_render: error: output file \"" + out.string() +
                                    "\" must end in .exr or .png");
    }
    for (const std::string &p : {paths.exr, paths.png}) {
        if (p.empty()) continue;
        fs::path dir = fs::path(p).parent_path();
        if (!dir.empty() && !fs::is_directory(dir))
            throw std::invalid_argument("dms_render: error: output directory \"" + dir.string() +
                                        "\" does not exist");
    }
    return paths;
}

void WriteTextAtomic(const std::string &path, const std::string &text) {
    fs::path tmp = fs::path(path).string() + ".tmp" + std::to_string(getpid());
    {
        std::ofstream f(tmp);
        f << text;
        f.close();
        if (!f) {
            std::error_code ec;
            fs::remove(tmp, ec);
            throw std::runtime_error(path + ": error: cannot write file");
        }
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw std::runtime_error(path + ": error: cannot write file");
    }
}

struct StageSeconds {
    double parse = 0, bvh = 0, total = 0;
};

nlohmann::json StatsJson(const IntegratorSettings &s, const HostScene &scene, int threads,
                         const StageSeconds &t, const IntegratorStats &st) {
    const Stats &d = st.libdms;
    nlohmann::json j;
    j["method"] = MethodName(s.method);
    j["resolution"] = {scene.GetFilm().Width(), scene.GetFilm().Height()};
    j["threads"] = threads;
    j["seconds"] = {{"total", t.total},
                    {"parse", t.parse},
                    {"bvh", t.bvh},
                    {"vpl", st.vplSeconds},
                    {"surface_samples", d.seconds.surfaceSamples},
                    {"ls_sampling", d.seconds.lsSampling},
                    {"sc_sampling", d.seconds.scSampling},
                    {"irradiance", d.seconds.irradiance},
                    {"rendering", d.seconds.rendering},
                    {"image_tracing", st.render.seconds.tracing},
                    {"image_diffuse", st.render.seconds.diffuse},
                    {"image_multiple_scattering", st.render.seconds.multipleScattering},
                    {"image_total", st.render.seconds.total}};
    j["counts"] = {{"vpls", st.vpls},
                   {"translucent_vpls", st.vplCounts.translucent},
                   {"surface_samples", d.counts.surfaceSamples},
                   {"irradiance_full", d.counts.irradianceFull},
                   {"camera_samples", d.counts.cameraSamples},
                   {"shadow_rays", st.shadowRays},
                   {"gather_nodes", d.counts.gatherNodes},
                   {"nonfinite", d.counts.nonfinite + st.render.counts.nonfinite},
                   {"culled_objects", d.counts.culledObjects},
                   {"cache_lookups", d.counts.cacheLookups},
                   {"cache_hits", d.counts.cacheHits},
                   {"pixels", st.render.counts.pixels},
                   {"eye_rays", st.render.counts.eyeRays}};
    j["vpl_clamp_distance"] = st.clampDistance;
    return j;
}

std::string Summary(const StageSeconds &t, const IntegratorStats &st) {
    const Stats &d = st.libdms;
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "  parse %.2fs  bvh %.2fs  vpls %.2fs (%lld)\n"
                  "  surface samples %.2fs (%lld)  ls sampling %.2fs  sc sampling %.2fs\n"
                  "  irradiance %.2fs (%lld accurate)  pass 2 %.2fs  image %.2fs\n"
                  "  total %.2fs, %lld shadow rays",
                  t.parse, t.bvh, st.vplSeconds, (long long)st.vpls, d.seconds.surfaceSamples,
                  (long long)d.counts.surfaceSamples, d.seconds.lsSampling, d.seconds.scSampling,
                  d.seconds.irradiance, (long long)d.counts.irradianceFull, d.seconds.rendering,
                  st.render.seconds.total, t.total, (long long)st.shadowRays);
    return buf;
}

}  // namespace

std::string DefaultScenePath() {
    std::string exeDir = ExecutableDirectory();
    if (!exeDir.empty()) {
        fs::path installed = fs::path(exeDir) / ".." / "share" / "dms" / "scenes" / "default.pbrt";
        if (fs::exists(installed)) return fs::weakly_canonical(installed).string();
    }
    return DMS_SOURCE_DATA_DIR "/scenes/default.pbrt";
}

RenderJobResult RunRenderJob(const RenderJob &job, const std::function<void(const std::string &)> &warn) {
    auto t0 = Clock::now();
    RenderJobResult result;
    auto warning = [&](const std::string &w) {
        result.warnings.push_back(w);
        if (warn) warn(w);
    };
    StageSeconds t;

    ParseOptions popts;
    popts.permissive = job.permissive;
    popts.warning = warning;
    std::string scenePath = job.sceneFile.empty() ? DefaultScenePath() : job.sceneFile;
    SceneDescription desc = ParseSceneFile(scenePath, popts);
    ApplySets(job, &desc.integrator.parameters);
    std::vector<std::string> integratorWarnings;
    auto integrator = SubsurfaceIntegrator::Create(desc.integrator, job.method, job.permissive,
                                                   &integratorWarnings);
    for (const auto &w : integratorWarnings) warning(w);
    t.parse = SecondsSince(t0);

    auto tb = Clock::now();
    HostSceneOptions hopts;
    hopts.permissive = job.permissive;
    hopts.cropWindow = job.cropWindow;
    std::unique_ptr<HostScene> scene = HostScene::Build(desc, hopts);
    for (const auto &w : scene->Warnings()) warning(w);
    OutputPaths outputs = ResolveOutputs(job, scene->GetFilm().options.filename);
    t.bvh = SecondsSince(tb);

    ProgressReporter progress(job.progress && ProgressReporter::StderrIsTerminal());
    RenderSettings rs;
    rs.spp = job.spp;
    rs.seed = job.seed;
    rs.nthreads = job.nthreads;
    rs.progress = progress.Callback();
    IntegratorStats st = integrator->Render(*scene, rs);
    progress.Finish();

    result.nonfinite = st.libdms.counts.nonfinite + st.render.counts.nonfinite;
    if (result.nonfinite > 0)
        warning("dms_render: warning: " + std::to_string(result.nonfinite) +
                " non-finite values were replaced by 0");
    WriteImage(st.render.image, outputs.exr);
    result.written.push_back(outputs.exr);
    if (!outputs.png.empty()) {
        WriteImage(st.render.image, outputs.png);
        result.written.push_back(outputs.png);
    }
    t.total = SecondsSince(t0);
    result.totalSeconds = t.total;
    if (!job.statsJson.empty()) {
        int threads = job.nthreads > 0 ? job.nthreads : int(std::thread::hardware_concurrency());
        WriteTextAtomic(job.statsJson,
                        StatsJson(integrator->Settings(), *scene, threads, t, st).dump(2) + "\n");
        result.written.push_back(job.statsJson);
    }
    result.summary = Summary(t, st);
    return result;
}

}  // namespace dms::pbrt

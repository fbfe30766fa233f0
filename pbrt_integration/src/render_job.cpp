#include <dms_pbrt/render_job.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include <dms/multiple_scattering.h>
#include <dms/util/timer.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/integrator.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/progress.h>

namespace fs = std::filesystem;

namespace dms::pbrt {
namespace {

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
    std::string image, png;  ///< the linear image (.exr or .pfm) and/or the PNG
};

OutputPaths ResolveOutputs(const RenderJob &job, const std::string &filmFilename) {
    fs::path out = job.outFile.empty() ? fs::path(filmFilename) : fs::path(job.outFile);
    std::string ext = out.extension().string();
    OutputPaths paths;
    if (ext == ".png") {
        paths.png = out.string();
    } else if (ext == ".exr" || ext == ".pfm") {
        paths.image = out.string();
        if (job.png) paths.png = fs::path(out).replace_extension(".png").string();
    } else {
        throw std::invalid_argument("dms_render: error: output file \"" + out.string() +
                                    "\" must end in .exr, .pfm or .png");
    }
    for (const std::string &p : {paths.image, paths.png}) {
        if (p.empty()) continue;
        fs::path dir = fs::path(p).parent_path();
        if (!dir.empty() && !fs::is_directory(dir))
            throw std::invalid_argument("dms_render: error: output directory \"" + dir.string() +
                                        "\" does not exist");
    }
    return paths;
}

/// The --mse-reference-image: readable, finite and of the rendered image's size.
Image ReadMseReference(const std::string &path, const Film &film) {
    Image ref = ReadImage(path);
    if (ref.width != film.Width() || ref.height != film.Height())
        throw std::invalid_argument("dms_render: error: --mse-reference-image \"" + path + "\" is " +
                                    std::to_string(ref.width) + " x " + std::to_string(ref.height) +
                                    ", the rendered image " + std::to_string(film.Width()) + " x " +
                                    std::to_string(film.Height()));
    if (CountNonFinite(ref) > 0)
        throw std::invalid_argument("dms_render: error: --mse-reference-image \"" + path +
                                    "\" has non-finite pixels");
    return ref;
}

/// Mean over pixels and the three channels of the squared difference (pbrt-v4's MSE).
double MeanSquaredError(const Image &img, const Image &ref) {
    double sum = 0;
    for (size_t i = 0; i < img.pixels.size(); ++i) {
        const RGB d = img.pixels[i] - ref.pixels[i];
        sum += double(d.r) * d.r + double(d.g) * d.g + double(d.b) * d.b;
    }
    return img.pixels.empty() ? 0 : sum / (3.0 * double(img.pixels.size()));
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
                    {"caustics", st.causticSeconds},
                    {"surface_samples", d.seconds.surfaceSamples},
                    {"ls_setup", d.seconds.lsSetup},
                    {"ls_sampling", d.seconds.lsSampling},
                    {"sc_sampling", d.seconds.scSampling},
                    {"irradiance", d.seconds.irradiance},
                    {"rendering", d.seconds.rendering},
                    {"single_scattering", d.seconds.singleScattering},
                    {"image_tracing", st.render.seconds.tracing},
                    {"image_diffuse", st.render.seconds.diffuse},
                    {"image_multiple_scattering", st.render.seconds.multipleScattering},
                    {"image_total", st.render.seconds.total}};
    j["counts"] = {{"vpls", st.vpls},
                   {"translucent_vpls", st.vplCounts.translucent},
                   {"translucent_hits", st.vplCounts.translucentHits},
                   {"photon_paths", st.vplCounts.photonPaths},
                   {"specular_branch_vpls", st.vplCounts.specularBranch},
                   {"caustic_photons", st.causticPhotons},
                   {"caustic_paths", st.causticPaths},
                   {"surface_samples", d.counts.surfaceSamples},
                   {"irradiance_full", d.counts.irradianceFull},
                   {"camera_samples", d.counts.cameraSamples},
                   {"shadow_rays", st.shadowRays},
                   {"shadow_rays_per_stage",
                    {{"ls_setup", d.rays.lsSetup},
                     {"ls_sampling", d.rays.lsSampling},
                     {"irradiance", d.rays.irradiance}}},
                   {"gather_nodes", d.counts.gatherNodes},
                   {"nonfinite", d.counts.nonfinite + st.render.counts.nonfinite},
                   {"culled_objects", d.counts.culledObjects},
                   {"cache_lookups", d.counts.cacheLookups},
                   {"cache_hits", d.counts.cacheHits},
                   {"single_scattering_queries", d.counts.singleScatteringQueries},
                   {"single_scattering_skipped", d.counts.singleScatteringSkipped},
                   {"cache_hit_rate", d.counts.cacheLookups > 0
                                          ? double(d.counts.cacheHits) / double(d.counts.cacheLookups)
                                          : 0.0},
                   {"cut_size_mean", d.counts.cameraSamples > 0 && d.counts.cutSizeTotal > 0
                                         ? double(d.counts.cutSizeTotal) / double(d.counts.cameraSamples)
                                         : 0.0},
                   {"cut_size_max", d.counts.cutSizeMax},
                   {"pixels", st.render.counts.pixels},
                   {"eye_rays", st.render.counts.eyeRays},
                   {"mirror_rays", st.render.counts.mirrorRays},
                   {"transmission_rays", st.render.counts.transmissionRays},
                   {"diffuse_points", st.render.counts.diffusePoints},
                   {"diffuse_shadow_rays", st.render.counts.diffuseShadowRays}};
    j["vpl_clamp_distance"] = st.clampDistance;
    return j;
}

std::string Summary(const StageSeconds &t, const IntegratorStats &st) {
    const Stats &d = st.libdms;
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "  parse %.2fs  bvh %.2fs  vpls %.2fs (%lld)\n"
                  "  surface samples %.2fs (%lld)  sc sampling %.2fs  ls setup %.2fs  ls sampling %.2fs\n"
                  "  irradiance %.2fs (%lld accurate)  pass 2 %.2fs  single scattering %.2fs\n"
                  "  image %.2fs  total %.2fs, %lld shadow rays",
                  t.parse, t.bvh, st.vplSeconds, (long long)st.vpls, d.seconds.surfaceSamples,
                  (long long)d.counts.surfaceSamples, d.seconds.scSampling, d.seconds.lsSetup,
                  d.seconds.lsSampling,
                  d.seconds.irradiance, (long long)d.counts.irradianceFull, d.seconds.rendering,
                  d.seconds.singleScattering, st.render.seconds.total, t.total,
                  (long long)st.shadowRays);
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
    const Timer total;
    Timer stage;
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
    t.parse = stage.Lap();

    HostSceneOptions hopts;
    hopts.permissive = job.permissive;
    hopts.cropWindow = job.cropWindow;
    hopts.pixelBounds = job.pixelBounds;
    std::unique_ptr<HostScene> scene = HostScene::Build(desc, hopts);
    for (const auto &w : scene->Warnings()) warning(w);
    OutputPaths outputs = ResolveOutputs(job, scene->GetFilm().options.filename);
    // The MSE reference is read and checked before rendering: a wrong file fails fast.
    std::optional<Image> mseReference;
    if (!job.mseReference.empty())
        mseReference = ReadMseReference(job.mseReference, scene->GetFilm());
    t.bvh = stage.Seconds();

    ProgressReporter progress(job.progress && ProgressReporter::StderrIsTerminal());
    RenderSettings rs;
    rs.spp = job.spp;
    rs.seed = job.seed;
    rs.nthreads = job.nthreads;
    rs.progress = progress.Callback();
    IntegratorStats st = integrator->Render(*scene, rs);
    progress.Finish();

    // pbrt-v4's sensor imaging ratio (Film "iso", exposure time): scales the whole image.
    const float ratio = scene->GetFilm().options.ImagingRatio();
    if (ratio != 1)
        for (RGB &px : st.render.image.pixels) px = px * ratio;
    result.nonfinite = st.libdms.counts.nonfinite + st.render.counts.nonfinite;
    if (result.nonfinite > 0)
        warning("dms_render: warning: " + std::to_string(result.nonfinite) +
                " non-finite values were replaced by 0");
    if (!outputs.image.empty()) {
        WriteImage(st.render.image, outputs.image);
        result.written.push_back(outputs.image);
    }
    if (!outputs.png.empty()) {
        WriteImage(st.render.image, outputs.png);
        result.written.push_back(outputs.png);
    }
    if (mseReference) result.mse = MeanSquaredError(st.render.image, *mseReference);
    t.total = total.Seconds();
    result.totalSeconds = t.total;
    int threads = job.nthreads > 0 ? job.nthreads : int(std::thread::hardware_concurrency());
    nlohmann::json stats = StatsJson(integrator->Settings(), *scene, threads, t, st);
    if (result.mse) {
        stats["mse"] = *result.mse;
        stats["mse_reference"] = job.mseReference;
    }
    result.statsJson = stats.dump(2) + "\n";
    if (!job.statsJson.empty()) {
        WriteTextAtomic(job.statsJson, result.statsJson);
        result.written.push_back(job.statsJson);
    }
    result.summary = Summary(t, st);
    return result;
}

}  // namespace dms::pbrt

#include <dms_pbrt/integrator.h>

#include <algorithm>
#include <map>
#include <set>

#include <dms/dms.h>
#include <dms/util/timer.h>

namespace dms::pbrt {
namespace {

[[noreturn]] void Fail(const ParameterDictionary &p, const std::string &name, const std::string &msg) {
    throw SceneError(p.Loc(name), msg);
}

void ReadCommon(const ParameterDictionary &p, IntegratorSettings *s) {
    CommonOptions &c = s->common;
    c.sampleRadius = p.GetNonNegativeFloat("sampleradius", c.sampleRadius);
    c.surfaceSamplesPerObject = p.GetNonNegativeInt("surfacesamples", int(c.surfaceSamplesPerObject));
    c.radiusPerMfp = p.GetPositiveFloat("radiuspermfp", c.radiusPerMfp);
    std::string norm = p.GetOneString("exitnormalization", "jensen");
    if (norm == "jensen") c.exitNormalization = ExitNormalization::Jensen;
    else if (norm == "normalized") c.exitNormalization = ExitNormalization::Normalized;
    else Fail(p, "exitnormalization", "\"exitnormalization\" must be \"jensen\" or \"normalized\", not \"" + norm + "\"");
    std::string kernel = p.GetOneString("kernel", "oriented");
    if (kernel == "oriented") c.kernelGeometry = KernelGeometry::Oriented;
    else if (kernel == "planar") c.kernelGeometry = KernelGeometry::Planar;
    else Fail(p, "kernel", "\"kernel\" must be \"oriented\" or \"planar\", not \"" + kernel + "\"");
    c.footprintKernel = p.GetOneBool("footprintkernel", c.footprintKernel);
    std::string areas = p.GetOneString("sampleareas", "voronoi");
    if (areas == "voronoi") c.sampleAreas = SampleAreas::Voronoi;
    else if (areas == "uniform") c.sampleAreas = SampleAreas::Uniform;
    else if (areas == "montecarlo") c.sampleAreas = SampleAreas::MonteCarlo;
    else Fail(p, "sampleareas", "\"sampleareas\" must be \"voronoi\", \"uniform\" or \"montecarlo\", not \"" + areas + "\"");
    std::string shading = p.GetOneString("diffuseshading", "mrcs");
    s->mrcsInterleaved = shading == "mrcs";
    if (shading == "mrcs" || shading == "mrcspersample") s->mrcsDiffuse = true;
    else if (shading == "exact") s->mrcsDiffuse = false;
    else Fail(p, "diffuseshading", "\"diffuseshading\" must be \"mrcs\", \"mrcspersample\" or \"exact\", not \"" + shading + "\"");
    c.singleScattering = p.GetOneBool("singlescattering", c.singleScattering);
    s->transmission = p.GetOneBool("transmission", s->transmission);
    c.singleScatteringSamples = p.GetPositiveInt("singlescatteringsamples", c.singleScatteringSamples);
    s->mrcs.rows = p.GetPositiveInt("mrcsrows", s->mrcs.rows);
    s->mrcs.columns = p.GetPositiveInt("mrcsclusters", s->mrcs.columns);
}

void ReadDualMatrix(const ParameterDictionary &p, DualMatrixOptions *o) {
    o->surfaceClusters = p.GetPositiveInt("surfaceclusters", o->surfaceClusters);
    o->surfaceClusterSamples = p.GetPositiveInt("surfaceclustersamples", o->surfaceClusterSamples);
    o->cameraClusters = p.GetPositiveInt("cameraclusters", o->cameraClusters);
    o->sparseSamples = p.GetPositiveInt("sparsesamples", o->sparseSamples);
    o->knn = p.GetPositiveInt("knn", o->knn);
    o->lightClusters = p.GetPositiveInt("lightclusters", o->lightClusters);
    o->epsilon = p.GetNonNegativeFloat("epsilon", o->epsilon);
    o->delta = p.GetNonNegativeFloat("delta", o->delta);
    o->relativeThresholds = p.GetOneBool("relativethresholds", o->relativeThresholds);
    o->selective = p.GetOneBool("selective", o->selective);
    o->exactLights = p.GetOneBool("exactlights", o->exactLights);
    o->sparseDensity = p.GetPositiveFloat("sparsedensity", o->sparseDensity);
    o->cullFraction = p.GetNonNegativeFloat("cullfraction", o->cullFraction);
    o->lightSliceSamples = p.GetPositiveInt("lightslicesamples", o->lightSliceSamples);
    o->lightSliceReps = p.GetPositiveInt("lightslicereps", o->lightSliceReps);
    o->thresholdFloor = p.GetNonNegativeFloat("thresholdfloor", o->thresholdFloor);
    o->normalCones = p.GetOneBool("normalcones", o->normalCones);
    o->secondOrder = p.GetOneBool("secondorder", o->secondOrder);
}

void ReadJensenBuhler(const ParameterDictionary &p, JensenBuhlerOptions *o) {
    o->maxError = p.GetNonNegativeFloat("maxerror", o->maxError);
    o->lightClusters = p.GetPositiveInt("lightclusters", o->lightClusters);
    o->slices = p.GetNonNegativeInt("slices", o->slices);
    o->exactLights = p.GetOneBool("exactlights", o->exactLights);
    o->lightSliceSamples = p.GetPositiveInt("lightslicesamples", o->lightSliceSamples);
    o->lightSliceReps = p.GetPositiveInt("lightslicereps", o->lightSliceReps);
    o->secondOrder = p.GetOneBool("secondorder", o->secondOrder);
}

void ReadArbree(const ParameterDictionary &p, ArbreeOptions *o) {
    o->relativeError = p.GetNonNegativeFloat("relerror", o->relativeError);
    o->maxCut = p.GetPositiveInt("maxcut", o->maxCut);
    o->cacheEntries = p.GetNonNegativeInt("cachesize", int(o->cacheEntries));
}

template <typename Options>
void Validate(const Options &o, const ParameterDictionary &p, const FileLoc &loc) {
    std::string why;
    if (!o.IsValid(&why)) throw SceneError(loc, "Integrator: " + why);
    (void)p;
}

}  // namespace

const std::map<std::string, std::vector<std::string>> &PbrtV4IntegratorParameters() {
    // pbrt-v4's integrators and the parameters each one reads (src/pbrt/cpu/integrators.cpp).
    static const std::map<std::string, std::vector<std::string>> table = {
        {"path", {"maxdepth", "lightsampler", "regularize"}},
        {"volpath", {"maxdepth", "lightsampler", "regularize"}},
        {"simplepath", {"maxdepth", "samplelights", "samplebsdf"}},
        {"simplevolpath", {"maxdepth"}},
        {"lightpath", {"maxdepth"}},
        {"bdpt", {"maxdepth", "visualizestrategies", "visualizeweights", "regularize"}},
        {"mlt", {"maxdepth", "bootstrapsamples", "chains", "mutationsperpixel",
                 "largestepprobability", "sigma", "regularize"}},
        {"ambientocclusion", {"cossample", "maxdistance"}},
        {"randomwalk", {"maxdepth"}},
        {"sppm", {"maxdepth", "photonsperiteration", "radius", "seed"}},
        {"function", {"function", "filename", "skipbad", "imagefilename"}},
    };
    return table;
}

const std::vector<std::string> &SubsurfaceIntegrator::ParameterNames() {
    static const std::vector<std::string> names = {
        "envvpls", "envsampling", "areavpls", "indirectvpls", "vpldepth", "vplclamp", "translucentlight",
        "translucentsplit", "translucenthits",
        "sampleradius", "surfacesamples", "radiuspermfp", "exitnormalization", "kernel", "diffuseshading",
        "mrcsrows", "mrcsclusters", "singlescattering", "singlescatteringsamples",
        "surfaceclusters", "cameraclusters", "sparsesamples", "knn",
        "lightclusters", "epsilon", "delta", "relativethresholds", "selective", "exactlights",
        "maxerror", "slices", "relerror", "maxcut", "cachesize", "sparsedensity", "cullfraction",
        "lightslicesamples", "lightslicereps", "thresholdfloor", "footprintkernel",
        "sampleareas", "transmission", "normalcones", "surfaceclustersamples",
        "secondorder", "caustics", "causticphotons", "causticknn", "causticradius", "specularvpls"};
    return names;
}

std::string SubsurfaceIntegrator::ParameterType(const std::string &name) {
    static const std::set<std::string> floats = {"vplclamp", "sampleradius", "radiuspermfp",
                                                 "epsilon", "delta", "maxerror", "relerror",
                                                 "sparsedensity", "cullfraction", "thresholdfloor",
                                                 "causticradius"};
    static const std::set<std::string> bools = {"relativethresholds", "selective", "exactlights",
                                                "singlescattering", "translucentlight",
                                                "footprintkernel", "transmission", "normalcones",
                                                "secondorder", "caustics", "specularvpls"};
    static const std::set<std::string> strings = {"envsampling", "exitnormalization", "kernel",
                                                  "diffuseshading", "sampleareas"};
    const auto &names = ParameterNames();
    if (std::find(names.begin(), names.end(), name) == names.end()) return "";
    if (floats.count(name)) return "float";
    if (bools.count(name)) return "bool";
    if (strings.count(name)) return "string";
    return "integer";
}

std::unique_ptr<SubsurfaceIntegrator> SubsurfaceIntegrator::Create(
    const SceneEntity &entity, const std::string &methodOverride, bool permissive,
    std::vector<std::string> *warnings) {
    const ParameterDictionary &p = entity.parameters;
    IntegratorSettings s;
    std::string methodName = methodOverride.empty() ? entity.name : methodOverride;
    const auto &pbrt = PbrtV4IntegratorParameters();
    auto pbrtIt = pbrt.find(entity.name);
    std::string pbrtNote;
    if (pbrtIt != pbrt.end()) {
        // A pbrt-v4 integrator: rendered with the default method (or --method), its own
        // parameters known and not used; one note says both.
        if (methodOverride.empty()) methodName = MethodName(s.method);
        for (const std::string &n : pbrtIt->second) p.MarkUsed(n);  // type-agnostic: not read
        std::string list;
        for (const auto &prm : p.Parameters())
            if (std::find(pbrtIt->second.begin(), pbrtIt->second.end(), prm.name) != pbrtIt->second.end())
                list += (list.empty() ? "" : ", ") + std::string("\"") + prm.type + " " + prm.name + "\"";
        pbrtNote = entity.loc.ToString() + ": note: Integrator \"" + entity.name +
                   "\" is pbrt-v4's; rendering with the method \"" + methodName + "\"" +
                   (list.empty() ? std::string() : "; not used: " + list);
    }
    if (!ParseMethod(methodName, &s.method))
        throw SceneError(entity.loc, "unknown integrator \"" + methodName +
                                         "\" (supported: \"dms\", \"jb\", \"arbree\", \"reference\", or any of "
                                         "pbrt-v4's: \"volpath\", \"path\", \"bdpt\", ...)");
    if (!pbrtNote.empty() && warnings) warnings->push_back(pbrtNote);
    s.vpl = VplOptionsFromParameters(p);
    s.caustics = CausticOptionsFromParameters(p);
    ReadCommon(p, &s);
    // Every method's parameters are read, so that a scene written for one method renders with
    // another (--method); only names no method knows are reported.
    ReadDualMatrix(p, &s.dualMatrix);
    ReadJensenBuhler(p, &s.jensenBuhler);
    ReadArbree(p, &s.arbree);
    // "lightclusters", "exactlights", "lightslicesamples" and "lightslicereps" are shared by dms
    // and jb: same value for both.
    std::vector<std::string> unused = p.ReportUnused(permissive, "Integrator \"" + entity.name + "\"");
    if (warnings) warnings->insert(warnings->end(), unused.begin(), unused.end());
    Validate(s.common, p, entity.loc);
    Validate(s.dualMatrix, p, entity.loc);
    Validate(s.jensenBuhler, p, entity.loc);
    Validate(s.arbree, p, entity.loc);
    Validate(s.vpl, p, entity.loc);
    Validate(s.caustics, p, entity.loc);
    return std::make_unique<SubsurfaceIntegrator>(std::move(s));
}

Result SubsurfaceIntegrator::RunMultipleScattering(const SceneInput &in) const {
    // Every method's options were read (a scene written for one renders with another); the
    // selected one goes through libdms's front door.
    MethodOptions options;
    switch (settings_.method) {
    case Method::DualMatrix: options = settings_.dualMatrix; break;
    case Method::JensenBuhler: options = settings_.jensenBuhler; break;
    case Method::Arbree: options = settings_.arbree; break;
    case Method::Reference: options = ReferenceOptions{}; break;
    }
    return dms::Render(in, settings_.common, options);
}

IntegratorStats SubsurfaceIntegrator::Render(HostScene &scene, const RenderSettings &render) const {
    IntegratorStats stats;
    Timer timer;
    VplOptions vplOptions = settings_.vpl;
    vplOptions.seed = render.seed;
    vplOptions.exitNormalization = settings_.common.exitNormalization;
    vplOptions.kernelGeometry = settings_.common.kernelGeometry;
    vplOptions.specularBranches = settings_.vpl.specularBranches && settings_.caustics.enabled;
    VplSet vpls = GenerateVpls(scene, vplOptions);
    stats.vplSeconds = timer.Seconds();
    stats.vpls = int64_t(vpls.vpls.size());
    stats.vplCounts = vpls.counts;
    stats.clampDistance = vpls.clampDistance;
    CausticOptions causticOptions = settings_.caustics;
    causticOptions.seed = render.seed;
    const CausticMap caustics = CausticMap::Build(scene, causticOptions);
    stats.causticPhotons = int64_t(caustics.Size());
    stats.causticPaths = caustics.paths;
    stats.causticSeconds = caustics.seconds;

    CommonOptions common = settings_.common;
    common.seed = render.seed;
    common.nthreads = render.nthreads;
    common.progress = render.progress;
    common.vplClampDistance = vpls.clampDistance;

    scene.VisibilityService().ResetCount();
    MultipleScatteringFn ms = [&](std::span<const CameraSample> samples) {
        SceneInput in = scene.MakeSceneInput(vpls.vpls, samples);
        IntegratorSettings local = settings_;
        local.common = common;
        Result r = SubsurfaceIntegrator(std::move(local)).RunMultipleScattering(in);
        stats.libdms = r.stats;
        return std::move(r.radiance);
    };
    DiffuseShadingFn diffuse;
    RenderSettings rs = render;
    rs.transmission = settings_.transmission;
    rs.caustics = caustics.Empty() ? nullptr : &caustics;
    if (settings_.mrcsDiffuse) {
        diffuse = MrcsDiffuseShading(scene, vpls.vpls, vpls.clampDistance, settings_.mrcs,
                                     settings_.mrcsInterleaved);
        rs.bandRows = scene.GetFilm().Height();  // one matrix over the whole image
    }
    stats.render = RenderImage(scene, vpls, rs, ms, diffuse);
    stats.shadowRays = scene.VisibilityService().RayCount();
    return stats;
}

}  // namespace dms::pbrt

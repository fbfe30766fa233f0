// pbrt is Copyright(c) 1998-2020 Matt Pharr, Wenzel Jakob, and Greg Humphreys.
// The pbrt source code is licensed under the Apache License, Version 2.0.
// SPDX: Apache-2.0
//
// libdms's Integrator "dms" for pbrt-v4: the C++20 side of the bridge (see dms_bridge.h).
// This is the only file that includes libdms's headers; it includes none of pbrt-v4's.

#include <pbrt/cpu/dms_bridge.h>

#include <dms/dms.h>
#include <dms/diffusion/media.h>
#include <dms/diffusion/profile_io.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace pbrt {
namespace dmsbridge {
namespace {

dms::Vec3f V(const Float3 &f) { return dms::Vec3f(f.x, f.y, f.z); }
Float3 F(const dms::Vec3f &v) { return Float3{v.x, v.y, v.z}; }

class BridgeVisibility final : public dms::Visibility {
  public:
    explicit BridgeVisibility(const dmsbridge::Visibility &v) : v(v) {}
    void Occluded(std::span<const dms::ShadowRay> rays,
                  std::span<uint8_t> occluded) const override {
        std::vector<ShadowRay> r(rays.size());
        for (size_t i = 0; i < rays.size(); ++i)
            r[i] = ShadowRay{F(rays[i].o), F(rays[i].d), rays[i].tMin, rays[i].tMax};
        v.occluded(r.data(), occluded.data(), r.size());
    }
    bool SupportsExitQueries() const override { return bool(v.exit); }
    void Exit(std::span<const dms::ExitRay> rays, std::span<dms::ExitHit> hits) const override {
        std::vector<ExitRay> r(rays.size());
        std::vector<ExitHit> h(rays.size());
        for (size_t i = 0; i < rays.size(); ++i)
            r[i] = ExitRay{F(rays[i].o), F(rays[i].d), rays[i].tMin, rays[i].occlusionEnd,
                           rays[i].object};
        v.exit(r.data(), h.data(), r.size());
        for (size_t i = 0; i < rays.size(); ++i) {
            hits[i].t = h[i].t;
            hits[i].n = V(h[i].n);
            hits[i].exited = h[i].exited;
            hits[i].occluded = h[i].occluded;
        }
    }

  private:
    const dmsbridge::Visibility &v;
};

// Fitted profiles' lengths are in the file's own unit; "scale" converts them as it converts
// measured coefficients (sigma_scene = sigma * scale, so lengths divide by scale), as
// libdms's host does (pbrt_integration/src/materials.cpp).
dms::FittedProfileParams ScaleFitted(dms::FittedProfileParams p, double scale) {
    for (dms::FittedChannel &c : p.channels)
        for (double &s : c.scales)
            s = p.model == dms::FittedModel::GaussSum ? s / (scale * scale) : s / scale;
    p.meanFreePath = p.meanFreePath / float(scale);
    return p;
}

dms::DiffusionProfile MakeProfile(const Medium &m, const std::string &baseDirectory) {
    if (m.profile != "better-dipole" && m.profile != "dipole") {
        std::filesystem::path path(m.profile);
        if (path.is_relative() && !baseDirectory.empty())
            path = std::filesystem::path(baseDirectory) / path;
        return dms::DiffusionProfile::FromFitted(
            ScaleFitted(dms::LoadFittedProfile(path.string()), m.scale));
    }
    dms::ProfileModel model = m.profile == "dipole" ? dms::ProfileModel::Dipole
                                                    : dms::ProfileModel::BetterDipole;
    dms::MediumCoefficientsDouble c;
    if (!m.name.empty()) {
        std::optional<dms::MeasuredMedium> mm = dms::FindMeasuredMedium(m.name);
        if (!mm)
            throw std::runtime_error("unknown measured medium \"" + m.name + "\"");
        c = dms::ScaleCoefficientsDouble(*mm, m.scale);
        c.eta = m.eta;
        return dms::DiffusionProfile::Create(model, c);
    }
    dms::ScatteringCoefficients s;
    for (int k = 0; k < 3; ++k) {
        c.sigma_a[k] = m.sigma_a[k];
        c.sigma_s_prime[k] = double(m.sigma_s[k]) * (1.0 - m.g);
        s.sigma_a[k] = m.sigma_a[k];
        s.sigma_s[k] = m.sigma_s[k];
    }
    s.g = m.g;
    c.eta = m.eta;
    dms::DiffusionProfile d = dms::DiffusionProfile::Create(model, c);
    return s.IsValid(nullptr) ? d.WithScattering(s) : d;
}

void Options(const Parameters &p, dms::CommonOptions *c, dms::DualMatrixOptions *d,
             dms::JensenBuhlerOptions *j, dms::ArbreeOptions *a) {
    c->sampleRadius = p.sampleRadius;
    c->surfaceSamplesPerObject = p.surfaceSamples;
    c->radiusPerMfp = p.radiusPerMfp;
    if (p.exitNormalization == "jensen")
        c->exitNormalization = dms::ExitNormalization::Jensen;
    else if (p.exitNormalization == "normalized")
        c->exitNormalization = dms::ExitNormalization::Normalized;
    else
        throw std::runtime_error("\"exitnormalization\" must be \"jensen\" or \"normalized\", not \"" +
                                 p.exitNormalization + "\"");
    if (p.kernel == "oriented")
        c->kernelGeometry = dms::KernelGeometry::Oriented;
    else if (p.kernel == "planar")
        c->kernelGeometry = dms::KernelGeometry::Planar;
    else
        throw std::runtime_error("\"kernel\" must be \"oriented\" or \"planar\", not \"" +
                                 p.kernel + "\"");
    if (p.sampleAreas == "voronoi")
        c->sampleAreas = dms::SampleAreas::Voronoi;
    else if (p.sampleAreas == "uniform")
        c->sampleAreas = dms::SampleAreas::Uniform;
    else if (p.sampleAreas == "montecarlo")
        c->sampleAreas = dms::SampleAreas::MonteCarlo;
    else
        throw std::runtime_error(
            "\"sampleareas\" must be \"voronoi\", \"uniform\" or \"montecarlo\", not \"" +
            p.sampleAreas + "\"");
    c->footprintKernel = p.footprintKernel;
    c->singleScattering = p.singleScattering;
    c->singleScatteringSamples = p.singleScatteringSamples;

    d->surfaceClusters = p.surfaceClusters;
    d->surfaceClusterSamples = p.surfaceClusterSamples;
    d->cameraClusters = p.cameraClusters;
    d->sparseSamples = p.sparseSamples;
    d->knn = p.knn;
    d->lightClusters = p.lightClusters;
    d->epsilon = p.epsilon;
    d->delta = p.delta;
    d->relativeThresholds = p.relativeThresholds;
    d->selective = p.selective;
    d->exactLights = p.exactLights;
    d->sparseDensity = p.sparseDensity;
    d->cullFraction = p.cullFraction;
    d->lightSliceSamples = p.lightSliceSamples;
    d->lightSliceReps = p.lightSliceReps;
    d->thresholdFloor = p.thresholdFloor;
    d->normalCones = p.normalCones;

    j->maxError = p.maxError;
    j->lightClusters = p.jbLightClusters;
    j->slices = p.slices;
    j->exactLights = p.jbExactLights;
    j->lightSliceSamples = p.jbLightSliceSamples;
    j->lightSliceReps = p.jbLightSliceReps;

    a->relativeError = p.relError;
    a->maxCut = p.maxCut;
    a->cacheEntries = p.cacheSize;
}

}  // namespace

Parameters DefaultParameters() {
    Parameters p;
    dms::CommonOptions c;
    dms::DualMatrixOptions d;
    dms::JensenBuhlerOptions j;
    dms::ArbreeOptions a;
    p.sampleRadius = c.sampleRadius;
    p.surfaceSamples = c.surfaceSamplesPerObject;
    p.radiusPerMfp = c.radiusPerMfp;
    p.footprintKernel = c.footprintKernel;
    p.singleScattering = c.singleScattering;
    p.singleScatteringSamples = c.singleScatteringSamples;
    p.surfaceClusters = d.surfaceClusters;
    p.surfaceClusterSamples = d.surfaceClusterSamples;
    p.cameraClusters = d.cameraClusters;
    p.sparseSamples = d.sparseSamples;
    p.knn = d.knn;
    p.lightClusters = d.lightClusters;
    p.epsilon = d.epsilon;
    p.delta = d.delta;
    p.relativeThresholds = d.relativeThresholds;
    p.selective = d.selective;
    p.exactLights = d.exactLights;
    p.sparseDensity = d.sparseDensity;
    p.cullFraction = d.cullFraction;
    p.lightSliceSamples = d.lightSliceSamples;
    p.lightSliceReps = d.lightSliceReps;
    p.thresholdFloor = d.thresholdFloor;
    p.normalCones = d.normalCones;
    p.maxError = j.maxError;
    p.jbLightClusters = j.lightClusters;
    p.slices = j.slices;
    p.jbExactLights = j.exactLights;
    p.jbLightSliceSamples = j.lightSliceSamples;
    p.jbLightSliceReps = j.lightSliceReps;
    p.relError = a.relativeError;
    p.maxCut = a.maxCut;
    p.cacheSize = a.cacheEntries;
    return p;
}

std::string Validate(const Parameters &p) {
    dms::Method m;
    if (!dms::ParseMethod(p.method, &m))
        return "unknown method \"" + p.method + "\"";
    dms::CommonOptions c;
    dms::DualMatrixOptions d;
    dms::JensenBuhlerOptions j;
    dms::ArbreeOptions a;
    try {
        Options(p, &c, &d, &j, &a);
    } catch (const std::exception &e) {
        return e.what();
    }
    std::string why;
    if (!c.IsValid(&why) || !d.IsValid(&why) || !j.IsValid(&why) || !a.IsValid(&why))
        return why;
    return {};
}

Output Render(const Input &in, const Parameters &p) {
    auto t0 = std::chrono::steady_clock::now();
    dms::Method method;
    if (!dms::ParseMethod(p.method, &method))
        throw std::runtime_error("unknown method \"" + p.method + "\"");
    dms::CommonOptions common;
    dms::DualMatrixOptions d;
    dms::JensenBuhlerOptions j;
    dms::ArbreeOptions a;
    Options(p, &common, &d, &j, &a);
    common.vplClampDistance = in.vplClampDistance;
    common.seed = in.seed;
    common.nthreads = in.nThreads;

    std::vector<dms::DiffusionProfile> media;
    for (const Medium &m : in.media)
        media.push_back(MakeProfile(m, in.baseDirectory));

    std::vector<std::vector<dms::Vec3f>> positions(in.meshes.size()), normals(in.meshes.size());
    std::vector<dms::TranslucentObject> objects(in.meshes.size());
    for (size_t i = 0; i < in.meshes.size(); ++i) {
        for (const Float3 &f : in.meshes[i].p)
            positions[i].push_back(V(f));
        for (const Float3 &f : in.meshes[i].n)
            normals[i].push_back(V(f));
        objects[i].mesh = dms::TriangleMeshView{positions[i], in.meshes[i].indices, normals[i]};
        objects[i].medium = in.meshes[i].medium;
    }

    std::vector<dms::Vpl> vpls(in.vpls.size());
    for (size_t i = 0; i < in.vpls.size(); ++i) {
        const Vpl &v = in.vpls[i];
        vpls[i].type = v.type == VplType::Directional ? dms::VplType::Directional
                       : v.type == VplType::Oriented  ? dms::VplType::Oriented
                                                      : dms::VplType::Omni;
        vpls[i].p = V(v.p);
        vpls[i].n = V(v.n);
        vpls[i].intensity = dms::RGB(v.rgb[0], v.rgb[1], v.rgb[2]);
    }

    std::vector<dms::CameraSample> cs(in.cameraSamples.size());
    for (size_t i = 0; i < cs.size(); ++i) {
        const CameraSample &c = in.cameraSamples[i];
        cs[i].p = V(c.p);
        cs[i].n = V(c.n);
        cs[i].wo = V(c.wo);
        cs[i].object = c.object;
    }

    BridgeVisibility visibility(in.visibility);
    dms::SceneInput scene;
    scene.objects = objects;
    scene.media = media;
    scene.lights = vpls;
    scene.cameraSamples = cs;
    scene.visibility = &visibility;
    scene.sceneRadius = in.sceneRadius;
    scene.rayEpsilon = in.rayEpsilon;

    dms::MethodOptions options;
    switch (method) {
    case dms::Method::DualMatrix: options = d; break;
    case dms::Method::JensenBuhler: options = j; break;
    case dms::Method::Arbree: options = a; break;
    case dms::Method::Reference: options = dms::ReferenceOptions{}; break;
    }
    const dms::Result r = dms::Render(scene, common, options);  // the caller reports its errors

    Output out;
    out.rgb.resize(3 * r.radiance.size());
    for (size_t i = 0; i < r.radiance.size(); ++i)
        for (int k = 0; k < 3; ++k)
            out.rgb[3 * i + k] = r.radiance[i][k];
    out.surfaceSamples = r.stats.counts.surfaceSamples;
    out.shadowRays = r.stats.counts.shadowRays;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const dms::Stats::Seconds &s = r.stats.seconds;
    std::ostringstream os;
    os << "libdms " << dms::VersionString() << " method " << dms::MethodName(method) << ": "
       << r.stats.counts.cameraSamples << " camera samples, " << r.stats.counts.surfaceSamples
       << " surface samples, " << in.vpls.size() << " VPLs, " << r.stats.counts.shadowRays
       << " shadow rays; seconds: surface samples " << s.surfaceSamples << ", LS setup "
       << s.lsSetup << ", LS sampling " << s.lsSampling << ", SC sampling " << s.scSampling
       << ", irradiance " << s.irradiance << ", rendering " << s.rendering
       << ", single scattering " << s.singleScattering << "; total " << out.seconds;
    out.statsSummary = os.str();
    return out;
}

}  // namespace dmsbridge
}  // namespace pbrt

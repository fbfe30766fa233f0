// pbrt is Copyright(c) 1998-2020 Matt Pharr, Wenzel Jakob, and Greg Humphreys.
// The pbrt source code is licensed under the Apache License, Version 2.0.
// SPDX: Apache-2.0
//
// Integrator "dms" (and "jb", "arbree", "reference"): multiple scattering of translucent
// (SubsurfaceMaterial) surfaces by libdms, Dual-Matrix Sampling (Wu et al., IEEE TVCG
// 2015) and its baselines. Not part of pbrt-v4: libdms's scripts/build-pbrt-v4.sh adds
// this file, dms.cpp and dms_bridge.{h,cpp} to a pbrt-v4 tree and registers the
// integrator in Integrator::Create(); BasicScene::CreateAggregate() hands the translucent
// shapes to DMSRecordShapes(). See libdms's pbrt_integration/pbrt-v4/README.md.

#ifndef PBRT_CPU_DMS_H
#define PBRT_CPU_DMS_H

#include <pbrt/pbrt.h>

#include <pbrt/cpu/integrators.h>
#include <pbrt/cpu/dms_bridge.h>

#include <memory>
#include <string>
#include <vector>

namespace pbrt {

// The integrator names DMSIntegrator handles: "dms", "jb", "arbree", "reference".
bool IsDMSIntegratorName(const std::string &name);

// Called by BasicScene::CreateAggregate() for every shape entity (the only change to
// pbrt-v4's scene code): remembers the shapes whose material has subsurface scattering,
// with the parameters of that material.
void DMSRecordShapes(const pstd::vector<Shape> &shapes, Material material,
                     const ParameterDictionary *materialParameters, const FileLoc *loc);

// DMSIntegrator Definition
class DMSIntegrator : public ImageTileIntegrator {
  public:
    // DMSIntegrator Public Methods
    DMSIntegrator(const std::string &method, dmsbridge::Parameters dmsParameters,
                  int envVpls, bool envImportance, int areaVpls, int indirectVpls,
                  int vplDepth, Float vplClamp, const RGBColorSpace *colorSpace,
                  Camera camera, Sampler sampler, Primitive aggregate,
                  std::vector<Light> lights,
                  std::unique_ptr<VolPathIntegrator> volPath);

    static std::unique_ptr<DMSIntegrator> Create(
        const std::string &name, const ParameterDictionary &parameters,
        const RGBColorSpace *colorSpace, Camera camera, Sampler sampler,
        Primitive aggregate, std::vector<Light> lights, const FileLoc *loc);

    void Render();

    void EvaluatePixelSample(Point2i pPixel, int sampleIndex, Sampler sampler,
                             ScratchBuffer &scratchBuffer);

    std::string ToString() const;

  private:
    // DMSIntegrator Private Methods
    void BuildTranslucentObjects();
    void GenerateVpls(Float sceneRadius);
    int ObjectAt(Material material, Point3f p) const;
    bool TranslucentHit(const SurfaceInteraction &isect) const;
    void Occluded(const dmsbridge::ShadowRay *rays, uint8_t *occluded, size_t n) const;
    void Exit(const dmsbridge::ExitRay *rays, dmsbridge::ExitHit *hits, size_t n) const;
    RGB SpectrumToRGB(const std::function<SampledSpectrum(SampledWavelengths &)> &f) const;

    // DMSIntegrator Private Members
    std::string method;
    dmsbridge::Parameters dmsParameters;
    int envVpls, areaVpls, indirectVpls, vplDepth;
    bool envImportance;
    Float vplClamp;
    const RGBColorSpace *colorSpace;
    std::unique_ptr<VolPathIntegrator> volPath;

    struct TranslucentObject {
        Material material;
        Bounds3f bounds;
    };
    std::vector<TranslucentObject> objects;
    dmsbridge::Input input;
    // Per pixel sample (film pixel bounds x spp): its camera sample's index, or -1. As in
    // libdms's host, a pixel has one camera sample per translucent object it sees (at the
    // first of its samples that hits the object), shared by all its samples on that object.
    std::vector<int32_t> cameraSampleIndex;
    std::vector<float> msRadiance;  // 3 per camera sample
    Bounds2i pixelBounds;
    int spp = 1;
};

}  // namespace pbrt

#endif  // PBRT_CPU_DMS_H

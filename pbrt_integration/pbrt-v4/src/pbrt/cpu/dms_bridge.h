// pbrt is Copyright(c) 1998-2020 Matt Pharr, Wenzel Jakob, and Greg Humphreys.
// The pbrt source code is licensed under the Apache License, Version 2.0.
// SPDX: Apache-2.0
//
// libdms's Integrator "dms" for pbrt-v4 (not part of pbrt-v4; added by libdms's
// scripts/build-pbrt-v4.sh). This header is the C++17 side of the bridge to libdms:
// pbrt-v4 is built as C++17 and libdms's headers need C++20 (std::span), so
// dms_bridge.cpp, the only translation unit that includes <dms/dms.h>, is compiled as
// C++20 and everything pbrt-v4 sees is plain C++17 below. Lengths are pbrt-v4
// render-space units; colors are linear RGB in the scene's color space.

#ifndef PBRT_CPU_DMS_BRIDGE_H
#define PBRT_CPU_DMS_BRIDGE_H

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace pbrt {
namespace dmsbridge {

struct Float3 {
    float x = 0, y = 0, z = 0;
};

// One translucent object: a triangle mesh, counter-clockwise seen from outside.
struct Mesh {
    std::vector<Float3> p;
    std::vector<uint32_t> indices;
    std::vector<Float3> n;  // optional per-vertex shading normals (empty or p.size())
    uint32_t medium = 0;
};

// The medium of a SubsurfaceMaterial, as libdms's own host maps it
// (pbrt_integration/src/materials.cpp): either a measured medium by name, or
// coefficients (unreduced sigma_a, sigma_s and g, already multiplied by "scale").
struct Medium {
    std::string name;                    // measured medium ("Skin1", ...) or empty
    float scale = 1;                     // with name: coefficient = table value * scale
    float sigma_a[3] = {0, 0, 0};        // without name, 1/render-space unit
    float sigma_s[3] = {0, 0, 0};        // without name, unreduced
    float g = 0;                         // Henyey-Greenstein g (sigma_s' = sigma_s (1 - g))
    float eta = 1.33f;
    std::string profile = "better-dipole";  // "better-dipole", "dipole" or a fitted-profile file
};

enum class VplType { Directional, Oriented, Omni };

struct Vpl {
    VplType type = VplType::Omni;
    Float3 p;  // position, or unit direction towards the light for Directional
    Float3 n;  // emission normal (Oriented)
    float rgb[3] = {0, 0, 0};  // W/sr along n (Oriented, Omni), W/m^2 (Directional)
};

struct CameraSample {
    Float3 p, n, wo;  // n: shading normal out of the medium; wo: towards the eye
    uint32_t object = 0;
};

struct ShadowRay {
    Float3 o, d;
    float tMin = 0, tMax = std::numeric_limits<float>::infinity();
};

struct ExitRay {
    Float3 o, d;
    float tMin = 0, occlusionEnd = 0;
    uint32_t object = 0;
};

struct ExitHit {
    float t = std::numeric_limits<float>::infinity();
    Float3 n;
    uint8_t exited = 0, occluded = 0;
};

// The host's ray casting (thread-safe).
struct Visibility {
    std::function<void(const ShadowRay *rays, uint8_t *occluded, size_t n)> occluded;
    std::function<void(const ExitRay *rays, ExitHit *hits, size_t n)> exit;  // optional
};

// Every parameter of docs/integrator.md that reaches libdms (the defaults are libdms's;
// DefaultParameters() returns them).
struct Parameters {
    std::string method = "dms";
    // shared
    float sampleRadius = 0, radiusPerMfp = 0.5f;
    int64_t surfaceSamples = 0;
    std::string exitNormalization = "jensen", kernel = "oriented", sampleAreas = "voronoi";
    bool footprintKernel = true, singleScattering = true;
    int singleScatteringSamples = 16;
    // dms
    int surfaceClusters = 0, surfaceClusterSamples = 0, cameraClusters = 0, sparseSamples = 0;
    int knn = 0, lightClusters = 0, lightSliceSamples = 0, lightSliceReps = 0;
    float epsilon = 0, delta = 0, sparseDensity = 0, cullFraction = 0, thresholdFloor = 0;
    bool relativeThresholds = true, selective = true, exactLights = false, normalCones = false;
    // jb (lightclusters, exactlights, lightslicesamples and lightslicereps are shared with
    // dms in the scene format; jb's own defaults apply where the scene gives none)
    float maxError = 0;
    int slices = 0, jbLightClusters = 0, jbLightSliceSamples = 0, jbLightSliceReps = 0;
    bool jbExactLights = false;
    // arbree
    float relError = 0;
    int maxCut = 0;
    int64_t cacheSize = 0;
};

Parameters DefaultParameters();
// Empty if the parameters are valid, else why not.
std::string Validate(const Parameters &p);

struct Input {
    std::vector<Mesh> meshes;
    std::vector<Medium> media;
    std::vector<Vpl> vpls;
    std::vector<CameraSample> cameraSamples;
    Visibility visibility;
    float sceneRadius = 1, rayEpsilon = 1e-4f, vplClampDistance = 0;
    uint64_t seed = 0;
    int nThreads = 0;
    std::string baseDirectory;  // for relative fitted-profile file names
};

struct Output {
    std::vector<float> rgb;  // 3 per camera sample
    std::string statsSummary;
    int64_t surfaceSamples = 0, shadowRays = 0;
    double seconds = 0;
};

// Runs dms::Render. Throws std::runtime_error with libdms's message on failure.
Output Render(const Input &input, const Parameters &parameters);

}  // namespace dmsbridge
}  // namespace pbrt

#endif  // PBRT_CPU_DMS_BRIDGE_H

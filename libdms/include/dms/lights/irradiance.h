// dms/lights/irradiance.h: exact irradiance of surface samples from every VPL (the full row sums of the
// Light-to-Surface matrix, paper Sec. 3.1), with visibility and the Fresnel entry factor of Eq. 3:
//
//   E_j = sum_k EntryTransmittance(eta_j, cos theta_jk) * VplIrradiance(k -> j) * V(k, j)
//
// eta_j is the relative IOR of the sample's medium, cos theta_jk = Dot(n_j, w_k) with w_k the
// direction towards VPL k. Used by the reference method for every sample and by the other methods
// wherever they want exact values. The same VPL evaluation (dms/light_samples.h VplIrradiance,
// distance clamp, ray epsilon) as every other method, so differences are the methods' own.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <dms/export.h>
#include <dms/light_samples.h>
#include <dms/multiple_scattering.h>
#include <dms/sampling/surface_samples.h>
#include <dms/scene_input.h>
#include <dms/spectrum.h>

namespace dms {

struct DMS_EXPORT IrradianceOptions {
    /// Distance clamp of the VPL 1/d^2 singularity, scene units (0: off); CommonOptions::
    /// vplClampDistance.
    float vplClampDistance = 0;
    /// Shadow-ray offset at both ends, scene units (SceneInput::rayEpsilon).
    float rayEpsilon = 1e-4f;
    /// Shadow rays per Visibility::Occluded call (>= 1; the interface expects a few thousand at
    /// most).
    int raysPerBatch = 1024;
    /// Optional progress reports, stage "irradiance", counted in samples.
    ProgressCallback progress;

    bool IsValid(std::string *why) const;
};

/// Exact irradiance (W/m^2, after the Fresnel entry factor) of samples[indices[i]] for every i, or
/// of every sample if `indices` is empty; the result has one entry per computed sample, in that
/// order. etaPerObject[sample.object] is the relative IOR (n_medium / n_outside) of the sample's
/// medium. Parallel over samples in the caller's TBB arena; each E_j sums its VPLs in index order
/// in double, so the result is independent of the thread count and of the batch size. Shadow rays
/// are only traced for VPLs that light the sample's front side; a non-finite contribution (a light
/// sample with a NaN/Inf value) is dropped, as in every estimator. `shadowRays` (optional) receives
/// the number of rays traced. Throws std::invalid_argument on an out-of-range index or object, or
/// invalid options.
DMS_EXPORT std::vector<RGB> ComputeIrradianceExact(std::span<const SurfaceSample> samples,
                                                   std::span<const uint32_t> indices,
                                                   std::span<const float> etaPerObject,
                                                   std::span<const Vpl> lights,
                                                   const Visibility &visibility,
                                                   const IrradianceOptions &options,
                                                   int64_t *shadowRays = nullptr);

}  // namespace dms

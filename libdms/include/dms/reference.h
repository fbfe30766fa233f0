// dms/reference.h: the exact reference method (Method::Reference, `dms_render --method
// reference`, pbrt `Integrator "reference"`): the discretised problem of paper Eq. 3 solved with
// no approximation beyond the discretisation itself.
//
//   E_j = sum_k Ft(eta, w_k) VplIrradiance(k -> j) V(k, j)          every VPL, every sample
//   L(x_o, w_o) = ExitFactor(profile, cos theta_o, norm) * sum_j Rd(|x_o - x_j|) E_j A_j
//
// where the sum runs over *all* surface samples of the camera sample's object (diffusion never
// crosses objects). This is the yardstick every other method is measured against.
//
// The only work skipped is work whose result is exactly zero: objects without any camera sample
// get no irradiance (their samples cannot contribute to any camera sample, since diffusion never
// crosses objects; counted in Stats::counts.skippedObjects), and samples with E_j A_j == 0 are left
// out of the sums (0 * Rd == 0 since Rd is finite).
#pragma once

#include <dms/export.h>
#include <dms/multiple_scattering.h>
#include <dms/sampling/surface_samples.h>

namespace dms {

/// Generates the surface samples from `options` (GenerateSurfaceSamples) and renders the
/// reference. Result::radiance has one entry per scene.cameraSamples entry (W/(m^2 sr)); the exit
/// factor is ExitFactor(profile, Dot(n, wo)) as in every method (|cos|: a camera sample seen
/// slightly from below its shading normal, on a silhouette, gets a small factor, not 0). The sums
/// accumulate in double, in sample order.
/// Stats: seconds.surfaceSamples, seconds.irradiance, seconds.rendering; counts.surfaceSamples,
/// culledObjects, skippedObjects, irradianceFull (samples whose irradiance was computed),
/// cameraSamples, shadowRays, gatherNodes (sample terms summed), nonfinite (light samples with a
/// NaN/Inf value, whose contributions are dropped as in every method, plus NaN/Inf radiance values
/// replaced by 0). Runs in a TBB arena of options.nthreads threads; bit-identical results for any
/// thread count with the same seed. Throws std::invalid_argument on invalid options or input
/// (missing visibility, out-of-range medium/object indices, too many samples).
DMS_EXPORT Result RenderReference(const SceneInput &scene, const CommonOptions &options);

/// The same on prebuilt samples (so that every method can run on identical samples). `samples`
/// must have one ObjectSampleRange per scene object (sample-generation options in `options` are
/// then ignored; counts.surfaceSamples reports samples.size()).
DMS_EXPORT Result RenderReference(const SceneInput &scene, const CommonOptions &options,
                                  const SurfaceSampleSet &samples);

}  // namespace dms

// dms/gather_kernel.h: the kernel every method evaluates in place of R_d (issue 13).
#pragma once

#include <vector>

#include <dms/multiple_scattering.h>
#include <dms/profile.h>
#include <dms/surface_samples.h>

namespace dms {

/// The kernel every method evaluates in place of R_d for each object (one entry per
/// SceneInput::objects), on these samples: the object's medium with the footprint of its samples
/// (DiffusionProfile::WithFootprint with the radius of the object's mean sample area, rounded to
/// a 1/64-octave grid so that objects sampled alike share one table) when
/// options.footprintKernel, else the medium itself; objects without samples get their medium;
/// all with the kernel geometry options.kernelGeometry (DiffusionProfile::WithGeometry), so
/// evaluate them with Kernel(x_o - x_i, n_i, n_o) (Rd(|x_o - x_i|) is the planar kernel).
/// For hosts and tests that evaluate the sum of Eq. 3 themselves. Throws std::invalid_argument
/// on an object with an unknown medium.
std::vector<DiffusionProfile> GatherKernels(const SceneInput &scene, const SurfaceSampleSet &samples,
                                            const CommonOptions &options);

}  // namespace dms

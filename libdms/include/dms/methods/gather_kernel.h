// dms/methods/gather_kernel.h: the kernel every method evaluates in place of R_d (issue 13).
#pragma once

#include <limits>
#include <vector>

#include <dms/geometry.h>
#include <dms/lights/light_tree.h>

#include <dms/diffusion/profile.h>
#include <dms/export.h>
#include <dms/multiple_scattering.h>
#include <dms/sampling/surface_samples.h>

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
DMS_EXPORT std::vector<DiffusionProfile> GatherKernels(const SceneInput &scene,
                                                       const SurfaceSampleSet &samples,
                                                       const CommonOptions &options);

/// The KernelPairRange of every incident sample in `box` with its normal in `normals` against the
/// exit point xo with unit normal no (for DiffusionProfile::KernelUpperBound(const
/// KernelPairRange &): a cluster bound that sees how flat the cluster is and how it faces xo).
/// `thickness`, if known, bounds |(x_i - centre(box)) . normals.axis| over the cluster's samples
/// (its extent along the cone axis; +inf: only the box is used). dist is the distance from xo
/// to the box; d.n_i is bounded through the angle between xo - centre and the cone plus the
/// box's extent along the normals, d.n_o and n_i.n_o exactly over the box and the cone; every
/// bound is widened by float rounding of the inputs. A cone with halfAngle >= pi, or non-finite
/// input, gives the all-normals range (distance only).
DMS_EXPORT KernelPairRange KernelPairRangeOf(
    Vec3f xo, Vec3f no, const Bounds3f &box, const DirectionCone &normals,
    float thickness = std::numeric_limits<float>::infinity());

}  // namespace dms

// Internal: how the methods add the single-scattering stage (dms/methods/single_scattering.h).
#pragma once

#include <dms/multiple_scattering.h>

namespace dms::detail {

/// If common.singleScattering: computes the single-scattering radiance of every camera sample
/// (in the caller's task arena) and adds it to result->radiance, with its seconds and counts.
/// Otherwise does nothing (the result stays bit-identical). result->radiance must have one
/// entry per camera sample.
void AddSingleScattering(const SceneInput &scene, const CommonOptions &common, Result *result);

}  // namespace dms::detail

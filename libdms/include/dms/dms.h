// dms/dms.h: the one header a renderer includes. A host fills a SceneInput (translucent meshes,
// their media, light samples, camera samples, a batched visibility query; dms/multiple_scattering.h)
// and calls
//
//   dms::Result r = dms::Render(scene, common, dms::DualMatrixOptions{});
//
// for the multiple-scattering (plus, unless CommonOptions::singleScattering is false,
// single-scattering) radiance of every camera sample and the statistics. The method is chosen by
// the type of the options:
//
//   DualMatrixOptions    Wu et al. 2015: sparse LS sampling, selective reconstruction, Eq. 4 gather
//   JensenBuhlerOptions  Jensen & Buhler 2002 two-pass hierarchy with the MSA criterion (Eq. 5)
//   ArbreeOptions        Arbree et al. 2008 single-pass subsurface lightcuts (Eq. 6)
//   ReferenceOptions     exact: every light at every surface sample, every surface sample per
//                        camera sample (the discretised problem without further approximation)
//
// Every method runs on the same surface samples and light samples, so their results differ only
// by their approximations. The per-method headers included below document each method's options
// and statistics; the building blocks under them (samples, hierarchy, light clusters, the passes)
// are research API that may change between minor versions.
#pragma once

#include <dms/arbree.h>
#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/multiple_scattering.h>
#include <dms/reference.h>
#include <dms/version.h>

#include <string_view>
#include <variant>

namespace dms {

/// The exact reference has no options beyond CommonOptions.
struct ReferenceOptions {};

/// One method and its options.
using MethodOptions =
    std::variant<DualMatrixOptions, JensenBuhlerOptions, ArbreeOptions, ReferenceOptions>;

/// The method `options` selects.
Method MethodOf(const MethodOptions &options);

/// Default options of `method`.
MethodOptions DefaultOptions(Method method);

/// Renders with the method `options` selects: the same as calling RenderDualMatrix,
/// RenderJensenBuhler, RenderArbree or RenderReference directly (bit-identical results). Throws
/// std::invalid_argument on invalid options or input, as they do.
Result Render(const SceneInput &scene, const CommonOptions &common, const MethodOptions &options);

/// The same on prebuilt surface samples (one ObjectSampleRange per scene object), so that several
/// methods can be compared on identical samples; see dms/sampling/surface_samples.h.
Result Render(const SceneInput &scene, const CommonOptions &common, const MethodOptions &options,
              const SurfaceSampleSet &samples);

}  // namespace dms

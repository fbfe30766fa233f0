// dms/arbree.h: the second baseline of the paper's comparisons, Arbree, Walter & Bala 2008's
// single-pass "subsurface lightcuts" (paper Sec. 1, 2.3, Eq. 6), on the
// library's shared surface samples, VPLs, distance clamp, kernel and Fresnel conventions.
//
// Trees: the surface tree is the shared sample hierarchy (dms/sampling/sample_hierarchy.h) built with
// leaves of ONE sample (so a fully refined cut is exact), plus a normal cone per node; each node's
// representative sample s(S) is chosen bottom-up among its children's with probability
// proportional to the children's areas, from a hash of (seed, node). The light tree is the
// lightcuts tree of dms/lights/light_tree.h (bottom-up agglomerative clustering, one tree per light
// type). The eye tree is one camera sample per pixel (the host hands one CameraSample per pixel
// per object), so a triple is (surface node S, light node L).
//
// Light representative of a triple: l(S, L) is drawn with probability proportional to the lights'
// luminance inside L, by a descent from L that picks each child with probability proportional to
// its luminance from a hash of (seed, s(S), node). So it differs from one surface representative
// to the next (the triples sharing L but not s(S) have independent errors, instead of all
// triples of the image using L's one light), and a child that contains its parent's choice makes
// the same choice (lightcuts' reuse). It is a function of (s(S), L) only, so the form-factor
// cache stays exact.
//
// Per camera sample x_o on object k (its surface root S_k), the cut starts with (S_k, L_root) for
// every light root and is refined lightcuts-style:
//   est(S, L)   = Rd(|x_o - x_s|) * A_S * I_L * FF(s, l)
//   FF(s, l)    = Ft(eta, cos theta_s) * VplIrradiance(l -> s, unit intensity) * V(l, s)
//   bound(S, L) = K_ub(x_o, n_o, S) * F_ub(L, S) * I_L * A_S                      (paper Eq. 6)
// with s = s(S), l = l(S, L), A_S the node's area, I_L the node's intensity, F_ub =
// IrradianceFactorUpperBound (dms/lights/light_tree.h: box-to-box distance with the same clamp, cone
// bounds, no visibility), K_ub the kernel's bound over the node: for a leaf (one sample) the
// kernel itself, else DiffusionProfile::KernelUpperBound(KernelPairRangeOf(x_o, n_o, box_S,
// cone_S, thickness_S)) (dms/methods/gather_kernel.h), which sees the node's normal cone and its extent
// along the cone axis, so that for the oriented kernel it is close to R_d's bound where the
// surface is nearly planar instead of the all-normals KernelUpperBound(dist). The triple of largest max-channel bound is replaced by its two children
// along one dimension while sigma_ub = sqrt(sum over the cut of bound^2) / 2 exceeds
// relativeError * MaxComponent(current total) and the cut has fewer than maxCut triples. A
// triple's estimate and its exact value both lie in [0, bound], and the estimate is unbiased (its
// representatives are drawn in proportion to area and luminance; per channel exactly so when the
// cluster's lights share one chromaticity, with a small bias otherwise), so its error has a standard
// deviation of at most bound / 2 (Popoviciu's inequality); the triples' errors are independent
// (separate representatives), so sigma_ub bounds the standard deviation of the pixel's error and
// relativeError is a bound on its relative standard deviation. Lightcuts' per-triple rule
// (largest bound <= relativeError * total) lets the pixel's error grow with the square root of
// the number of triples near the threshold (measured 2.5-3x relativeError). The refinement order
// does not depend on relativeError, so a smaller relativeError gives the same cut or a refinement
// of it. When maxCut binds, the cut stops with the largest bounds refined, and the estimate stays
// unbiased (no shared representatives, see above).
// Split rule: a leaf dimension is never split; otherwise the dimension whose factor varies most
// over the triple, each variation measured as a log ratio: surface ln(Rd_ub(d_min) / Rd(d_max))
// (d_min, d_max the nearest and farthest distance from x_o to box_S; max channel) + the normal
// cone half-angle + 2 diag_S / dist(box_L, box_S); light 2 diag_L / dist(box_L, box_S) + the
// cone half-angle of oriented and spot lights (directional lights: the surface variation against
// the light cone's half-angle); when both are infinite (touching boxes) the larger box diagonal.
// A child that keeps its parent's representatives reuses the parent's FF (no lookup, no ray).
// Triples whose nodes are both leaves are exact; triples with a zero bound contribute exactly 0;
// neither is refined further. L(x_o) = ExitFactor(cos theta_o) * sum over the final cut of est,
// summed in double in creation order.
//
// Form-factor cache: FF (a deterministic function of the two representatives) is cached across
// camera samples in a direct-mapped table of `cacheEntries` slots keyed by (surface
// representative sample, light node); a slot holds one key and its FF, a newer key overwrites
// it. Thread safety by lock striping (4096 mutexes over the slots). Since the cached value is
// exactly what a miss would compute, the cache changes cost, never results: radiance is
// bit-identical for any thread count and any cache size; only cacheHits / shadowRays may vary
// with the thread count (which thread computes a shared entry first).
//
// Lights with a non-finite intensity, position or axis are made black before the tree is built
// and counted in counts.nonfinite. Measured accuracy and cost: docs/integrator.md.
//
// Memory: surface tree ~2 nodes per sample (64 B + 20 B each), a private reordered copy of the
// samples (32 B each), light tree ~2 nodes per VPL (~90 B each), the cache 16 B per entry.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <dms/diffusion/profile.h>
#include <dms/export.h>
#include <dms/lights/light_tree.h>
#include <dms/multiple_scattering.h>
#include <dms/sampling/sample_hierarchy.h>
#include <dms/sampling/surface_samples.h>

namespace dms {

struct DMS_EXPORT ArbreeOptions {
    /// Relative error: refinement stops when half the root-sum-square of the Eq. 6 bounds in the
    /// cut (a bound on the standard deviation of the pixel's error) is at most relativeError *
    /// (max channel of the running estimate). >= 0; 0 refines until every
    /// triple is exact or has a zero bound (or maxCut is reached). Default 2%.
    float relativeError = 0.02f;
    /// Largest number of triples in a camera sample's cut: a safety limit on the cost of one
    /// camera sample, not a quality setting (while it binds, relativeError has no effect there:
    /// the cut is the same maxCut-triple refinement for any relativeError). >= 1. With the
    /// oriented kernel it binds on curved scenes from relativeError ~0.02 down (where and how
    /// much: docs/integrator.md).
    int maxCut = 20000;
    /// Slots of the form-factor cache (the paper's runs: 1,000,000). >= 0; 0 disables caching.
    int64_t cacheEntries = 1'000'000;
    bool IsValid(std::string *why) const;
};

/// Renders with the Arbree et al. baseline: generates the surface samples (GenerateSurfaceSamples
/// with `common`) and calls the overload below.
DMS_EXPORT Result RenderArbree(const SceneInput &scene, const CommonOptions &common,
                               const ArbreeOptions &options);

/// The same on prebuilt surface samples (so that every method runs on identical samples).
/// Result::radiance[i] belongs to scene.cameraSamples[i], W/(m^2 sr) (VPL units).
/// Stats: seconds.surfaceSamples (sampling, if any, + surface tree with cones), seconds.rendering
/// (light tree + the single refinement pass); counts: surfaceSamples, culledObjects,
/// skippedObjects (objects with samples but no camera sample), cameraSamples, shadowRays,
/// gatherNodes (triples evaluated, roots included), irradianceFull (distinct surface samples that
/// served as the representative of at least one evaluated surface-light factor FF, i.e. whose
/// irradiance was - partly - computed on demand), cacheLookups / cacheHits (form-factor cache;
/// hit rate = cacheHits / cacheLookups), cutSizeTotal / cutSizeMax (final cut sizes: their sum
/// over camera samples, so the mean is cutSizeTotal / cameraSamples, and the largest), nonfinite
/// (camera samples whose sum went non-finite, plus lights made black). Runs in a TBB arena of common.nthreads threads, parallel over camera samples;
/// radiance is bit-identical for any thread count with the same seed. Throws
/// std::invalid_argument on invalid options or input (missing visibility, unknown object or
/// medium, sample set not matching the scene).
DMS_EXPORT Result RenderArbree(const SceneInput &scene, const CommonOptions &common,
                               const ArbreeOptions &options, const SurfaceSampleSet &samples);

/// Normal cone of every node of `hierarchy` over the normals of its samples (`samples` is the set
/// it was built on). Parallel, deterministic.
DMS_EXPORT std::vector<DirectionCone> SampleNormalCones(const SampleHierarchy &hierarchy,
                                                        std::span<const SurfaceSample> samples);

/// The Eq. 6 bound of one triple without the exit factor (per channel):
/// KernelUpperBound(KernelPairRangeOf(xo, no, surfaceBox, normals, thickness)) *
/// IrradianceFactorUpperBound(light, surfaceBox, normals, clamp2) * light.intensity * surfaceArea
/// (dms/methods/gather_kernel.h: the kernel bound sees the node's flatness and how it faces the exit
/// point xo with normal no; thickness bounds |(x_j - centre(surfaceBox)) . normals.axis| over the
/// node's samples, +inf if unknown). Zero if any factor is zero (also when the factor bound is
/// infinite). Bounds sum_{j in S, l in L} K(x_o - x_j, n_j, n_o) A_j Ft_j I_l G(l -> j) (every
/// pair, unoccluded) and therefore |exact - estimate| of the triple.
DMS_EXPORT RGB ArbreeTripleBound(const DiffusionProfile &profile, Vec3f xo, Vec3f no,
                                 const Bounds3f &surfaceBox, const DirectionCone &normals,
                                 float surfaceArea, const LightNode &light, float clampDistance2,
                                 float thickness = std::numeric_limits<float>::infinity());

/// Per node of `hierarchy`: the largest |(x_j - centre(box)) . cones[node].axis| over its samples
/// (the node's extent along its normal cone's axis), rounded up; the `thickness` of
/// ArbreeTripleBound. Parallel, deterministic.
DMS_EXPORT std::vector<float> SampleNodeThickness(const SampleHierarchy &hierarchy,
                                                  std::span<const SurfaceSample> samples,
                                                  std::span<const DirectionCone> cones);

}  // namespace dms

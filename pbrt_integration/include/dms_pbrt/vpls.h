// dms_pbrt/vpls.h: the light samples (VPLs) shared by every method (paper Sec. 3;
// instant radiosity, Keller 1997). The same scene, options and seed give the same VPLs, bit for bit, for any
// number of threads.
//
// Direct VPLs:
//  - environment ("envvpls" per infinite light): directional VPLs, intensity (irradiance at
//    normal incidence) Le(w_k) * 4 pi / N for stratified uniform directions (the paper's choice:
//    a Cranley-Patterson-rotated Hammersley set on the sphere), or Le / (pdf N) when importance
//    sampled by the map's luminance ("envsampling" "importance").
//  - distant light: one directional VPL, intensity E.  point: one Omni VPL, intensity I.
//    spot: one VplType::Spot VPL (axis and pbrt-v4 falloff cosines).
//  - area lights ("areavpls" in total, split over the area lights in proportion to their power,
//    at least one each): oriented VPLs at stratified uniform points (rotated Hammersley mapped
//    through the triangle-area CDF), intensity Le * Area / N along the emitting normal; a
//    two-sided light gets N/2 points with two opposite VPLs each.
// Indirect VPLs ("indirectvpls", the target count): instant radiosity as pbrt-v2's IGI. Photon
// paths start at a light chosen by power (pbrt-v4's Phi; distant/infinite through the scene's
// bounding disk) with flux weight alpha = Le cos / (pdf_pos pdf_dir p_light); at every diffuse
// hit an Oriented VPL with intensity alpha * rho / pi / N_paths is stored on the side the photon
// arrived from; the path continues by cosine sampling (alpha *= rho) with Russian roulette
// (continue with probability min(1, luminance(rho))) up to "vpldepth" bounces. Paths are traced
// in a fixed order until the target is reached; N_paths counts every path traced.
// Translucent surfaces ("translucentlight", default on; off: the path ends there, as before) pass
// the photon through their diffusion profile, the same kernel libdms renders them with:
//  - entry: flux alpha arriving at x_i (cosine theta_i with the shading normal) is transmitted
//    with F_t(eta, cos theta_i);
//  - exit point x_o: a distance r from the profile's radial distribution 2 pi r R_d(r) (one
//    channel picked uniformly, RadialSampler), an angle phi, and a probe ray along one axis of
//    the entry frame (normal 1/2, each tangent 1/4) through the ball of radius rMax around x_i,
//    as pbrt-v3's BSSRDF sampling; one of the probe's hits on the same object is taken
//    uniformly. Its weight is F_t(cos theta_i) S(x_o - x_i, n_i, n_o) n_hits / q(x_o) per channel,
//    with S the render's kernel (DiffusionProfile::Kernel with "kernel", VplOptions::
//    kernelGeometry: the oriented kernel by default, which carries the light a finite body
//    transmits; R_d(|x_o - x_i|) for "planar") and
//    with q the expected number of probe hits per unit area at x_o over every axis and channel
//    (geometric normal), so the expected exitance equals the kernel's over the object's
//    surface. Far sides closer than rMax (thin or backlit parts) are found by the same probes:
//    light transmitted through them leaves on the far side;
//  - the exit stores an Oriented VPL at x_o along the outward geometric normal, intensity
//    alpha * weight * K / pi with K the exit energy fraction (1/pi) int F_t(eta, w) cos dw =
//    1 - 2C1(1/eta) ("exitnormalization" "jensen") or 1 ("normalized"): its power is the flux
//    the kernel lets out there. The lobe is a cosine (F_t ~ constant up to ~60 degrees).
//  - "translucentsplit" (S, default 1) exits are drawn per hit, each VPL storing 1/S of its
//    estimate (the exits of a small translucent object are few and heavy-tailed otherwise); a
//    hit counts once towards "indirectvpls", so the VPL count can exceed it by up to S - 1 per
//    translucent hit;
//  - "translucenthits" (H, default 256): small translucent objects catch few of the photon
//    paths that "indirectvpls" pays for (the light they let out then rests on a dozen hits and
//    varies from seed to seed), so paths go on being traced after the indirect budget is met,
//    keeping only their translucent exits, until H hits have stored exits (or the path limit
//    64 indirectvpls + 100000 is reached). Diffuse VPLs are normalised by the N1 paths of the
//    first phase, exits by all N paths traced: each is the mean of independent per-path
//    contributions. 0: no second phase (every VPL normalised by N);
//  - the path continues from one of the S exits (picked uniformly), in a cosine-sampled direction w with throughput weight *
//    K * F_t(eta, cos w) / (1 - 2C1(1/eta)) (exit Fresnel), Russian roulette as for diffuse.
// Specular branches (VplOptions::specularBranches; the integrator's "caustics", default on): a
// photon at a translucent surface also spawns, with its own generator (the path's draws, VPLs
// and counts stay those of the path without branches), a Fresnel-reflected branch with
// probability F(eta, cos theta_i) and an unscattered one with probability 1 - F (refracted in,
// to the far side with roulette on exp(-sigma_t T): weight exp(-sigma_t T) / p, internal
// reflection with probability F_r(1/eta), refracted out), each with the arriving alpha and one
// bounce more; a branch goes on as a path (diffuse VPLs, translucent exits, more branches) and
// its VPLs count towards neither "indirectvpls" nor "translucenthits". They carry L S D D...;
// the light of a specular chain seen directly at its first diffuse surface (L S D E) is the
// caustic photon map's (caustics.h). The energy is split once: the exits carry F_t times the
// diffusion kernel, the branches F and the unscattered F_t exp(-sigma_t T) F_t(out).
// Exit VPLs light everything, including their own object: on a convex (tessellated) surface
// the cosine at an exit VPL on the geometric normal vanishes for every other point of the
// object, so only real exit-air-re-entry paths in concavities remain; the kernel itself
// carries no such path (docs/integrator.md gives the measurement).
// Clamp: "vplclamp" is the distance clamp of the 1/d^2 singularity relative to the scene's
// bounding radius (VplSet::clampDistance is the absolute value handed to libdms).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <dms/light_samples.h>
#include <dms/multiple_scattering.h>
#include <dms/diffusion/profile.h>
#include <dms_pbrt/paramdict.h>

namespace dms::pbrt {

class HostScene;

struct VplOptions {
    int envVpls = 1024;        ///< "envvpls": directional VPLs per infinite light (>= 0)
    bool envImportance = false;  ///< "envsampling": "uniform" (false, default) or "importance"
    int areaVpls = 256;        ///< "areavpls": oriented VPLs over all area lights (>= 0)
    int indirectVpls = 1024;   ///< "indirectvpls": target number of indirect VPLs (>= 0)
    int maxDepth = 5;          ///< "vpldepth": diffuse bounces of a photon path (>= 1)
    float vplClamp = 0.01f;    ///< "vplclamp": distance clamp / scene radius, in [0, 1]
    bool translucentLight = true;  ///< "translucentlight": photon paths continue through
                                   ///< translucent objects (false: they end there)
    int translucentSplit = 1;  ///< "translucentsplit": exit VPLs per translucent hit, [1, 64]
    int translucentHits = 256;  ///< "translucenthits": least translucent hits, [0, 1e6] (above)
    /// Specular branches at translucent surfaces (see the file comment). False here (the paths
    /// of before, draw for draw); "specularvpls" (default true) and the integrator's "caustics"
    /// (both must be on) set it for a render.
    bool specularBranches = false;
    /// The exit factor convention of the render (the integrator copies CommonOptions's): sets
    /// the energy K a translucent exit lets out (see the file comment).
    ExitNormalization exitNormalization = CommonOptions{}.exitNormalization;
    /// The kernel geometry of the render (the integrator copies CommonOptions's): the exits of
    /// translucent surfaces are weighted with the kernel the gathers use (see the file comment).
    KernelGeometry kernelGeometry = CommonOptions{}.kernelGeometry;
    uint64_t seed = 0;         ///< all randomness (dms_render --seed)
    bool IsValid(std::string *why) const;
};

/// Reads envvpls, envsampling, areavpls, indirectvpls, vpldepth, vplclamp, translucentlight
/// from the integrator's
/// parameters (defaults above; marks them used). Throws SceneError for invalid values.
VplOptions VplOptionsFromParameters(const ParameterDictionary &integrator);

struct VplSet {
    std::vector<Vpl> vpls;  ///< order: environment, distant, point, spot, area, indirect
    float clampDistance = 0;  ///< absolute distance clamp, scene units (vplClamp * radius)
    struct Counts {
        int64_t environment = 0, distant = 0, point = 0, spot = 0, area = 0, indirect = 0;
        int64_t photonPaths = 0;  ///< paths traced for the indirect VPLs (N_paths, both phases)
        int64_t diffusePhotonPaths = 0;  ///< paths whose diffuse VPLs are kept (N1 <= N_paths)
        int64_t translucent = 0;  ///< indirect VPLs at translucent exits (part of `indirect`)
        int64_t translucentHits = 0;  ///< translucent hits that stored exits
        int64_t specularBranch = 0;  ///< indirect VPLs of specular branches (part of `indirect`)
    } counts;
};

/// Generates the VPLs of a scene. Throws std::invalid_argument for invalid options.
VplSet GenerateVpls(const HostScene &scene, const VplOptions &options);

/// Sampling of a distance r from a profile's radial distribution, per channel c:
/// p_c(r) = 2 pi r R_c(r) / int_0^rMax 2 pi r R_c dr on [0, rMax), rMax = MaxRadius(relEps).
/// Tabulated: Simpson's rule on a grid r_k = rMax (k/N)^2 (N = 1024, fine where R_d is
/// steep), piecewise-constant density inside each bin (Pdf() is the exact density Sample()
/// draws from, so estimates weighted by R_d / Pdf stay unbiased). A channel whose integral is 0
/// (albedo 0) is not valid. Immutable after construction, thread-safe.
class RadialSampler {
  public:
    explicit RadialSampler(const DiffusionProfile &profile, float relEps = 1e-6f);
    float RMax() const { return rMax_; }
    bool Valid(int c) const { return total_[c] > 0; }
    /// r in [0, rMax) for u in [0, 1); channel c must be Valid.
    float Sample(int c, float u) const;
    /// Density of Sample(c, .) at r, 1/scene-unit (0 outside [0, rMax) or for invalid c).
    float Pdf(int c, float r) const;
    /// int_0^rMax 2 pi r R_c(r) dr by the table's quadrature (compare TotalReflectance()).
    double TabulatedTotal(int c) const { return total_[c]; }

  private:
    static constexpr int kBins = 1024;
    float rMax_ = 0;
    std::array<double, 3> total_{};
    std::array<std::vector<double>, 3> cdf_;  ///< kBins + 1 values from 0 to 1
};

/// Total emitted power of a VPL, W: Omni 4 pi I, Oriented pi I (cosine lobe), Spot pbrt-v4's
/// cone power; Directional VPLs return their irradiance (W/m^2) since they carry no area.
RGB VplPower(const Vpl &v);

}  // namespace dms::pbrt

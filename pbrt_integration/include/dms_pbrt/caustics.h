// dms_pbrt/caustics.h: the caustic photon map (Jensen 1996) of the light that the smooth
// dielectric boundaries of translucent objects reflect or let through unscattered onto diffuse
// surfaces: paths L S+ D, which VPLs cannot carry (a VPL at a specular vertex gathers nothing).
//
// Photons: a light is chosen by power (as the indirect VPLs'); its photon is aimed at the
// translucent objects' bounding spheres (point/spot/area lights: one sphere chosen with
// probability proportional to its solid angle, a direction uniform in its cone, or uniform on
// the sphere of directions if the emission point lies inside it; distant/infinite lights: a
// point uniform on the sphere's projected disk), with the flux weight divided by the mixture
// density of every sphere. Directions outside every sphere cannot reach a translucent object
// first and carry no caustic, so nothing is missed. At a translucent surface the photon splits
// (both branches are followed, each weighted; Russian roulette below 1/100 of the emitted
// weight):
//  - Fresnel reflection F(eta, cos theta_i) about the shading normal;
//  - refraction in with 1 - F, straight to the object's far side (the first hit; another
//    object's surface inside ends it) with the unscattered transmittance exp(-sigma_t T) per
//    channel, then out with F_t(1/eta) (refracted) or internally reflected with F_r(1/eta)
//    (total internal reflection: 1).
// The scattered part (1 - F)(1 - exp(-sigma_t T)) is what the diffusion exits (vpls.h) and
// libdms's translucent irradiance carry (both with F_t at entry, no F part), so the three add
// up to the arriving flux once, as the camera's specular chain does (render.cpp). A photon path
// with at least one such specular event that reaches a diffuse surface with a non-zero
// reflectance is stored there (position, geometric normal on the arrival side, flux / N_paths)
// and ends; one reaching a diffuse surface directly is not (the VPLs carry it). At most 8
// specular events per branch.
//
// Estimate: the irradiance at a diffuse point x with normal n is
//   E(x) = sum_i Phi_i 2 (1 - d_i^2 / r^2) / (pi r^2)  (Epanechnikov kernel, integral 1),
// over the `knn` nearest photons within `maxRadius` (r: the knn-th distance, or maxRadius if
// fewer are found), counting only photons whose normal is within 60 degrees of n (the other
// side of a thin wall, a corner). The camera adds rho / pi E(x) at its diffuse hits, those its
// specular chain reaches included (render.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <dms/geometry.h>
#include <dms/spectrum.h>
#include <dms_pbrt/paramdict.h>

namespace dms::pbrt {

class HostScene;
struct CausticTree;  ///< CGAL's kd-tree over the photons (caustics.cpp)

struct CausticOptions {
    bool enabled = true;        ///< "caustics"
    /// "causticphotons": photons to store (target), [0, 1e8]; -1 (default): 4 per pixel of the
    /// full film, within [5000, 100000] (128 x 96: 49152)
    int photons = -1;
    int knn = 64;               ///< "causticknn": photons per estimate, [1, 4096]
    float maxRadius = 0.02f;    ///< "causticradius": largest estimate radius / scene radius, (0, 1]
    int maxSpecular = 8;        ///< specular events per photon branch
    uint64_t seed = 0;          ///< dms_render --seed
    bool IsValid(std::string *why) const;
};

/// Reads caustics, causticphotons, causticknn, causticradius (defaults above; marks them used).
CausticOptions CausticOptionsFromParameters(const ParameterDictionary &integrator);

struct CausticPhoton {
    Vec3f p;
    Vec3f n;   ///< unit geometric normal on the side the photon arrived from
    RGB flux;  ///< W, already divided by the paths traced
};

class CausticMap {
  public:
    CausticMap() = default;
    /// Traces the photons of `scene` (nothing if disabled, no translucent object or no light).
    static CausticMap Build(const HostScene &scene, const CausticOptions &options);
    /// From given photons (tests); maxRadius absolute.
    CausticMap(std::vector<CausticPhoton> photons, int knn, float maxRadius);

    bool Empty() const { return photons_.empty(); }
    size_t Size() const { return photons_.size(); }
    const std::vector<CausticPhoton> &Photons() const { return photons_; }
    /// Irradiance (W/m^2) at p on a surface with unit normal n (the viewer's side), see above.
    RGB Irradiance(Vec3f p, Vec3f n) const;

    int64_t paths = 0;       ///< photon paths traced (the normalisation)
    double seconds = 0;      ///< tracing and building
    RGB storedPower;         ///< sum of the stored fluxes

  private:
    void BuildTree();
    std::vector<CausticPhoton> photons_;
    std::shared_ptr<const CausticTree> tree_;  ///< CGAL::Orthogonal_k_neighbor_search's tree
    int knn_ = 64;
    float maxRadius_ = 0;
};

}  // namespace dms::pbrt

// dms_pbrt/embree_scene.h: the host's ray-tracing geometry, an Embree 3 scene with one level of
// instancing, closest-hit and batched occlusion queries.
//
// Embree stays inside embree_scene.cpp (opaque Impl): no RTC type appears here. Conventions:
// world space (== pbrt's render space), rays o + t d with unit d and t in [tMin, tMax].
// Normals follow pbrt-v4's rules: the geometric normal is Cross(p1 - p0, p2 - p0) of the
// object-space triangle carried to world space by the normal transform, flipped by
// ReverseOrientation; with per-vertex normals, the shading normal is their interpolation
// (normal-transformed, flipped by ReverseOrientation) and the geometric normal is turned to its
// side. All queries are thread-safe on a constructed scene.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include <dms/geometry.h>
#include <dms/scene_input.h>
#include <dms_pbrt/scene_description.h>
#include <dms_pbrt/transform.h>

namespace dms::pbrt {

/// A ray: the same layout as dms::ShadowRay (o, unit d, tMin, tMax).
using Ray = ShadowRay;

/// One triangle mesh of the scene. `renderFromObject` takes the mesh to the space of its container
/// (world space for top-level meshes, the instance's own space inside a prototype).
struct EmbreeMeshDesc {
    std::shared_ptr<const TriangleMesh> mesh;  ///< object space; must not be null
    Transform renderFromObject;
    bool reverseOrientation = false;  ///< pbrt's ReverseOrientation at the Shape directive
    int32_t material = -1;            ///< opaque tag returned in hits (host material index)
    int32_t areaLight = -1;           ///< opaque tag returned in hits (host area-light index)
};

/// The shapes of an ObjectBegin/ObjectEnd block (one shared Embree child scene).
struct EmbreePrototype {
    std::vector<EmbreeMeshDesc> meshes;
};

/// An ObjectInstance: a placement of a prototype.
struct EmbreeInstanceDesc {
    uint32_t prototype = 0;        ///< index into EmbreeSceneDesc::prototypes
    Transform renderFromInstance;  ///< instance space -> world
};

struct EmbreeSceneDesc {
    std::vector<EmbreeMeshDesc> meshes;         ///< top-level meshes
    std::vector<EmbreePrototype> prototypes;
    std::vector<EmbreeInstanceDesc> instances;
};

/// A closest hit, in world space.
struct SurfaceHit {
    float t = 0;          ///< ray parameter of the hit
    Vec3f p;              ///< hit point (barycentric interpolation of the vertices)
    Vec3f ng;             ///< unit geometric normal (pbrt orientation, see the file comment)
    Vec3f ns;             ///< unit shading normal (== ng without per-vertex normals)
    float b1 = 0, b2 = 0; ///< barycentrics of vertices 1 and 2 of the triangle
    int32_t instance = -1;   ///< -1: top-level mesh; else index into EmbreeSceneDesc::instances
    uint32_t mesh = 0;       ///< index into meshes (top level) or the prototype's meshes
    uint32_t primitive = 0;  ///< triangle index within the mesh
    int32_t material = -1;   ///< the mesh's EmbreeMeshDesc::material
    int32_t areaLight = -1;  ///< the mesh's EmbreeMeshDesc::areaLight
    /// Bound on the float error of each component of p (kPointErrorRel times the magnitude of
    /// what p was computed from: the triangle's weighted vertices, the instance transform).
    float pError = 0;
};

/// Relative rounding bound of a point computed from coordinates of magnitude m: the error of
/// each component is at most kPointErrorRel * m. The barycentric sum b0 p0 + b1 p1 + b2 p2 (b0 =
/// 1 - b1 - b2) rounds a few times (~5 u, u = 2^-24, times sum |b_i p_i|), a transform as many
/// again; 2^-20 = 16 u leaves a margin for Embree's own rounding of the re-hit test.
inline constexpr float kPointErrorRel = 0x1p-20f;

/// Largest |component|.
inline float MaxAbsComponent(Vec3f v) {
    return std::max(std::abs(v.x), std::max(std::abs(v.y), std::abs(v.z)));
}

/// Origin of a ray leaving the surface point p in direction w, so that the ray cannot hit the
/// surface p lies on again and needs no tMin (pbrt-v4's approach, re-derived): the exact point
/// lies in the box p +- pError (per component), whose extent along the unit geometric normal ng
/// is at most pError (|ng.x| + |ng.y| + |ng.z|); moving p twice that along ng, to the side of w,
/// puts it strictly on w's side of the surface's plane. The offset grows with the point's own
/// coordinates, never with the scene: a small object keeps its neighbours at any distance in a
/// large scene. (Rounding the sum adds <= u |p| per component, below pError / 16.)
inline Vec3f OffsetRayOrigin(Vec3f p, float pError, Vec3f ng, Vec3f w) {
    const float d = 2 * pError * (std::abs(ng.x) + std::abs(ng.y) + std::abs(ng.z));
    return p + ng * (Dot(ng, w) < 0 ? -d : d);
}

/// Which packet width the batched queries use (chosen from the CPU's native support).
enum class PacketWidth { One = 1, Four = 4, Eight = 8, Sixteen = 16 };

class EmbreeScene {
  public:
    /// Builds the BVHs. Throws std::invalid_argument on malformed meshes (index out of range,
    /// non-finite positions, bad prototype index) and std::runtime_error on Embree errors (the
    /// device's error callback message is included). `packetWidth`: 0 picks the widest native
    /// packet size; 1, 4, 8 or 16 forces one (for measurements).
    explicit EmbreeScene(const EmbreeSceneDesc &desc, int packetWidth = 0);
    ~EmbreeScene();
    EmbreeScene(EmbreeScene &&) noexcept;
    EmbreeScene &operator=(EmbreeScene &&) noexcept;
    EmbreeScene(const EmbreeScene &) = delete;
    EmbreeScene &operator=(const EmbreeScene &) = delete;

    /// Closest hit along the ray within [tMin, tMax]; false if none.
    bool Intersect(const Ray &ray, SurfaceHit *hit) const;
    /// Batched closest hits (packets of PacketWidth()); found[i] = 1 and hits[i] filled if ray i
    /// hit something, else 0. All spans have the same size.
    void Intersect(std::span<const Ray> rays, std::span<SurfaceHit> hits,
                   std::span<uint8_t> found) const;
    /// True if anything lies on the segment. Rays with tMax <= tMin are never occluded.
    bool Occluded(const Ray &ray) const;
    /// Batched occlusion (packets of PacketWidth()); occluded[i] = 1 if blocked, else 0.
    /// Never throws.
    void Occluded(std::span<const Ray> rays, std::span<uint8_t> occluded) const;

    /// World-space bounds of all geometry (empty box for an empty scene).
    Bounds3f Bounds() const;
    /// Centre and radius of the bounding sphere of Bounds() (radius 0 for an empty scene).
    Vec3f BoundingCenter() const;
    float BoundingRadius() const;
    /// Triangles of the scene with instances counted once per placement.
    int64_t TriangleCount() const;
    PacketWidth Packets() const;

    struct Impl;  ///< implementation detail (Embree handles), defined in embree_scene.cpp

  private:
    std::unique_ptr<Impl> impl_;
};

/// The visibility service handed to libdms: batched occlusion through EmbreeScene::Occluded and,
/// if an object lookup is given, exit queries (single scattering) through EmbreeScene::Intersect.
/// Thread-safe, never throws. Counts the rays it traced (for the stats).
class EmbreeVisibility : public Visibility {
  public:
    /// Which libdms object (SceneInput::objects index) a hit lies on, or -1.
    using ObjectLookup = std::function<int(const SurfaceHit &)>;
    /// `scene` must outlive this object. Without `objectOf`, exit queries are not supported.
    explicit EmbreeVisibility(const EmbreeScene &scene, ObjectLookup objectOf = {})
        : scene_(&scene), objectOf_(std::move(objectOf)) {}
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occluded) const override;
    bool SupportsExitQueries() const override { return bool(objectOf_); }
    /// Closest hit from o along d (t >= tMin); exited if ObjectIndex of the hit is the ray's
    /// object; then an occlusion ray from the exit point (OffsetRayOrigin) up to the light:
    /// to occlusionEnd - t less 1e-4 of that length and dms::RayOffset of the light's position. The normal is the hit's shading normal turned along d.
    void Exit(std::span<const ExitRay> rays, std::span<ExitHit> hits) const override;
    /// Smallest offset of the occlusion segments' light end (HostScene sets its RayEpsilon()).
    void SetRayEpsilon(float eps) { rayEpsilon_ = eps; }
    /// Rays traced since construction (or the last ResetCount()).
    int64_t RayCount() const { return count_.load(std::memory_order_relaxed); }
    void ResetCount() { count_.store(0); }

  private:
    const EmbreeScene *scene_;
    ObjectLookup objectOf_;
    float rayEpsilon_ = 1e-4f;
    mutable std::atomic<int64_t> count_{0};
};

}  // namespace dms::pbrt

// dms/scene_input.h: what a host renderer hands to libdms.
//
// The host owns all memory; libdms only reads through spans during a call. All geometry is in
// world space, scene units. Optical coefficients of the media must be in the same units (1/scene
// unit): the host applies pbrt's `scale` before handing them over.
#pragma once

#include <cstdint>
#include <limits>
#include <span>

#include <dms/export.h>
#include <dms/geometry.h>
#include <dms/spectrum.h>

namespace dms {

/// A triangle mesh of one translucent object, in world space. Triangles are counter-clockwise seen
/// from outside (so Cross(p1 - p0, p2 - p0) points out of the medium); `normals`, if not empty,
/// are per-vertex shading normals (one per position) and are flipped to the geometric side.
struct TriangleMeshView {
    std::span<const Vec3f> positions;
    std::span<const uint32_t> indices;  ///< 3 per triangle, into positions
    std::span<const Vec3f> normals;     ///< optional, empty or positions.size()
};

/// One connected translucent medium. Diffusion never crosses objects: a camera sample on object k
/// gathers only from surface samples of object k.
struct TranslucentObject {
    TriangleMeshView mesh;
    uint32_t medium = 0;  ///< index into SceneInput::media
};

/// A ray for the host's occlusion query. `d` is a unit vector; the segment is o + t d,
/// t in [tMin, tMax]; tMax may be +infinity (directional lights).
struct ShadowRay {
    Vec3f o;
    Vec3f d;
    float tMin = 0;
    float tMax = std::numeric_limits<float>::infinity();
};

/// A ray from inside a translucent object to its boundary (the single-scattering term,
/// dms/methods/single_scattering.h): o lies inside object `object`, d is a unit vector.
struct ExitRay {
    Vec3f o;
    Vec3f d;
    float tMin = 0;  ///< the boundary is searched on t in [tMin, +inf)
    /// If > 0: after the exit at t, also test occlusion of the segment (t, occlusionEnd] of the
    /// same line (a light at distance occlusionEnd; +infinity for directional lights).
    /// 0: boundary only. The host offsets the segment's ends by its own ray epsilon.
    float occlusionEnd = 0;
    uint32_t object = 0;  ///< index into SceneInput::objects
};

/// The answer to one ExitRay.
struct ExitHit {
    /// Distance to the first surface along the ray (of any object), +infinity if none.
    float t = std::numeric_limits<float>::infinity();
    Vec3f n;              ///< unit shading normal there, turned to the side d points to
    uint8_t exited = 0;   ///< 1: the first surface hit is the boundary of `object`
    uint8_t occluded = 0; ///< 1: something blocks (t, occlusionEnd] (only if exited, end > t)
};

/// The ray-tracing services libdms needs from its host: batched occlusion queries (required)
/// and, optionally, batched exit queries (the single-scattering term; without them that term is
/// skipped and counted in Stats::counts::singleScatteringSkipped).
/// Implementations must be thread-safe (libdms calls them from several threads at once)
/// and must not throw.
class DMS_EXPORT Visibility {
  public:
    virtual ~Visibility() = default;
    /// For every ray i, sets occluded[i] to 1 if anything blocks the segment, else 0.
    /// rays.size() == occluded.size(); batches are at most a few thousand rays.
    virtual void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occluded) const = 0;
    /// True if Exit() is implemented.
    virtual bool SupportsExitQueries() const { return false; }
    /// For every ray i: the first surface hit along rays[i] (any geometry of the scene), its
    /// distance in hits[i].t (+inf if none); if it is the boundary of rays[i].object,
    /// hits[i].exited = 1 with its normal, and, if rays[i].occlusionEnd > t, hits[i].occluded
    /// tells whether the rest of the segment to occlusionEnd is blocked. Otherwise (no hit, or
    /// another surface first) exited = 0.
    /// rays.size() == hits.size(). Only called if SupportsExitQueries().
    virtual void Exit(std::span<const ExitRay> rays, std::span<ExitHit> hits) const {
        for (ExitHit &h : hits) h = ExitHit{};
        (void)rays;
    }
};

/// CameraSample::medium meaning "the medium of the sample's object".
inline constexpr uint32_t kObjectMedium = 0xFFFFFFFFu;

/// A first hit of an eye ray on a translucent surface: where the multiple-scattering term is
/// evaluated ("camera sample", paper Sec. 3).
///
/// Spatially varying media (e.g. a textured albedo): `medium` names the medium at this exit
/// point, and every method evaluates the sample's profile (kernel, exit factor, single
/// scattering) from it alone, as pbrt-v4, Cycles and RenderMan evaluate a BSSRDF from the
/// material at the exit point. The incident side of the kernel enters only through the Fresnel
/// entry factor, which depends on eta alone, so such a medium must have the eta of the object's
/// medium (checked). The bounds of every method (maximal BSSRDF vector, Eq. 4, Eq. 6, culling)
/// are taken over the media of the camera samples they stand for.
struct CameraSample {
    Vec3f p;              ///< position on the surface
    Vec3f n;              ///< shading normal, pointing out of the medium
    Vec3f wo;             ///< unit direction towards the eye
    uint32_t object = 0;  ///< index into SceneInput::objects
    /// Index into SceneInput::media of the medium at this point, or kObjectMedium (the
    /// object's TranslucentObject::medium).
    uint32_t medium = kObjectMedium;
};

/// The view frustum as inward-facing planes: a point p is inside when Dot(n, p) + d >= 0 for all.
/// Used to cull translucent objects no camera sample can see (paper Sec. 5.1).
struct Plane {
    Vec3f n;
    float d = 0;
};
struct ViewFrustum {
    Plane planes[6];
    /// True if the box lies entirely outside one of the planes.
    bool Culls(const Bounds3f &b) const {
        for (const Plane &pl : planes) {
            Vec3f far{pl.n.x >= 0 ? b.pMax.x : b.pMin.x, pl.n.y >= 0 ? b.pMax.y : b.pMin.y,
                      pl.n.z >= 0 ? b.pMax.z : b.pMin.z};
            if (Dot(pl.n, far) + pl.d < 0) return true;
        }
        return false;
    }
};

}  // namespace dms

// dms_pbrt/host_scene.h: a parsed scene turned into everything the renderer needs: the film and
// camera, the Embree scene (with the visibility service libdms calls), lights, materials and
// the translucent objects in libdms's form (dms::TranslucentObject over world-space meshes).
//
// Typical use (the dms_render flow):
//   SceneDescription desc = ParseSceneFile(path, opts);          // parser.h
//   auto scene = HostScene::Build(desc, {.permissive = ...});   // this file
//   VplSet vpls = GenerateVpls(*scene, VplOptionsFromParameters(desc.integrator.parameters));
//   dms::SceneInput in = scene->MakeSceneInput(vpls, cameraSamples);   // inside the MS callback
//   RenderOutput out = RenderImage(*scene, vpls, settings, msCallback); // render.h
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <dms/light_samples.h>
#include <dms/multiple_scattering.h>
#include <dms/diffusion/profile.h>
#include <dms/scene_input.h>
#include <dms_pbrt/camera.h>
#include <dms_pbrt/embree_scene.h>
#include <dms_pbrt/filter.h>
#include <dms_pbrt/lights.h>
#include <dms_pbrt/materials.h>
#include <dms_pbrt/scene_description.h>
#include <dms_pbrt/textures.h>

namespace dms::pbrt {

struct HostSceneOptions {
    /// Unknown entity parameters become warnings (dms_render --permissive) instead of errors.
    bool permissive = false;
    /// Embree packet width for batched queries (0: widest native; 1, 4, 8, 16 to force).
    int packetWidth = 0;
    /// If set, replaces the film's "cropwindow" ([x0 x1 y0 y1], dms_render --cropwindow).
    std::optional<std::array<float, 4>> cropWindow;
    /// If set, replaces the film's pixel bounds and crop window ([x0 x1 y0 y1] in pixels,
    /// dms_render --pixelbounds; it wins over cropWindow, as in pbrt-v4).
    std::optional<std::array<int, 4>> pixelBounds;
    bool IsValid(std::string *why) const;
};

/// The world-space copy of one translucent (shape, instance): what TranslucentObject views.
/// Triangles are counter-clockwise seen from outside (indices reordered when the shape's
/// orientation is reversed), normals are world-space unit vectors (or empty).
struct TranslucentMesh {
    std::vector<Vec3f> positions;
    std::vector<uint32_t> indices;
    std::vector<Vec3f> normals;
    int32_t instance = -1;  ///< -1 for a top-level shape
    uint32_t mesh = 0;      ///< as SurfaceHit::mesh
};

/// pbrt-v4's samples per pixel of a Sampler entity ("pixelsamples", 16; "independent": 4;
/// "stratified": xsamples * ysamples, 4 x 4); its other pbrt-v4 parameters (seed,
/// randomization, jitter) are noted as not used (the image loop has its own stratified
/// pattern). An unknown sampler name is a SceneError at the directive.
int SamplerPixelSamples(const SceneEntity &sampler, std::vector<std::string> *notes);

class HostScene {
  public:
    /// Builds every part; the description may be discarded afterwards. Entity parameters are
    /// checked with ReportUnused (warnings collected in `warnings` when permissive). The
    /// sampler's "pixelsamples" is read (default 16); the integrator entity is left to the
    /// caller (VplOptionsFromParameters and the method's own parameters).
    /// Throws SceneError for anything the host does not support (area lights on instanced
    /// shapes, unsupported materials/lights/cameras, bad parameters), std::runtime_error for
    /// Embree failures.
    static std::unique_ptr<HostScene> Build(const SceneDescription &desc,
                                            const HostSceneOptions &options = {});

    HostScene(const HostScene &) = delete;
    HostScene &operator=(const HostScene &) = delete;

    const Film &GetFilm() const { return *film_; }
    const PerspectiveCamera &Camera() const { return *camera_; }
    const EmbreeScene &Geometry() const { return *geometry_; }
    /// The visibility service to hand to libdms (counts its rays).
    const EmbreeVisibility &VisibilityService() const { return *visibility_; }
    EmbreeVisibility &VisibilityService() { return *visibility_; }
    /// The camera's view frustum (pointed to by MakeSceneInput).
    const ViewFrustum &Frustum() const { return frustum_; }
    const LightSet &Lights() const { return lights_; }
    const MaterialSet &Materials() const { return materials_; }
    /// Material of a hit (SurfaceHit::material indexes Materials().materials).
    const Material &MaterialOf(const SurfaceHit &hit) const { return materials_.materials[hit.material]; }
    /// Where textures are evaluated at a hit: its point, shading normal and uv (the mesh's uv
    /// interpolated, or pbrt-v4's default (0,0), (1,0), (1,1) per triangle).
    TextureEvalContext TextureContext(const SurfaceHit &hit) const;
    /// The hit material's reflectance at the hit (its texture evaluated, clamped to [0, 1]; the
    /// constant for untextured materials). For diffuse shading and VPL bounces.
    RGB Reflectance(const SurfaceHit &hit) const;
    /// The object-space mesh a hit lies on (null for an invalid hit).
    const TriangleMesh *MeshOf(const SurfaceHit &hit) const;
    /// The film's pixel filter (PixelFilter directive; default gaussian 1.5 / 0.5).
    const PixelFilter &Filter() const { return *filter_; }

    /// libdms's translucent objects (views into TranslucentMeshes()) and their media: the
    /// materials' media (MaterialSet::media, the objects' own), then the spatially varying
    /// ones CameraMedium() has handed out, as of the last MakeSceneInput (that call may append
    /// to it: take the span again after it).
    std::span<const TranslucentObject> Objects() const { return objects_; }
    std::span<const DiffusionProfile> Media() const { return media_; }
    /// CameraSample::medium for a camera sample at this translucent hit: dms::kObjectMedium,
    /// unless the hit's subsurface material has a textured "reflectance"
    /// (HasSpatiallyVaryingMedium); then the medium inverted from the albedo map at the hit
    /// (QuantizeAlbedo, MediumFromAlbedo), one per (material, quantised albedo): an index into
    /// Media() that exists from the next MakeSceneInput on. Thread-safe.
    uint32_t CameraMedium(const SurfaceHit &hit) const;
    /// Spatially varying media handed out by CameraMedium() so far.
    size_t SpatialMediaCount() const;
    const std::vector<TranslucentMesh> &TranslucentMeshes() const { return translucentMeshes_; }
    /// Index into Objects() of the translucent object a hit lies on, or -1.
    int ObjectIndex(const SurfaceHit &hit) const;

    /// A SceneInput for libdms over this scene: objects, media, the given VPLs and camera
    /// samples, the visibility service, the camera frustum, the scene radius and RayEpsilon().
    /// The spans must stay alive during the libdms call. Builds the media CameraMedium() has
    /// handed out since the last call (in parallel); not to be called concurrently with itself
    /// or while Media() is read.
    SceneInput MakeSceneInput(std::span<const Vpl> vpls, std::span<const CameraSample> cameraSamples) const;

    int PixelSamples() const { return pixelSamples_; }
    Vec3f SceneCenter() const { return geometry_->BoundingCenter(); }
    float SceneRadius() const { return sceneRadius_; }
    /// Floor of libdms's shadow-ray offsets (SceneInput::rayEpsilon, dms::RayOffset), scene
    /// units: kPointErrorRel (2^-20) of the scene's largest |coordinate|. Host rays leave their
    /// points by OffsetRayOrigin (the point's own error bound) instead.
    float RayEpsilon() const { return rayEpsilon_; }
    /// Wall-clock seconds of the Embree BVH builds inside Build() (stats "bvh").
    double BvhSeconds() const { return bvhSeconds_; }
    /// Warning lines (permissive unknown parameters, ignored directives).
    const std::vector<std::string> &Warnings() const { return warnings_; }

  private:
    HostScene() = default;
    void BuildGeometry(const SceneDescription &desc);
    // The steps of BuildGeometry: top-level shapes (with their area lights), instances, the
    // Embree scene and visibility, the translucent objects libdms sees.
    void AddTopLevelShapes(const SceneDescription &desc, EmbreeSceneDesc *ed);
    void AddInstances(const SceneDescription &desc, EmbreeSceneDesc *ed);
    void BuildEmbree(const EmbreeSceneDesc &ed);
    void MakeTranslucentObjects(const EmbreeSceneDesc &ed);

    std::optional<Film> film_;
    std::optional<PerspectiveCamera> camera_;
    std::optional<PixelFilter> filter_;
    std::vector<std::shared_ptr<const TriangleMesh>> topMeshes_;               ///< by SurfaceHit::mesh
    std::vector<std::vector<std::shared_ptr<const TriangleMesh>>> protoMeshes_;  ///< [prototype][mesh]
    std::vector<uint32_t> instancePrototype_;                                  ///< instance -> prototype
    ViewFrustum frustum_;
    std::unique_ptr<EmbreeScene> geometry_;
    std::unique_ptr<EmbreeVisibility> visibility_;
    LightSet lights_;
    MaterialSet materials_;
    /// Spatially varying media (CameraMedium): requests under a lock, built by MakeSceneInput.
    struct SpatialMedia {
        std::mutex mutex;
        std::map<std::pair<int, uint32_t>, uint32_t> index;  ///< (material medium, key) -> media_
        std::vector<std::pair<int, RGB>> requested;          ///< (material medium, albedo), in index order
    };
    std::unique_ptr<SpatialMedia> spatial_ = std::make_unique<SpatialMedia>();
    mutable std::vector<DiffusionProfile> media_;  ///< materials_.media, then the built spatial ones
    std::vector<TranslucentMesh> translucentMeshes_;
    std::vector<TranslucentObject> objects_;
    std::vector<int32_t> objectOfMesh_;                    ///< top-level mesh -> object or -1
    std::vector<std::vector<int32_t>> objectOfInstance_;   ///< [instance][mesh] -> object or -1
    int pixelSamples_ = 16;
    float sceneRadius_ = 1, rayEpsilon_ = 1e-4f;
    double bvhSeconds_ = 0;
    int packetWidth_ = 0;
    std::vector<std::string> warnings_;
};

}  // namespace dms::pbrt

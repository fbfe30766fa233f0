// SceneDescription -> film, camera, Embree scene, lights, materials, translucent objects.
#include <dms_pbrt/host_scene.h>

#include <algorithm>
#include <limits>
#include <optional>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/textures.h>

#include <dms/util/timer.h>

namespace dms::pbrt {

bool HostSceneOptions::IsValid(std::string *why) const {
    if (packetWidth != 0 && packetWidth != 1 && packetWidth != 4 && packetWidth != 8 && packetWidth != 16) {
        if (why) *why = "packetWidth must be 0, 1, 4, 8 or 16";
        return false;
    }
    return true;
}

int SamplerPixelSamples(const SceneEntity &sampler, std::vector<std::string> *notes) {
    const ParameterDictionary &pd = sampler.parameters;
    const std::string &n = sampler.name;
    const std::string ctx = "Sampler \"" + n + "\"";
    int spp = 16;
    std::vector<std::string> notUsed = {"seed"};
    if (n == "zsobol" || n == "paddedsobol" || n == "halton" || n == "sobol" || n == "pmj02bn" ||
        n == "independent") {
        spp = pd.GetOneInt("pixelsamples", n == "independent" ? 4 : 16);
        if (n != "pmj02bn" && n != "independent") notUsed.push_back("randomization");
    } else if (n == "stratified") {
        int xs = pd.GetOneInt("xsamples", 4), ys = pd.GetOneInt("ysamples", 4);
        if (xs < 1 || ys < 1 || int64_t(xs) * ys > 65536)
            throw SceneError(pd.Has("xsamples") ? pd.Loc("xsamples") : pd.Loc("ysamples"),
                             ctx + ": \"xsamples\" x \"ysamples\" must be in [1, 65536]");
        spp = xs * ys;
        notUsed.push_back("jitter");
    } else {
        throw SceneError(sampler.loc, "unknown sampler \"" + n +
                                          "\" (pbrt-v4's: \"zsobol\", \"paddedsobol\", \"halton\", \"sobol\", "
                                          "\"pmj02bn\", \"independent\", \"stratified\")");
    }
    if (spp < 1 || spp > 65536)
        throw SceneError(pd.Loc("pixelsamples"), "\"pixelsamples\" must be in [1, 65536]");
    pd.GetOneInt("seed", 0);
    if (pd.Has("randomization")) pd.GetOneString("randomization", "");
    if (pd.Has("jitter")) pd.GetOneBool("jitter", true);
    std::string note = pd.NoteNotUsed(notUsed, ctx, "not used by this renderer (its own stratified pattern)");
    if (notes && !note.empty()) notes->push_back(note);
    return spp;
}

namespace {

Vec3f SafeNormalize(Vec3f v, Vec3f fallback) {
    float l2 = LengthSquared(v);
    return l2 > 0 && std::isfinite(l2) ? v / std::sqrt(l2) : fallback;
}

/// World-space, outward-oriented copy of a translucent shape.
TranslucentMesh MakeTranslucentMesh(const TriangleMesh &m, const Transform &worldFromObject,
                                    bool reverseOrientation) {
    TranslucentMesh t;
    t.positions.reserve(m.p.size());
    for (Vec3f p : m.p) t.positions.push_back(worldFromObject.ApplyPoint(p));
    bool flip = reverseOrientation != worldFromObject.SwapsHandedness();
    t.indices = m.indices;
    if (flip)
        for (size_t i = 0; i + 2 < t.indices.size(); i += 3) std::swap(t.indices[i + 1], t.indices[i + 2]);
    t.normals.reserve(m.n.size());
    for (Vec3f n : m.n) {
        Vec3f w = SafeNormalize(worldFromObject.ApplyNormal(n), Vec3f(0, 0, 1));
        t.normals.push_back(reverseOrientation ? -w : w);
    }
    return t;
}

}  // namespace

std::unique_ptr<HostScene> HostScene::Build(const SceneDescription &desc, const HostSceneOptions &options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    std::unique_ptr<HostScene> s(new HostScene);
    auto report = [&](const SceneEntity &e, const std::string &ctx) {
        std::vector<std::string> w = e.parameters.ReportUnused(options.permissive, ctx);
        s->warnings_.insert(s->warnings_.end(), w.begin(), w.end());
    };

    // Film and camera. Notes (pbrt-v4 parameters accepted but not used) go with the warnings.
    std::vector<std::string> &notes = s->warnings_;
    Film film = Film::Create(desc.film, &notes, PerspectiveCamera::ShutterExposure(desc.camera));
    if (options.cropWindow) {
        FilmOptions fo = film.options;
        fo.cropWindow = *options.cropWindow;
        fo.pixelBounds.reset();
        if (!fo.IsValid(&why)) throw SceneError(FileLoc("--cropwindow", 0, 0), why);
        film = Film(fo);
    }
    if (options.pixelBounds) {
        FilmOptions fo = film.options;
        fo.pixelBounds = options.pixelBounds;
        if (!fo.IsValid(&why)) throw SceneError(FileLoc("--pixelbounds", 0, 0), why);
        film = Film(fo);
    }
    report(desc.film, "Film \"" + desc.film.name + "\"");
    s->film_.emplace(film);
    s->camera_.emplace(PerspectiveCamera::Create(desc.camera, film, &notes));
    report(desc.camera, "Camera \"" + desc.camera.name + "\"");
    s->frustum_ = s->camera_->Frustum();
    s->pixelSamples_ = SamplerPixelSamples(desc.sampler, &notes);
    report(desc.sampler, "Sampler \"" + desc.sampler.name + "\"");
    s->filter_.emplace(PixelFilter::Create(desc.filter, &notes));
    report(desc.filter, "PixelFilter \"" + desc.filter.name + "\"");

    TextureSet textures = CreateTextures(desc, options.permissive, &s->warnings_);
    s->materials_ = CreateMaterials(desc, options.permissive, &s->warnings_, textures);
    s->media_ = s->materials_.media;
    for (const TransformedSceneEntity &l : desc.lights) {
        AddLight(l, desc.baseDirectory, &s->lights_);
        report(l, "LightSource \"" + l.name + "\"");
    }
    s->packetWidth_ = options.packetWidth;
    s->BuildGeometry(desc);
    // Area-light entities are read when a shape uses them; report only those (an
    // AreaLightSource without shapes emits nothing, as in pbrt-v4).
    std::vector<bool> used(desc.areaLights.size(), false);
    for (const ShapeSceneEntity &sh : desc.shapes)
        if (sh.areaLightIndex >= 0 && size_t(sh.areaLightIndex) < used.size()) used[size_t(sh.areaLightIndex)] = true;
    for (size_t i = 0; i < desc.areaLights.size(); ++i)
        if (used[i]) report(desc.areaLights[i], "AreaLightSource \"" + desc.areaLights[i].name + "\"");
    return s;
}

void HostScene::BuildGeometry(const SceneDescription &desc) {
    EmbreeSceneDesc ed;
    AddTopLevelShapes(desc, &ed);
    AddInstances(desc, &ed);
    BuildEmbree(ed);
    MakeTranslucentObjects(ed);
}

void HostScene::AddTopLevelShapes(const SceneDescription &desc, EmbreeSceneDesc *ed) {
    // Top-level shapes.
    for (const ShapeSceneEntity &sh : desc.shapes) {
        if (!sh.mesh) throw SceneError(sh.loc, "shape has no mesh");
        int mat = materials_.Resolve(sh);
        const Material &m = materials_.materials[mat];
        int area = -1;
        if (sh.areaLightIndex >= 0) {
            if (size_t(sh.areaLightIndex) >= desc.areaLights.size())
                throw SceneError(sh.loc, "area light index out of range");
            if (m.kind == MaterialKind::Interface)
                throw SceneError(sh.loc, "an area light on an \"interface\" shape is not supported");
            area = int(lights_.areas.size());
            lights_.areas.push_back(CreateAreaLight(desc.areaLights[sh.areaLightIndex],
                                                    MakeEmitterTriangles(*sh.mesh, sh.renderFromObject, sh.reverseOrientation)));
        }
        if (m.kind == MaterialKind::Interface) continue;  // invisible
        uint32_t meshIndex = uint32_t(ed->meshes.size());
        ed->meshes.push_back({sh.mesh, sh.renderFromObject, sh.reverseOrientation, mat, area});
        topMeshes_.push_back(sh.mesh);
        objectOfMesh_.push_back(-1);
        if (m.kind == MaterialKind::Subsurface && sh.mesh->TriangleCount() > 0) {
            TranslucentMesh t = MakeTranslucentMesh(*sh.mesh, sh.renderFromObject, sh.reverseOrientation);
            t.instance = -1;
            t.mesh = meshIndex;
            objectOfMesh_.back() = int32_t(translucentMeshes_.size());
            translucentMeshes_.push_back(std::move(t));
        }
    }
}

void HostScene::AddInstances(const SceneDescription &desc, EmbreeSceneDesc *ed) {
    // Instance definitions -> prototypes.
    std::map<std::string, uint32_t> protoIndex;
    std::vector<const InstanceDefinition *> defs;
    std::vector<std::vector<const ShapeSceneEntity *>> protoShapes;
    for (const auto &[name, def] : desc.instanceDefinitions) {
        EmbreePrototype proto;
        std::vector<const ShapeSceneEntity *> kept;
        for (const ShapeSceneEntity &sh : def.shapes) {
            if (!sh.mesh) throw SceneError(sh.loc, "shape has no mesh");
            if (sh.areaLightIndex >= 0)
                throw SceneError(sh.loc, "area lights inside ObjectBegin/ObjectEnd are not supported");
            int mat = materials_.Resolve(sh);
            if (materials_.materials[mat].kind == MaterialKind::Interface) continue;
            proto.meshes.push_back({sh.mesh, sh.renderFromObject, sh.reverseOrientation, mat, -1});
            kept.push_back(&sh);
        }
        protoIndex[name] = uint32_t(ed->prototypes.size());
        ed->prototypes.push_back(std::move(proto));
        protoShapes.push_back(std::move(kept));
    }
    for (const InstanceUse &use : desc.instanceUses) {
        auto it = protoIndex.find(use.name);
        if (it == protoIndex.end())
            throw SceneError(use.loc, "ObjectInstance of undefined object \"" + use.name + "\"");
        int32_t instance = int32_t(ed->instances.size());
        ed->instances.push_back({it->second, use.renderFromInstance});
        const auto &shapes = protoShapes[it->second];
        std::vector<int32_t> objs(shapes.size(), -1);
        for (size_t k = 0; k < shapes.size(); ++k) {
            const ShapeSceneEntity &sh = *shapes[k];
            const Material &m = materials_.materials[ed->prototypes[it->second].meshes[k].material];
            if (m.kind != MaterialKind::Subsurface || sh.mesh->TriangleCount() == 0) continue;
            TranslucentMesh t = MakeTranslucentMesh(*sh.mesh, use.renderFromInstance * sh.renderFromObject,
                                                    sh.reverseOrientation);
            t.instance = instance;
            t.mesh = uint32_t(k);
            objs[k] = int32_t(translucentMeshes_.size());
            translucentMeshes_.push_back(std::move(t));
        }
        objectOfInstance_.push_back(std::move(objs));
    }
}

void HostScene::BuildEmbree(const EmbreeSceneDesc &ed) {
    for (const EmbreePrototype &p : ed.prototypes) {
        std::vector<std::shared_ptr<const TriangleMesh>> v;
        for (const EmbreeMeshDesc &m : p.meshes) v.push_back(m.mesh);
        protoMeshes_.push_back(std::move(v));
    }
    for (const EmbreeInstanceDesc &i : ed.instances) instancePrototype_.push_back(i.prototype);
    const Timer bvh;
    geometry_ = std::make_unique<EmbreeScene>(ed, packetWidth_);
    bvhSeconds_ = bvh.Seconds();
    visibility_ = std::make_unique<EmbreeVisibility>(
        *geometry_, [this](const SurfaceHit &hit) { return ObjectIndex(hit); });
    sceneRadius_ = std::max(geometry_->BoundingRadius(), 1e-6f);
    // The floor of libdms's shadow-ray offsets (dms::RayOffset adds 2^-16 of each end point's
    // own coordinates): the float error of the scene's largest coordinate (a point near the
    // origin of a huge triangle carries its vertices' error), not 1e-4 of the scene's radius,
    // which skipped geometry ~0.1 from a small object in a large scene.
    const Bounds3f b = geometry_->Bounds();
    const float maxCoord = b.IsEmpty() ? 0.f : std::max(MaxAbsComponent(b.pMin), MaxAbsComponent(b.pMax));
    rayEpsilon_ = std::max(kPointErrorRel * maxCoord, std::numeric_limits<float>::min());
    visibility_->SetRayEpsilon(rayEpsilon_);
}

void HostScene::MakeTranslucentObjects(const EmbreeSceneDesc &ed) {
    // Spans last: translucentMeshes_ no longer reallocates.
    for (size_t i = 0; i < translucentMeshes_.size(); ++i) {
        const TranslucentMesh &t = translucentMeshes_[i];
        TranslucentObject o;
        o.mesh.positions = t.positions;
        o.mesh.indices = t.indices;
        o.mesh.normals = t.normals;
        const Material &m = t.instance < 0
            ? materials_.materials[ed.meshes[t.mesh].material]
            : materials_.materials[ed.prototypes[ed.instances[t.instance].prototype].meshes[t.mesh].material];
        o.medium = uint32_t(m.medium);
        objects_.push_back(o);
    }
}

int HostScene::ObjectIndex(const SurfaceHit &hit) const {
    if (hit.instance < 0) return hit.mesh < objectOfMesh_.size() ? objectOfMesh_[hit.mesh] : -1;
    if (size_t(hit.instance) >= objectOfInstance_.size()) return -1;
    const auto &v = objectOfInstance_[hit.instance];
    return hit.mesh < v.size() ? v[hit.mesh] : -1;
}

const TriangleMesh *HostScene::MeshOf(const SurfaceHit &hit) const {
    if (hit.instance < 0) return hit.mesh < topMeshes_.size() ? topMeshes_[hit.mesh].get() : nullptr;
    if (size_t(hit.instance) >= instancePrototype_.size()) return nullptr;
    const auto &v = protoMeshes_[instancePrototype_[size_t(hit.instance)]];
    return hit.mesh < v.size() ? v[hit.mesh].get() : nullptr;
}

TextureEvalContext HostScene::TextureContext(const SurfaceHit &hit) const {
    TextureEvalContext c;
    c.p = hit.p;
    c.n = hit.ns;
    const float b0 = 1 - hit.b1 - hit.b2;
    const TriangleMesh *m = MeshOf(hit);
    if (m && !m->uv.empty() && size_t(hit.primitive) * 3 + 2 < m->indices.size()) {
        const uint32_t *tri = &m->indices[size_t(hit.primitive) * 3];
        const auto &a = m->uv[tri[0]], &b = m->uv[tri[1]], &d = m->uv[tri[2]];
        c.uv = {b0 * a[0] + hit.b1 * b[0] + hit.b2 * d[0], b0 * a[1] + hit.b1 * b[1] + hit.b2 * d[1]};
    } else {
        // pbrt-v4's default parameterisation of a triangle without uv: (0,0), (1,0), (1,1).
        c.uv = {hit.b1 + hit.b2, hit.b2};
    }
    return c;
}

RGB HostScene::Reflectance(const SurfaceHit &hit) const {
    const Material &m = MaterialOf(hit);
    if (!m.reflectanceTexture) return m.reflectance;
    return m.Reflectance(TextureContext(hit));
}

uint32_t HostScene::CameraMedium(const SurfaceHit &hit) const {
    const Material &m = MaterialOf(hit);
    if (m.kind != MaterialKind::Subsurface || !m.reflectanceTexture || m.medium < 0 ||
        size_t(m.medium) >= materials_.mediumParameters.size() ||
        !HasSpatiallyVaryingMedium(materials_.mediumParameters[size_t(m.medium)]))
        return kObjectMedium;
    const QuantizedAlbedo q = QuantizeAlbedo(m.Reflectance(TextureContext(hit)));
    std::lock_guard<std::mutex> lock(spatial_->mutex);
    auto [it, added] = spatial_->index.emplace(std::make_pair(m.medium, q.key),
                                               uint32_t(materials_.media.size() + spatial_->requested.size()));
    if (added) spatial_->requested.emplace_back(m.medium, q.albedo);
    return it->second;
}

size_t HostScene::SpatialMediaCount() const {
    std::lock_guard<std::mutex> lock(spatial_->mutex);
    return spatial_->requested.size();
}

SceneInput HostScene::MakeSceneInput(std::span<const Vpl> vpls, std::span<const CameraSample> cs) const {
    {
        std::lock_guard<std::mutex> lock(spatial_->mutex);
        const size_t base = materials_.media.size(), have = media_.size() - base;
        const size_t want = spatial_->requested.size();
        if (want > have) {
            std::vector<std::optional<DiffusionProfile>> built(want - have);
            tbb::parallel_for(size_t(0), built.size(), [&](size_t i) {
                const auto &[medium, albedo] = spatial_->requested[have + i];
                built[i] = MediumFromAlbedo(materials_.mediumParameters[size_t(medium)], albedo);
            });
            for (auto &b : built) media_.push_back(std::move(*b));
        }
    }
    SceneInput in;
    in.objects = objects_;
    in.media = media_;
    in.lights = vpls;
    in.cameraSamples = cs;
    in.visibility = visibility_.get();
    in.frustum = &frustum_;
    in.sceneRadius = sceneRadius_;
    in.rayEpsilon = rayEpsilon_;
    return in;
}

}  // namespace dms::pbrt

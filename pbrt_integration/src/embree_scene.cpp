// Embree 3 scene: triangle geometries, one child scene per prototype, packet queries.
#include <dms_pbrt/embree_scene.h>

#include <embree3/rtcore.h>

#include <dms/light_samples.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

namespace dms::pbrt {

namespace {

/// A mesh as the hit decoder needs it, in its container's space.
struct MeshData {
    std::vector<Vec3f> p;
    std::vector<Vec3f> n;  ///< empty or per vertex, unit, in container space
    std::shared_ptr<const TriangleMesh> source;  ///< keeps the indices alive
    bool flip = false;  ///< ReverseOrientation xor the transform swapping handedness
    int32_t material = -1, areaLight = -1;
};

struct InstanceData {
    uint32_t prototype = 0;
    Transform renderFromInstance;
};

Vec3f AbsV(Vec3f v) { return Vec3f(std::abs(v.x), std::abs(v.y), std::abs(v.z)); }

Vec3f SafeNormalize(Vec3f v, Vec3f fallback) {
    float l2 = LengthSquared(v);
    return l2 > 0 && std::isfinite(l2) ? v / std::sqrt(l2) : fallback;
}

MeshData MakeMeshData(const EmbreeMeshDesc &d, const char *where) {
    if (!d.mesh) throw std::invalid_argument(std::string(where) + ": null mesh");
    const TriangleMesh &m = *d.mesh;
    if (m.indices.size() % 3 != 0)
        throw std::invalid_argument(std::string(where) + ": index count is not a multiple of 3");
    if (!m.n.empty() && m.n.size() != m.p.size())
        throw std::invalid_argument(std::string(where) + ": normal count differs from vertex count");
    for (uint32_t i : m.indices)
        if (i >= m.p.size())
            throw std::invalid_argument(std::string(where) + ": vertex index out of range");
    MeshData out;
    out.source = d.mesh;
    out.flip = d.reverseOrientation != d.renderFromObject.SwapsHandedness();
    out.material = d.material;
    out.areaLight = d.areaLight;
    out.p.reserve(m.p.size());
    for (Vec3f p : m.p) {
        Vec3f q = d.renderFromObject.ApplyPoint(p);
        if (!IsFinite(q)) throw std::invalid_argument(std::string(where) + ": non-finite vertex");
        out.p.push_back(q);
    }
    out.n.reserve(m.n.size());
    for (Vec3f n : m.n) {
        Vec3f q = SafeNormalize(d.renderFromObject.ApplyNormal(n), Vec3f(0, 0, 1));
        out.n.push_back(d.reverseOrientation ? -q : q);
    }
    return out;
}

// ---- packet helpers: the RTCRayN/RTCRayHitN structs share field names across widths ----------
template <int N> struct Packet;
template <> struct Packet<4> {
    using RayT = RTCRay4;
    using RayHitT = RTCRayHit4;
    static void Occ(const int *v, RTCScene s, RTCIntersectContext *c, RayT *r) { rtcOccluded4(v, s, c, r); }
    static void Isect(const int *v, RTCScene s, RTCIntersectContext *c, RayHitT *r) { rtcIntersect4(v, s, c, r); }
};
template <> struct Packet<8> {
    using RayT = RTCRay8;
    using RayHitT = RTCRayHit8;
    static void Occ(const int *v, RTCScene s, RTCIntersectContext *c, RayT *r) { rtcOccluded8(v, s, c, r); }
    static void Isect(const int *v, RTCScene s, RTCIntersectContext *c, RayHitT *r) { rtcIntersect8(v, s, c, r); }
};
template <> struct Packet<16> {
    using RayT = RTCRay16;
    using RayHitT = RTCRayHit16;
    static void Occ(const int *v, RTCScene s, RTCIntersectContext *c, RayT *r) { rtcOccluded16(v, s, c, r); }
    static void Isect(const int *v, RTCScene s, RTCIntersectContext *c, RayHitT *r) { rtcIntersect16(v, s, c, r); }
};

bool Traceable(const Ray &r) { return r.tMax > r.tMin; }

template <typename RayT>
void FillPacketRay(RayT &pr, int i, const Ray &r) {
    pr.org_x[i] = r.o.x; pr.org_y[i] = r.o.y; pr.org_z[i] = r.o.z;
    pr.dir_x[i] = r.d.x; pr.dir_y[i] = r.d.y; pr.dir_z[i] = r.d.z;
    pr.tnear[i] = std::max(r.tMin, 0.f);
    pr.tfar[i] = r.tMax;
    pr.time[i] = 0;
    pr.mask[i] = 0xFFFFFFFFu;
    pr.id[i] = 0;
    pr.flags[i] = 0;
}

void FillRay1(RTCRay &pr, const Ray &r) {
    pr.org_x = r.o.x; pr.org_y = r.o.y; pr.org_z = r.o.z;
    pr.dir_x = r.d.x; pr.dir_y = r.d.y; pr.dir_z = r.d.z;
    pr.tnear = std::max(r.tMin, 0.f);
    pr.tfar = r.tMax;
    pr.time = 0;
    pr.mask = 0xFFFFFFFFu;
    pr.id = 0;
    pr.flags = 0;
}

void ErrorCallback(void *user, RTCError code, const char *str);

}  // namespace

struct EmbreeScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<RTCScene> children;
    std::vector<MeshData> meshes;
    std::vector<std::vector<MeshData>> protoMeshes;
    std::vector<InstanceData> instances;
    Bounds3f bounds;
    int64_t triangles = 0;
    int width = 1;
    std::mutex errorMutex;
    std::string lastError;

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        for (RTCScene c : children) rtcReleaseScene(c);
        if (device) rtcReleaseDevice(device);
    }

    void Check(const char *what) {
        RTCError e = rtcGetDeviceError(device);
        if (e == RTC_ERROR_NONE) return;
        std::lock_guard<std::mutex> lock(errorMutex);
        throw std::runtime_error(std::string("Embree error during ") + what + ": " +
                                 (lastError.empty() ? std::to_string(int(e)) : lastError));
    }

    /// Adds a triangle geometry with id `id` to `s` (nothing for an empty mesh).
    void AddMesh(RTCScene s, const MeshData &m, unsigned id) {
        size_t nt = m.source->indices.size() / 3;
        if (nt == 0 || m.p.empty()) return;
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        Check("rtcNewGeometry");
        auto *v = static_cast<float *>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.p.size()));
        auto *idx = static_cast<unsigned *>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
        if (!v || !idx) {
            rtcReleaseGeometry(g);
            Check("rtcSetNewGeometryBuffer");
            throw std::runtime_error("Embree: could not allocate geometry buffers");
        }
        for (size_t i = 0; i < m.p.size(); ++i) {
            v[3 * i] = m.p[i].x; v[3 * i + 1] = m.p[i].y; v[3 * i + 2] = m.p[i].z;
        }
        for (size_t i = 0; i < 3 * nt; ++i) idx[i] = m.source->indices[i];
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(s, g, id);
        rtcReleaseGeometry(g);
        Check("adding a triangle mesh");
    }

    const MeshData &Mesh(int32_t instance, uint32_t mesh) const {
        return instance < 0 ? meshes[mesh] : protoMeshes[instances[instance].prototype][mesh];
    }

    void DecodeHit(float t, unsigned geomID, unsigned instID, unsigned primID, float u, float v,
                   SurfaceHit *hit) const {
        hit->t = t;
        hit->b1 = u;
        hit->b2 = v;
        hit->primitive = primID;
        if (instID != RTC_INVALID_GEOMETRY_ID) {
            hit->instance = int32_t(instID - meshes.size());
            hit->mesh = geomID;
        } else {
            hit->instance = -1;
            hit->mesh = geomID;
        }
        const MeshData &m = Mesh(hit->instance, hit->mesh);
        hit->material = m.material;
        hit->areaLight = m.areaLight;
        const uint32_t *tri = &m.source->indices[3 * size_t(primID)];
        Vec3f p0 = m.p[tri[0]], p1 = m.p[tri[1]], p2 = m.p[tri[2]];
        float b0 = 1 - u - v;
        Vec3f p = p0 * b0 + p1 * u + p2 * v;
        // The rounding of p scales with what it was summed from (a point near the origin of a
        // huge triangle carries the vertices' error), then with the instance transform's.
        const Vec3f mag = AbsV(p0) * std::abs(b0) + AbsV(p1) * std::abs(u) + AbsV(p2) * std::abs(v);
        float err = kPointErrorRel * MaxAbsComponent(mag);
        Vec3f ng = Cross(p1 - p0, p2 - p0);
        if (m.flip) ng = -ng;
        Vec3f ns;
        bool hasN = !m.n.empty();
        if (hasN) ns = m.n[tri[0]] * b0 + m.n[tri[1]] * u + m.n[tri[2]] * v;
        if (hit->instance >= 0) {
            const Transform &x = instances[hit->instance].renderFromInstance;
            const double(&mx)[4][4] = x.Matrix();
            double lin = 0, tr = 0;
            for (int r = 0; r < 3; ++r) {
                lin = std::max(lin, std::abs(mx[r][0]) + std::abs(mx[r][1]) + std::abs(mx[r][2]));
                tr = std::max(tr, std::abs(mx[r][3]));
            }
            err = float(lin * err + kPointErrorRel * (lin * MaxAbsComponent(mag) + tr));
            p = x.ApplyPoint(p);
            ng = x.ApplyNormal(ng);
            if (hasN) ns = x.ApplyNormal(ns);
        }
        hit->p = p;
        hit->pError = std::max(err, kPointErrorRel * MaxAbsComponent(p));
        hit->ng = SafeNormalize(ng, Vec3f(0, 0, 1));
        if (hasN) {
            hit->ns = SafeNormalize(ns, hit->ng);
            if (Dot(hit->ng, hit->ns) < 0) hit->ng = -hit->ng;
        } else {
            hit->ns = hit->ng;
        }
    }
};

namespace {
void ErrorCallback(void *user, RTCError, const char *str) {
    auto *impl = static_cast<EmbreeScene::Impl *>(user);
    std::lock_guard<std::mutex> lock(impl->errorMutex);
    impl->lastError = str ? str : "unknown";
}
}  // namespace

EmbreeScene::EmbreeScene(const EmbreeSceneDesc &desc, int packetWidth) : impl_(new Impl) {
    Impl &im = *impl_;
    im.device = rtcNewDevice(nullptr);
    if (!im.device)
        throw std::runtime_error("Embree: rtcNewDevice failed (error " +
                                 std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(im.device, ErrorCallback, &im);

    if (packetWidth == 0) {
        if (rtcGetDeviceProperty(im.device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) im.width = 16;
        else if (rtcGetDeviceProperty(im.device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)) im.width = 8;
        else if (rtcGetDeviceProperty(im.device, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED)) im.width = 4;
        else im.width = 1;
    } else if (packetWidth == 1 || packetWidth == 4 || packetWidth == 8 || packetWidth == 16) {
        im.width = packetWidth;
    } else {
        throw std::invalid_argument("EmbreeScene: packet width must be 0, 1, 4, 8 or 16");
    }

    for (size_t i = 0; i < desc.meshes.size(); ++i) im.meshes.push_back(MakeMeshData(desc.meshes[i], "mesh"));
    for (const EmbreePrototype &pr : desc.prototypes) {
        std::vector<MeshData> ms;
        for (const EmbreeMeshDesc &d : pr.meshes) ms.push_back(MakeMeshData(d, "instance mesh"));
        im.protoMeshes.push_back(std::move(ms));
    }
    for (const EmbreeInstanceDesc &in : desc.instances) {
        if (in.prototype >= desc.prototypes.size())
            throw std::invalid_argument("EmbreeScene: instance of an unknown prototype");
        im.instances.push_back({in.prototype, in.renderFromInstance});
    }

    im.scene = rtcNewScene(im.device);
    rtcSetSceneFlags(im.scene, RTC_SCENE_FLAG_ROBUST);
    im.Check("rtcNewScene");
    for (size_t i = 0; i < im.meshes.size(); ++i) {
        im.AddMesh(im.scene, im.meshes[i], unsigned(i));
        for (Vec3f p : im.meshes[i].p) im.bounds.Extend(p);
        im.triangles += int64_t(im.meshes[i].source->indices.size() / 3);
    }
    std::vector<Bounds3f> protoBounds(im.protoMeshes.size());
    std::vector<int64_t> protoTris(im.protoMeshes.size(), 0);
    for (size_t k = 0; k < im.protoMeshes.size(); ++k) {
        RTCScene child = rtcNewScene(im.device);
        im.children.push_back(child);
        rtcSetSceneFlags(child, RTC_SCENE_FLAG_ROBUST);
        for (size_t i = 0; i < im.protoMeshes[k].size(); ++i) {
            const MeshData &m = im.protoMeshes[k][i];
            im.AddMesh(child, m, unsigned(i));
            for (Vec3f p : m.p) protoBounds[k].Extend(p);
            protoTris[k] += int64_t(m.source->indices.size() / 3);
        }
        rtcCommitScene(child);
        im.Check("building an instance's BVH");
    }
    for (size_t j = 0; j < im.instances.size(); ++j) {
        const InstanceData &in = im.instances[j];
        if (protoBounds[in.prototype].IsEmpty()) continue;
        RTCGeometry g = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, im.children[in.prototype]);
        rtcSetGeometryTimeStepCount(g, 1);
        const double(&m)[4][4] = in.renderFromInstance.Matrix();
        float xfm[12];
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 3; ++r) xfm[3 * c + r] = float(m[r][c]);
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(im.scene, g, unsigned(im.meshes.size() + j));
        rtcReleaseGeometry(g);
        im.Check("adding an instance");
        im.bounds.Extend(in.renderFromInstance.ApplyBounds(protoBounds[in.prototype]));
        im.triangles += protoTris[in.prototype];
    }
    rtcCommitScene(im.scene);
    im.Check("building the BVH");
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene &&) noexcept = default;
EmbreeScene &EmbreeScene::operator=(EmbreeScene &&) noexcept = default;

bool EmbreeScene::Intersect(const Ray &ray, SurfaceHit *hit) const {
    if (!Traceable(ray)) return false;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    FillRay1(rh.ray, ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    impl_->DecodeHit(rh.ray.tfar, rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.hit.u,
                     rh.hit.v, hit);
    return true;
}

namespace {
template <int N>
void IntersectPackets(const EmbreeScene::Impl &im, std::span<const Ray> rays,
                      std::span<SurfaceHit> hits, std::span<uint8_t> found) {
    using P = Packet<N>;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t base = 0; base < rays.size(); base += N) {
        alignas(64) int valid[N];
        alignas(64) typename P::RayHitT rh;
        bool any = false;
        for (int i = 0; i < N; ++i) {
            size_t k = base + i;
            bool ok = k < rays.size() && Traceable(rays[k]);
            valid[i] = ok ? -1 : 0;
            FillPacketRay(rh.ray, i, ok ? rays[k] : Ray{});
            rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
            any |= ok;
        }
        if (any) P::Isect(valid, im.scene, &ctx, &rh);
        for (int i = 0; i < N && base + i < rays.size(); ++i) {
            size_t k = base + i;
            found[k] = valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
            if (found[k])
                im.DecodeHit(rh.ray.tfar[i], rh.hit.geomID[i], rh.hit.instID[0][i],
                             rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], &hits[k]);
        }
    }
}

template <int N>
void OccludedPackets(RTCScene scene, std::span<const Ray> rays, std::span<uint8_t> occluded) {
    using P = Packet<N>;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t base = 0; base < rays.size(); base += N) {
        alignas(64) int valid[N];
        alignas(64) typename P::RayT r;
        bool any = false;
        for (int i = 0; i < N; ++i) {
            size_t k = base + i;
            bool ok = k < rays.size() && Traceable(rays[k]);
            valid[i] = ok ? -1 : 0;
            FillPacketRay(r, i, ok ? rays[k] : Ray{});
            any |= ok;
        }
        if (any) P::Occ(valid, scene, &ctx, &r);
        for (int i = 0; i < N && base + i < rays.size(); ++i)
            occluded[base + i] = valid[i] && r.tfar[i] < 0 ? 1 : 0;
    }
}
}  // namespace

void EmbreeScene::Intersect(std::span<const Ray> rays, std::span<SurfaceHit> hits,
                            std::span<uint8_t> found) const {
    if (hits.size() != rays.size() || found.size() != rays.size())
        throw std::invalid_argument("EmbreeScene::Intersect: span sizes differ");
    switch (impl_->width) {
    case 16: IntersectPackets<16>(*impl_, rays, hits, found); return;
    case 8: IntersectPackets<8>(*impl_, rays, hits, found); return;
    case 4: IntersectPackets<4>(*impl_, rays, hits, found); return;
    default:
        for (size_t i = 0; i < rays.size(); ++i) found[i] = Intersect(rays[i], &hits[i]);
    }
}

bool EmbreeScene::Occluded(const Ray &ray) const {
    if (!Traceable(ray)) return false;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    FillRay1(r, ray);
    rtcOccluded1(impl_->scene, &ctx, &r);
    return r.tfar < 0;
}

void EmbreeScene::Occluded(std::span<const Ray> rays, std::span<uint8_t> occluded) const {
    size_t n = std::min(rays.size(), occluded.size());
    rays = rays.first(n);
    switch (impl_->width) {
    case 16: OccludedPackets<16>(impl_->scene, rays, occluded); return;
    case 8: OccludedPackets<8>(impl_->scene, rays, occluded); return;
    case 4: OccludedPackets<4>(impl_->scene, rays, occluded); return;
    default:
        for (size_t i = 0; i < n; ++i) occluded[i] = Occluded(rays[i]) ? 1 : 0;
    }
}

Bounds3f EmbreeScene::Bounds() const { return impl_->bounds; }
Vec3f EmbreeScene::BoundingCenter() const {
    return impl_->bounds.IsEmpty() ? Vec3f() : impl_->bounds.Centroid();
}
float EmbreeScene::BoundingRadius() const {
    return impl_->bounds.IsEmpty() ? 0.f : 0.5f * Length(impl_->bounds.Diagonal());
}
int64_t EmbreeScene::TriangleCount() const { return impl_->triangles; }
PacketWidth EmbreeScene::Packets() const { return PacketWidth(impl_->width); }

void EmbreeVisibility::Occluded(std::span<const ShadowRay> rays,
                                std::span<uint8_t> occluded) const {
    scene_->Occluded(rays, occluded);
    count_.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
}

void EmbreeVisibility::Exit(std::span<const ExitRay> rays, std::span<ExitHit> out) const {
    const size_t n = std::min(rays.size(), out.size());
    for (size_t i = 0; i < n; ++i) out[i] = ExitHit{};
    if (!objectOf_ || n == 0) return;
    constexpr size_t kBatch = 256;
    std::vector<Ray> r;
    std::vector<SurfaceHit> h;
    std::vector<uint8_t> found, occ;
    std::vector<size_t> which;
    int64_t traced = 0;
    for (size_t b0 = 0; b0 < n; b0 += kBatch) {
        const size_t b1 = std::min(n, b0 + kBatch);
        r.clear();
        for (size_t i = b0; i < b1; ++i) {
            const ExitRay &e = rays[i];
            r.push_back(Ray{e.o, e.d, std::max(e.tMin, 0.f), std::numeric_limits<float>::infinity()});
        }
        h.assign(r.size(), SurfaceHit{});
        found.assign(r.size(), 0);
        scene_->Intersect(r, h, found);
        traced += int64_t(r.size());
        // Occlusion beyond the exits that need it.
        r.clear();
        which.clear();
        for (size_t i = b0; i < b1; ++i) {
            const size_t k = i - b0;
            if (!found[k]) continue;
            const ExitRay &e = rays[i];
            ExitHit &o = out[i];
            o.t = h[k].t;
            o.exited = objectOf_(h[k]) == int(e.object) ? 1 : 0;
            if (!o.exited) continue;
            o.n = Dot(h[k].ns, e.d) < 0 ? -h[k].ns : h[k].ns;
            if (!(e.occlusionEnd > o.t)) continue;
            // From the exit point lifted off the boundary by its own error bound (not by a
            // length of the scene's size, which skipped occluders near small objects), to the
            // light less the same offsets as dms::VplIrradiance's shadow rays.
            float tMax = e.occlusionEnd;
            if (std::isfinite(tMax)) {
                const float len = e.occlusionEnd - o.t;
                tMax = len * (1.f - 1e-4f) - RayOffset(e.o + e.d * e.occlusionEnd, rayEpsilon_);
            }
            if (!(tMax > 0)) continue;
            r.push_back(Ray{OffsetRayOrigin(h[k].p, h[k].pError, h[k].ng, e.d), e.d, 0.f, tMax});
            which.push_back(i);
        }
        if (!r.empty()) {
            occ.assign(r.size(), 0);
            scene_->Occluded(r, occ);
            traced += int64_t(r.size());
            for (size_t k = 0; k < which.size(); ++k) out[which[k]].occluded = occ[k];
        }
    }
    count_.fetch_add(traced, std::memory_order_relaxed);
}

}  // namespace dms::pbrt

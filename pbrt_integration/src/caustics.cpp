// The caustic photon map: photon tracing through translucent boundaries, kd-tree, estimate
// (caustics.h).
#include <dms_pbrt/caustics.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>
#include <boost/iterator/zip_iterator.hpp>
#include <boost/tuple/tuple.hpp>
#include <tbb/parallel_for.h>

#include <dms/diffusion/fresnel.h>
#include <dms/util/timer.h>
#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/sampling.h>

#include "host_rng.h"

namespace dms::pbrt {

namespace {
// The photons' kd-tree: CGAL's, as libdms's camera-cluster kNN (methods/ls_pass.cpp).
using Kernel = CGAL::Simple_cartesian<double>;
using Point3 = Kernel::Point_3;
using PointAndIndex = boost::tuple<Point3, uint32_t>;
using BaseTraits = CGAL::Search_traits_3<Kernel>;
using Traits = CGAL::Search_traits_adapter<PointAndIndex, CGAL::Nth_of_tuple_property_map<0, PointAndIndex>,
                                           BaseTraits>;
using KnnSearch = CGAL::Orthogonal_k_neighbor_search<Traits>;
using KnnDistance = KnnSearch::Distance;
}  // namespace

struct CausticTree {
    template <typename It>
    CausticTree(It begin, It end) : tree(begin, end) {}
    KnnSearch::Tree tree;
};

namespace {
using detail::HostRng;
using detail::RngStream;
constexpr float kPi = std::numbers::pi_v<float>;

float MaxComp(RGB c) { return std::max({c.r, c.g, c.b}); }

struct Sphere {
    Vec3f c;
    float r = 0;
};

/// The bounding spheres of the translucent objects (box centre, half diagonal).
std::vector<Sphere> ObjectSpheres(const HostScene &scene) {
    std::vector<Sphere> out;
    for (const TranslucentObject &o : scene.Objects()) {
        if (o.mesh.positions.empty()) continue;
        Vec3f lo = o.mesh.positions[0], hi = lo;
        for (Vec3f p : o.mesh.positions) {
            lo = Vec3f(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
            hi = Vec3f(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
        }
        Sphere s;
        s.c = (lo + hi) * 0.5f;
        s.r = Length(hi - lo) * 0.5f * 1.001f + 1e-6f * MaxAbsComponent(hi);
        out.push_back(s);
    }
    return out;
}

/// Directions from a point towards the spheres: a mixture of uniform cones (uniform sphere for
/// a sphere containing the point), weights proportional to the solid angles.
struct ConeMixture {
    std::vector<float> cosMax;  ///< per sphere; -1: contains the point
    std::vector<Vec3f> axis;
    std::vector<float> w;       ///< mixture weights (sum 1)
    bool Init(const std::vector<Sphere> &s, Vec3f p) {
        cosMax.resize(s.size());
        axis.resize(s.size());
        w.resize(s.size());
        float sum = 0;
        for (size_t k = 0; k < s.size(); ++k) {
            Vec3f d = s[k].c - p;
            float d2 = LengthSquared(d);
            if (d2 <= s[k].r * s[k].r) {
                cosMax[k] = -1;
                axis[k] = Vec3f(0, 0, 1);
            } else {
                float dist = std::sqrt(d2);
                axis[k] = d / dist;
                float sin2 = s[k].r * s[k].r / d2;
                cosMax[k] = std::sqrt(std::max(0.f, 1 - sin2));
            }
            w[k] = 2 * kPi * (1 - cosMax[k]);
            sum += w[k];
        }
        if (!(sum > 0)) return false;
        for (float &x : w) x /= sum;
        return true;
    }
    Vec3f Sample(Rng &rng) const {
        float pmf = 0;
        int k = SampleDiscrete(w, rng.UniformFloat(), &pmf);
        float u0 = rng.UniformFloat(), u1 = rng.UniformFloat();
        if (cosMax[size_t(k)] <= -1) return SampleUniformSphere(u0, u1);
        return FrameToWorld(SampleUniformCone(u0, u1, cosMax[size_t(k)]), axis[size_t(k)]);
    }
    float Pdf(Vec3f d) const {
        float pdf = 0;
        for (size_t k = 0; k < w.size(); ++k)
            if (cosMax[k] <= -1) pdf += w[k] / (4 * kPi);
            else if (Dot(d, axis[k]) >= cosMax[k]) pdf += w[k] * UniformConePdf(cosMax[k]);
        return pdf;
    }
};

/// A photon of a directional light (distant, or an infinite light's sampled direction w towards
/// the light): a point on one sphere's projected disk (chosen by disk area), outside the scene;
/// weight area / mixture density.
bool DirectionalPhoton(const std::vector<Sphere> &s, Vec3f w, Vec3f center, float radius, Rng &rng, Ray *ray,
                       float *area) {
    std::vector<float> a(s.size());
    float sum = 0;
    for (size_t k = 0; k < s.size(); ++k) sum += a[k] = kPi * s[k].r * s[k].r;
    if (!(sum > 0)) return false;
    float pmf = 0;
    int k = SampleDiscrete(a, rng.UniformFloat(), &pmf);
    Vec3f u, v;
    CoordinateFrame(w, &u, &v);
    std::array<float, 2> d = SampleUniformDiskConcentric(rng.UniformFloat(), rng.UniformFloat());
    Vec3f q = s[size_t(k)].c + (u * d[0] + v * d[1]) * s[size_t(k)].r;  // on the line
    float density = 0;
    for (size_t j = 0; j < s.size(); ++j) {
        Vec3f e = q - s[j].c;
        e = e - w * Dot(e, w);
        if (LengthSquared(e) <= s[j].r * s[j].r) density += a[j] / (sum * a[j]);
    }
    if (!(density > 0)) return false;
    // Start on the plane through the scene's bounding sphere's far side along w.
    float along = Dot(center - q, w) + 2 * radius;
    *ray = Ray{q + w * along, -w, 0.f, INFINITY};
    *area = 1 / density;
    return true;
}

struct Emitted {
    Ray ray;
    RGB alpha;
    bool valid = false;
};

Emitted EmitTargeted(const HostScene &scene, const std::vector<float> &lum, const std::vector<Sphere> &spheres,
                     Rng &rng) {
    Emitted e;
    const LightSet &L = scene.Lights();
    float pmf = 0;
    int ki = SampleDiscrete(lum, rng.UniformFloat(), &pmf);
    if (ki < 0 || !(pmf > 0)) return e;
    size_t i = size_t(ki);
    ConeMixture mix;
    auto fromPoint = [&](Vec3f p, float pError, Vec3f n, bool offset) -> float {
        if (!mix.Init(spheres, p)) return 0;
        Vec3f w = mix.Sample(rng);
        float pdf = mix.Pdf(w);
        if (!(pdf > 0)) return 0;
        e.ray = Ray{offset ? OffsetRayOrigin(p, pError, n, w) : p, w, 0.f, INFINITY};
        return pdf;
    };
    if (i < L.points.size()) {
        const PointLight &l = L.points[i];
        float pdf = fromPoint(l.p, 0, Vec3f(0, 0, 1), false);
        if (!(pdf > 0)) return e;
        e.alpha = l.I / (pdf * pmf);
    } else if ((i -= L.points.size()) < L.spots.size()) {
        const SpotLight &l = L.spots[i];
        float pdf = fromPoint(l.p, 0, Vec3f(0, 0, 1), false);
        if (!(pdf > 0)) return e;
        e.alpha = l.Intensity(e.ray.d) / (pdf * pmf);
    } else if ((i -= L.spots.size()) < L.distant.size()) {
        const DistantLight &l = L.distant[i];
        float area = 0;
        if (!DirectionalPhoton(spheres, l.w, scene.SceneCenter(), scene.SceneRadius(), rng, &e.ray, &area))
            return e;
        e.alpha = l.E * (area / pmf);
    } else if ((i -= L.distant.size()) < L.infinite.size()) {
        const InfiniteLight &l = L.infinite[i];
        float pdf = 0;
        Vec3f w = l.Sample(rng.UniformFloat(), rng.UniformFloat(), &pdf);
        if (!(pdf > 0)) return e;
        float area = 0;
        if (!DirectionalPhoton(spheres, w, scene.SceneCenter(), scene.SceneRadius(), rng, &e.ray, &area))
            return e;
        e.alpha = l.Le(w) * (area / (pdf * pmf));
    } else {
        i -= L.infinite.size();
        const DiffuseAreaLight &l = L.areas[i];
        const EmitterTriangle &t = l.triangles[size_t(l.SampleTriangle(rng.UniformFloat()))];
        std::array<float, 3> b = SampleUniformTriangle(rng.UniformFloat(), rng.UniformFloat());
        Vec3f p = t.p0 * b[0] + t.p1 * b[1] + t.p2 * b[2];
        const float pError = kPointErrorRel * std::max({MaxAbsComponent(t.p0), MaxAbsComponent(t.p1),
                                                        MaxAbsComponent(t.p2)});
        float pdf = fromPoint(p, pError, t.n, true);
        if (!(pdf > 0)) return e;
        float c = Dot(t.n, e.ray.d);
        if (!l.twoSided && !(c > 0)) return e;
        // Le |cos| / (pdf_area pdf_dir p_light), pdf_area = 1 / area (triangles by area).
        e.alpha = l.L * (std::abs(c) * l.area / (pdf * pmf));
    }
    e.valid = !IsBlack(e.alpha) && IsFinite(e.alpha);
    return e;
}

/// One branch of a photon: a ray outside every object (or inside `obj` when inside >= 0).
struct Branch {
    Ray ray;
    RGB alpha;
    int specular = 0;
    int inside = -1;     ///< object index the ray travels in, or -1
    Vec3f entry;         ///< where it entered (inside >= 0)
};

Vec3f Reflect(Vec3f d, Vec3f n) { return d - n * (2 * Dot(d, n)); }

/// Traces one emitted photon with its branches; appends stored photons (unnormalised flux).
void TracePhoton(const HostScene &scene, const CausticOptions &o, const Emitted &em, Rng &rng,
                 std::vector<CausticPhoton> *out) {
    const float alpha0 = MaxComp(em.alpha);
    constexpr float kRoulette = 0.01f;
    std::vector<Branch> stack;
    stack.push_back(Branch{em.ray, em.alpha, 0, -1, Vec3f()});
    int guard = 0;
    while (!stack.empty() && guard++ < 64) {
        Branch b = stack.back();
        stack.pop_back();
        // Russian roulette on the branch's weight relative to the photon's.
        float ratio = MaxComp(b.alpha) / alpha0;
        if (!(ratio > 0)) continue;
        if (ratio < kRoulette) {
            float q = ratio / kRoulette;
            if (!(rng.UniformFloat() < q)) continue;
            b.alpha = b.alpha / q;
        }
        SurfaceHit hit;
        if (!scene.Geometry().Intersect(b.ray, &hit)) continue;
        const Material &m = scene.MaterialOf(hit);
        if (b.inside >= 0) {
            // Inside a translucent object: its far side, the unscattered transmittance.
            if (scene.ObjectIndex(hit) != b.inside || m.kind != MaterialKind::Subsurface) continue;
            const DiffusionProfile &prof = scene.Media()[size_t(m.medium)];
            const ScatteringCoefficients *sc = prof.Scattering();
            if (!sc) continue;
            const RGB st = sc->SigmaT();
            const float T = Length(hit.p - b.entry);
            RGB tr;
            for (int c = 0; c < 3; ++c) tr[c] = std::exp(-st[c] * T);
            b.alpha = b.alpha * tr;
            const float eta = prof.Eta();
            const Vec3f nOut = Dot(hit.ns, b.ray.d) > 0 ? hit.ns : -hit.ns;  // outward
            const float cosIn = std::min(Dot(nOut, b.ray.d), 1.f);
            if (!(cosIn > 0)) continue;
            const float Fr = float(FrDielectric(double(cosIn), 1.0 / double(eta)));
            if (b.specular + 1 > o.maxSpecular) continue;
            // Internal reflection (stays inside, from the reflection point).
            if (Fr > 0) {
                Vec3f d = Normalize(Reflect(b.ray.d, nOut));
                Vec3f ngIn = Dot(hit.ng, d) > 0 ? hit.ng : -hit.ng;
                stack.push_back(Branch{Ray{OffsetRayOrigin(hit.p, hit.pError, ngIn, d), d, 0.f, INFINITY},
                                       b.alpha * Fr, b.specular + 1, b.inside, hit.p});
            }
            const float sin2Out = eta * eta * (1 - cosIn * cosIn);
            if (Fr < 1 && sin2Out < 1) {
                const float cosOut = std::sqrt(1 - sin2Out);
                const Vec3f d = Normalize(b.ray.d * eta + nOut * (cosOut - eta * cosIn));
                const Vec3f ng = Dot(hit.ng, d) > 0 ? hit.ng : -hit.ng;
                stack.push_back(Branch{Ray{OffsetRayOrigin(hit.p, hit.pError, ng, d), d, 0.f, INFINITY},
                                       b.alpha * (1 - Fr), b.specular + 1, -1, Vec3f()});
            }
            continue;
        }
        if (m.kind == MaterialKind::Diffuse) {
            if (b.specular == 0) continue;  // direct light: the VPLs'
            RGB rho = scene.Reflectance(hit);
            if (IsBlack(rho)) continue;
            Vec3f n = Dot(hit.ng, b.ray.d) > 0 ? -hit.ng : hit.ng;
            out->push_back(CausticPhoton{hit.p, n, b.alpha});
            continue;
        }
        if (m.kind != MaterialKind::Subsurface) continue;
        const int obj = scene.ObjectIndex(hit);
        if (obj < 0 || b.specular + 1 > o.maxSpecular) continue;
        const DiffusionProfile &prof = scene.Media()[size_t(m.medium)];
        const float eta = prof.Eta();
        const Vec3f wo = -b.ray.d;
        const Vec3f n = Dot(hit.ns, wo) > 0 ? hit.ns : -hit.ns;  // arrival side
        const float cosO = std::min(Dot(n, wo), 1.f);
        if (!(cosO > 0)) continue;
        const float F = float(FrDielectric(double(cosO), double(eta)));
        const Vec3f r = Normalize(Reflect(b.ray.d, n));
        const Vec3f ngR = Dot(hit.ng, r) > 0 ? hit.ng : -hit.ng;
        if (F > 0 && Dot(Dot(hit.ng, wo) > 0 ? hit.ng : -hit.ng, r) > 0)
            stack.push_back(Branch{Ray{OffsetRayOrigin(hit.p, hit.pError, ngR, r), r, 0.f, INFINITY},
                                   b.alpha * F, b.specular + 1, -1, Vec3f()});
        if (F < 1 && prof.Scattering()) {
            const float sin2 = (1 - cosO * cosO) / (eta * eta);
            if (sin2 < 1) {
                const float cosT = std::sqrt(1 - sin2);
                const Vec3f d = Normalize(-wo / eta + n * (cosO / eta - cosT));
                const Vec3f ngIn = Dot(hit.ng, wo) > 0 ? -hit.ng : hit.ng;
                stack.push_back(Branch{Ray{OffsetRayOrigin(hit.p, hit.pError, ngIn, d), d, 0.f, INFINITY},
                                       b.alpha * (1 - F), b.specular + 1, obj, hit.p});
            }
        }
    }
}

}  // namespace

bool CausticOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (photons < -1 || photons > 100'000'000) return fail("causticphotons must be -1 (auto) or in [0, 1e8]");
    if (knn < 1 || knn > 4096) return fail("causticknn must be in [1, 4096]");
    if (!(maxRadius > 0) || !(maxRadius <= 1)) return fail("causticradius must be in (0, 1]");
    if (maxSpecular < 1 || maxSpecular > 64) return fail("the caustic specular depth must be in [1, 64]");
    return true;
}

CausticOptions CausticOptionsFromParameters(const ParameterDictionary &pd) {
    CausticOptions o;
    o.enabled = pd.GetOneBool("caustics", o.enabled);
    o.photons = pd.GetIntInRange("causticphotons", o.photons, -1, 100'000'000);
    o.knn = pd.GetIntInRange("causticknn", o.knn, 1, 4096);
    o.maxRadius = pd.GetFloatInRange("causticradius", o.maxRadius, 1e-6f, 1.f);
    return o;
}

CausticMap::CausticMap(std::vector<CausticPhoton> photons, int knn, float maxRadius)
    : photons_(std::move(photons)), knn_(knn), maxRadius_(maxRadius) {
    for (const CausticPhoton &p : photons_) storedPower += p.flux;
    BuildTree();
}

CausticMap CausticMap::Build(const HostScene &scene, const CausticOptions &o) {
    std::string why;
    if (!o.IsValid(&why)) throw std::invalid_argument("CausticOptions: " + why);
    const Timer timer;
    CausticMap map;
    map.knn_ = o.knn;
    map.maxRadius_ = o.maxRadius * scene.SceneRadius();
    const int64_t pixels = int64_t(scene.GetFilm().FullWidth()) * scene.GetFilm().FullHeight();
    const int64_t target = o.photons >= 0 ? o.photons : std::clamp<int64_t>(4 * pixels, 5000, 100000);
    if (!o.enabled || target == 0 || scene.Objects().empty()) return map;
    const std::vector<Sphere> spheres = ObjectSpheres(scene);
    if (spheres.empty()) return map;
    const LightSet &L = scene.Lights();
    const float r = scene.SceneRadius();
    std::vector<float> lum;
    for (const auto &l : L.points) lum.push_back(Luminance(l.Power()));
    for (const auto &l : L.spots) lum.push_back(Luminance(l.Power()));
    for (const auto &l : L.distant) lum.push_back(Luminance(l.Power(r)));
    for (const auto &l : L.infinite) lum.push_back(Luminance(l.Power(r)));
    for (const auto &l : L.areas) lum.push_back(Luminance(l.Power()));
    double total = 0;
    for (float x : lum) total += x;
    if (!(total > 0)) return map;
    // Batches of paths in a fixed order until the target is stored (or 4x as many paths + 10000:
    // objects whose mirror images mostly miss every diffuse surface store few photons).
    const int64_t batch = 4096;
    const int64_t maxPaths = 4 * target + 10000;
    std::vector<CausticPhoton> photons;
    int64_t paths = 0;
    while (int64_t(photons.size()) < target && paths < maxPaths) {
        std::vector<std::vector<CausticPhoton>> per(static_cast<size_t>(batch));
        tbb::parallel_for(int64_t(0), batch, [&](int64_t k) {
            Rng rng = HostRng(o.seed, RngStream::CausticPhoton, uint64_t(paths + k));
            Emitted e = EmitTargeted(scene, lum, spheres, rng);
            if (e.valid) TracePhoton(scene, o, e, rng, &per[size_t(k)]);
        });
        for (int64_t k = 0; k < batch && int64_t(photons.size()) < target && paths < maxPaths; ++k) {
            photons.insert(photons.end(), per[size_t(k)].begin(), per[size_t(k)].end());
            ++paths;
        }
    }
    for (CausticPhoton &p : photons) {
        p.flux = p.flux / float(paths);
        map.storedPower += p.flux;
    }
    map.photons_ = std::move(photons);
    map.paths = paths;
    map.BuildTree();
    map.seconds = timer.Seconds();
    return map;
}

void CausticMap::BuildTree() {
    if (photons_.empty()) return;
    std::vector<Point3> pts;
    std::vector<uint32_t> ids;
    pts.reserve(photons_.size());
    ids.reserve(photons_.size());
    for (size_t i = 0; i < photons_.size(); ++i) {
        pts.emplace_back(photons_[i].p.x, photons_[i].p.y, photons_[i].p.z);
        ids.push_back(uint32_t(i));
    }
    auto t = std::make_shared<CausticTree>(boost::make_zip_iterator(boost::make_tuple(pts.begin(), ids.begin())),
                                           boost::make_zip_iterator(boost::make_tuple(pts.end(), ids.end())));
    t->tree.build();  // once, before the concurrent (const) queries
    tree_ = std::move(t);
}

RGB CausticMap::Irradiance(Vec3f p, Vec3f n) const {
    if (photons_.empty() || !tree_) return RGB();
    // The knn nearest; r: the knn-th distance, or maxRadius if that is farther (then the
    // photons within maxRadius).
    KnnDistance dist;
    KnnSearch search(tree_->tree, Point3(p.x, p.y, p.z), unsigned(knn_), 0, true, dist);
    uint32_t idx[4096];
    float d2s[4096];
    int found = 0;
    float kth = 0;
    for (auto it = search.begin(); it != search.end() && found < 4096; ++it) {
        const uint32_t i = boost::get<1>(it->first);
        const float d2 = LengthSquared(photons_[i].p - p);
        idx[found] = i;
        d2s[found++] = d2;
        kth = std::max(kth, d2);
    }
    const float rMax2 = maxRadius_ * maxRadius_;
    const float R2 = found == knn_ && kth < rMax2 ? kth : rMax2;
    if (!(R2 > 0)) return RGB();
    RGB sum;
    for (int j = 0; j < found; ++j) {
        if (!(d2s[j] < R2)) continue;
        const CausticPhoton &ph = photons_[idx[j]];
        if (Dot(ph.n, n) < 0.5f) continue;
        sum += ph.flux * (1 - d2s[j] / R2);
    }
    return sum * (2 / (kPi * R2));
}

}  // namespace dms::pbrt

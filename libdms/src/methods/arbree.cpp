// Arbree, Walter & Bala 2008 single-pass subsurface lightcuts on the shared samples
// (dms/arbree.h; paper Eq. 6).
#include <dms/arbree.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <dms/methods/gather_kernel.h>
#include <dms/light_samples.h>

#include "methods/render_common_internal.h"
#include "util/progress_internal.h"

namespace dms {

bool ArbreeOptions::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (!(relativeError >= 0) || !std::isfinite(relativeError))
        return fail("ArbreeOptions: relativeError must be finite and >= 0");
    if (maxCut < 1) return fail("ArbreeOptions: maxCut must be >= 1");
    if (cacheEntries < 0) return fail("ArbreeOptions: cacheEntries must be >= 0 (0: no cache)");
    if (cacheEntries > (int64_t(1) << 34)) return fail("ArbreeOptions: cacheEntries must be at most 2^34");
    return true;
}

std::vector<DirectionCone> SampleNormalCones(const SampleHierarchy &hierarchy,
                                             std::span<const SurfaceSample> samples) {
    std::span<const SampleNode> nodes = hierarchy.Nodes();
    std::vector<DirectionCone> cones(nodes.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nodes.size(), 64), [&](const tbb::blocked_range<size_t> &r) {
        std::vector<Vec3f> normals;
        for (size_t i = r.begin(); i < r.end(); ++i) {
            const SampleNode &node = nodes[i];
            if (size_t(node.first) + node.count > samples.size())
                throw std::invalid_argument("SampleNormalCones: hierarchy does not match the samples");
            normals.clear();
            for (uint32_t j = node.first; j < node.first + node.count; ++j) normals.push_back(samples[j].n);
            cones[i] = ConeOfDirections(normals);
        }
    });
    return cones;
}

std::vector<float> SampleNodeThickness(const SampleHierarchy &hierarchy, std::span<const SurfaceSample> samples,
                                       std::span<const DirectionCone> cones) {
    std::span<const SampleNode> nodes = hierarchy.Nodes();
    if (cones.size() != nodes.size()) throw std::invalid_argument("SampleNodeThickness: one cone per node expected");
    std::vector<float> out(nodes.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nodes.size(), 64), [&](const tbb::blocked_range<size_t> &r) {
        for (size_t i = r.begin(); i < r.end(); ++i) {
            const SampleNode &node = nodes[i];
            if (size_t(node.first) + node.count > samples.size())
                throw std::invalid_argument("SampleNodeThickness: hierarchy does not match the samples");
            const Vec3f a = cones[i].axis;
            const double al = std::sqrt(double(a.x) * a.x + double(a.y) * a.y + double(a.z) * a.z);
            double t = 0;
            for (uint32_t j = node.first; j < node.first + node.count; ++j) {
                const Vec3f p = samples[j].p;
                double d = 0;
                for (int k = 0; k < 3; ++k)
                    d += (double(p[k]) - 0.5 * (double(node.bounds.pMin[k]) + double(node.bounds.pMax[k]))) * double(a[k]);
                t = std::max(t, std::abs(d) / (al > 0 ? al : 1.0));
            }
            out[i] = al > 0 ? std::nextafter(float(t * (1 + 1e-6)), std::numeric_limits<float>::infinity())
                            : std::numeric_limits<float>::infinity();
        }
    });
    return out;
}

RGB ArbreeTripleBound(const DiffusionProfile &profile, Vec3f xo, Vec3f no, const Bounds3f &surfaceBox,
                      const DirectionCone &normals, float surfaceArea, const LightNode &light,
                      float clampDistance2, float thickness) {
    const float f = IrradianceFactorUpperBound(light, surfaceBox, normals, clampDistance2);
    if (!(f > 0)) return RGB();
    const RGB m = profile.KernelUpperBound(KernelPairRangeOf(xo, no, surfaceBox, normals, thickness)) *
                  light.intensity * surfaceArea;
    if (!(MaxComponent(m) > 0)) return RGB();
    return m * f;
}

namespace {

uint64_t Hash(uint64_t key) { return MixSeed(key, 0x5bd1e995u); }

/// Direct-mapped form-factor cache, thread-safe by lock striping (see dms/arbree.h).
class FormFactorCache {
  public:
    explicit FormFactorCache(int64_t entries)
        : slots_(size_t(entries)), locks_(entries > 0 ? kStripes : 0) {}
    bool Enabled() const { return !slots_.empty(); }
    bool Lookup(uint64_t key, float *value) const {
        const size_t i = Slot(key);
        std::lock_guard<std::mutex> guard(locks_[i % kStripes]);
        if (slots_[i].key != key) return false;
        *value = slots_[i].value;
        return true;
    }
    void Insert(uint64_t key, float value) {
        const size_t i = Slot(key);
        std::lock_guard<std::mutex> guard(locks_[i % kStripes]);
        slots_[i].key = key;
        slots_[i].value = value;
    }

  private:
    static constexpr size_t kStripes = 4096;
    struct Entry {
        uint64_t key = ~uint64_t(0);
        float value = 0;
    };
    size_t Slot(uint64_t key) const { return size_t(Hash(key) % slots_.size()); }
    std::vector<Entry> slots_;
    mutable std::vector<std::mutex> locks_;
};

/// The surface tree: a private copy of the samples reordered by a leaf-size-1 hierarchy, the
/// normal cones and the area-proportional representatives.
struct SurfaceTree {
    SurfaceSampleSet set;
    SampleHierarchy h;
    std::vector<DirectionCone> cones;
    std::vector<float> thickness;  ///< SampleNodeThickness
    std::vector<uint32_t> rep;  ///< representative sample index per node

    SurfaceTree(const SurfaceSampleSet &samples, uint64_t seed) : set(samples) {
        SampleHierarchyOptions ho;
        ho.maxLeafSize = 1;
        ho.keepPermutation = false;
        h = SampleHierarchy::Build(&set, ho);
        cones = SampleNormalCones(h, set.samples);
        thickness = SampleNodeThickness(h, set.samples, cones);
        std::span<const SampleNode> nodes = h.Nodes();
        rep.assign(nodes.size(), 0);
        for (size_t i = nodes.size(); i-- > 0;) {
            const SampleNode &n = nodes[i];
            if (n.IsLeaf()) {
                rep[i] = n.first;
                continue;
            }
            const SampleNode &a = nodes[i + 1], &b = nodes[n.right];
            const double u = double(MixSeed(seed, i) >> 11) * 0x1.0p-53;
            const double wa = std::max(0.f, a.area), wb = std::max(0.f, b.area);
            const bool pickA = wa + wb > 0 ? u * (wa + wb) < wa : u < 0.5;
            rep[i] = pickA ? rep[i + 1] : rep[n.right];
        }
    }
};

struct Counters {
    int64_t rays = 0, triples = 0, lookups = 0, hits = 0, nonfinite = 0, cutTotal = 0, cutMax = 0;
};

/// Shared read-only state of one render plus the cache and the usage flags.
struct Context {
    const SceneInput &scene;
    const ArbreeOptions &options;
    const SurfaceTree &surface;
    const LightTree &lights;
    std::span<const Vpl> vpls;  ///< the scene's lights, non-finite ones made black
    std::vector<float> eta;  ///< per object
    float clamp2 = 0;
    FormFactorCache cache;
    std::vector<std::atomic<uint8_t>> used;  ///< per sample: served as a representative
    std::vector<float> pLeft;  ///< per light node: probability of descending to the left child
    uint64_t repSeed = 0;

    /// The light representative of (surface representative sample j, light node l): a descent from
    /// l choosing each child with probability proportional to its luminance, from a hash of
    /// (seed, j, node); so a child containing its parent's choice makes the same choice.
    uint32_t LightRep(uint32_t j, uint32_t l) const {
        const uint64_t base = MixSeed(repSeed, j);
        for (;;) {
            const LightNode &n = lights.Node(l);
            if (n.IsLeaf()) return lights.Order()[n.first];
            const double u = double(MixSeed(base, l) >> 11) * 0x1.0p-53;
            l = u < double(pLeft[l]) ? l + 1 : n.right;
        }
    }
};

/// One camera sample's cut refinement; scratch buffers are reused across samples.
class CutRefiner {
  public:
    explicit CutRefiner(Context &ctx) : ctx_(ctx) {}

    RGB Render(const CameraSample &c, Counters *cnt) {
        const SampleHierarchy &h = ctx_.surface.h;
        const uint32_t root = h.Root(c.object);
        if (root == SampleHierarchy::kNoNode || ctx_.lights.Roots().empty()) return RGB();
        profile_ = &CameraProfile(ctx_.scene, c);  // the exit point's medium
        eta_ = ctx_.eta[c.object];
        xo_ = c.p;
        no_ = c.n;
        cnt_ = cnt;
        triples_.clear();
        heap_.clear();
        total_[0] = total_[1] = total_[2] = 0;
        boundSq_ = 0;

        pending_.clear();
        for (uint32_t l : ctx_.lights.Roots()) pending_.push_back({root, l, kNoParent, -1.f});
        EvaluatePending();
        size_t cutSize = triples_.size();
        const float relErr = ctx_.options.relativeError;
        const size_t maxCut = size_t(ctx_.options.maxCut);
        // Stop rule (dms/arbree.h): half the root-sum-square of the bounds left in the cut (a bound
        // on the standard deviation of the pixel's error) against the running total; the largest
        // bound is refined first. Compared as boundSq <= (2 relErr total)^2.
        while (!heap_.empty() && cutSize < maxCut) {
            const auto [bound, t] = heap_.front();
            const double limit = 2.0 * double(relErr) * std::max({total_[0], total_[1], total_[2]});
            // The running sum loses the small terms to cancellation once the large ones are gone:
            // it is recomputed from the heap before stopping and every 64 splits.
            if (boundSq_ <= limit * limit || cutSize % 64 == 0) {
                boundSq_ = 0;
                for (const auto &e : heap_) boundSq_ += double(e.first) * double(e.first);
                if (boundSq_ <= limit * limit) break;
            }
            std::pop_heap(heap_.begin(), heap_.end());
            heap_.pop_back();
            boundSq_ -= double(bound) * double(bound);
            Split(t);
            ++cutSize;
        }
        cnt_->cutTotal += int64_t(cutSize);
        cnt_->cutMax = std::max(cnt_->cutMax, int64_t(cutSize));
        double s[3] = {0, 0, 0};
        for (const Triple &t : triples_)
            if (t.live)
                for (int k = 0; k < 3; ++k) s[k] += double(t.est[k]);
        // The exit factor as every method takes it (ExitFactor: |cos|, as pass 2 and the reference).
        return RGB(float(s[0]), float(s[1]), float(s[2])) * ExitFactor(*profile_, Dot(c.n, c.wo), exitNorm_);
    }

    void SetExitNormalization(ExitNormalization n) { exitNorm_ = n; }

  private:
    static constexpr uint32_t kNoParent = ~0u;
    struct Triple {
        uint32_t s, l;
        RGB est;
        uint32_t lrep = 0;  ///< light representative (VPL index)
        float ff = 0;
        bool live = true;
        bool rdValid = false;  ///< rd holds the kernel K(x_o - x_s, n_s, n_o) of the surface representative
        RGB rd;
    };
    struct Pending {
        uint32_t s, l, parent;
        float bound;  ///< Eq. 6 bound if already known, else < 0
    };

    /// Replaces triple t by its two children along the chosen dimension.
    void Split(uint32_t t) {
        Triple &tr = triples_[t];
        tr.live = false;
        for (int k = 0; k < 3; ++k) total_[k] -= double(tr.est[k]);
        const SampleHierarchy &h = ctx_.surface.h;
        const SampleNode &sn = h.Node(tr.s);
        const LightNode &ln = ctx_.lights.Node(tr.l);
        pending_.clear();
        if (SplitSurface(tr.s, sn, ln)) {
            pending_.push_back({tr.s + 1, tr.l, t, -1.f});
            pending_.push_back({sn.right, tr.l, t, -1.f});
        } else {
            pending_.push_back({tr.s, tr.l + 1, t, -1.f});
            pending_.push_back({tr.s, ln.right, t, -1.f});
        }
        EvaluatePending();
    }

    /// Max-channel Eq. 6 bound of (surface node s, light node l); 0 for a pair of leaves.
    float Bound(uint32_t s, uint32_t l) const {
        const SampleNode &sn = ctx_.surface.h.Node(s);
        const LightNode &ln = ctx_.lights.Node(l);
        if (sn.IsLeaf() && ln.IsLeaf()) return 0.f;
        if (sn.IsLeaf()) {
            // One sample: its kernel is known exactly (the value the estimate uses), only the
            // light factor is bounded.
            const float f = IrradianceFactorUpperBound(ln, sn.bounds, ctx_.surface.cones[s], ctx_.clamp2);
            if (!(f > 0)) return 0.f;
            const SurfaceSample &x = ctx_.surface.set.samples[ctx_.surface.rep[s]];
            const RGB k = profile_->Kernel(xo_ - x.p, x.n, no_) * ln.intensity;
            if (!(MaxComponent(k) > 0) || !(sn.area > 0)) return 0.f;
            return MaxComponent(k * (sn.area * f));
        }
        return MaxComponent(
            ArbreeTripleBound(*profile_, xo_, no_, sn.bounds, ctx_.surface.cones[s], sn.area, ln, ctx_.clamp2,
                              ctx_.surface.thickness[s]));
    }

    static float Ratio(float a, float b) {
        if (!(a > 0)) return 0.f;
        return b > 0 ? a / b : std::numeric_limits<float>::infinity();
    }

    /// The split rule of dms/arbree.h: the dimension whose factor varies most over the triple,
    /// measured as a log ratio.
    bool SplitSurface(uint32_t s, const SampleNode &sn, const LightNode &ln) const {
        if (sn.IsLeaf()) return false;
        if (ln.IsLeaf()) return true;
        const float dMin = std::sqrt(DistanceSquared(xo_, sn.bounds));
        float dMax = 0;
        for (int i = 0; i < 8; ++i) {
            const Vec3f c((i & 1) ? sn.bounds.pMax.x : sn.bounds.pMin.x, (i & 2) ? sn.bounds.pMax.y : sn.bounds.pMin.y,
                          (i & 4) ? sn.bounds.pMax.z : sn.bounds.pMin.z);
            dMax = std::max(dMax, Distance(xo_, c));
        }
        const RGB hi = profile_->KernelUpperBound(dMin), lo = profile_->KernelUpperBound(dMax);
        float vS = 0;
        for (int k = 0; k < 3; ++k)
            if (hi[k] > 0) vS = std::max(vS, lo[k] > 0 ? std::log(hi[k] / lo[k]) : std::numeric_limits<float>::infinity());
        const float diagS = Length(sn.bounds.Diagonal());
        vS += std::min(ctx_.surface.cones[s].halfAngle, 3.1416f);
        if (ln.type == VplType::Directional) return vS > std::min(ln.cone.halfAngle, 3.1416f);
        const float diagL = Length(ln.bounds.Diagonal());
        const float dLS = std::sqrt(DistanceSquared(ln.bounds, sn.bounds));
        const bool axis = ln.type == VplType::Oriented || ln.type == VplType::Spot;
        vS += 2 * Ratio(diagS, dLS);
        const float vL = 2 * Ratio(diagL, dLS) + (axis ? std::min(ln.cone.halfAngle, 3.1416f) : 0.f);
        if (std::isinf(vS) && std::isinf(vL)) return diagS > diagL;
        return vS > vL;
    }

    /// Evaluates the pending triples (estimate and bound), batching their shadow rays: each
    /// becomes a triple (its form factor reused, looked up, or its ray queued), the queued rays
    /// are traced in one call, then the estimates and bounds enter the running sums and the heap.
    void EvaluatePending() {
        rays_.clear();
        rayOwner_.clear();
        rayValue_.clear();
        keys_.clear();
        const size_t firstNew = triples_.size();
        for (const Pending &p : pending_) AddTriple(p);
        TraceQueuedRays();
        for (size_t i = firstNew; i < triples_.size(); ++i) AddToCut(uint32_t(i), bounds_[i - firstNew]);
        bounds_.clear();
    }

    /// Appends the triple of pending p to triples_ and its bound to bounds_ (0: exact or
    /// contributes nothing). Its form factor comes from the parent (same representatives), the
    /// cache, or a shadow ray queued in rays_ (its unoccluded value in rayValue_).
    void AddTriple(const Pending &p) {
        const SurfaceTree &st = ctx_.surface;
        ++cnt_->triples;
        const SampleNode &sn = st.h.Node(p.s);
        const LightNode &ln = ctx_.lights.Node(p.l);
        Triple t{p.s, p.l, RGB(), 0, 0.f, true, false, RGB()};
        const bool exact = sn.IsLeaf() && ln.IsLeaf();
        float bound = 0;
        if (!exact) {
            bound = p.bound >= 0 ? p.bound : Bound(p.s, p.l);
            if (!(bound > 0)) {  // every pair of the triple contributes exactly 0
                triples_.push_back(t);
                bounds_.push_back(0);
                return;
            }
        }
        const uint32_t srep = st.rep[p.s], lrep = ctx_.LightRep(srep, p.l);
        t.lrep = lrep;
        ctx_.used[srep].store(1, std::memory_order_relaxed);
        const uint32_t index = uint32_t(triples_.size());
        bool known = p.parent != kNoParent && ReuseParent(triples_[p.parent], srep, lrep, &t);
        const uint64_t key = (uint64_t(srep) << 32) | p.l;
        if (!known && ctx_.cache.Enabled()) {
            ++cnt_->lookups;
            if (ctx_.cache.Lookup(key, &t.ff)) {
                ++cnt_->hits;
                known = true;
            }
        }
        if (!known) QueueRay(srep, lrep, index, key);
        triples_.push_back(t);
        bounds_.push_back(exact ? 0.f : bound);
    }

    /// Same surface representative as the parent: the same kernel, and the same form factor if
    /// the light representative is kept too (lightcuts' reuse, no lookup, no ray). Returns
    /// whether t's form factor is known.
    bool ReuseParent(const Triple &par, uint32_t srep, uint32_t lrep, Triple *t) const {
        if (ctx_.surface.rep[par.s] != srep) return false;
        t->rd = par.rd;
        t->rdValid = par.rdValid;
        if (par.lrep != lrep) return false;
        t->ff = par.ff;
        return true;
    }

    /// The unoccluded form factor of (surface sample srep, light lrep) with its shadow ray
    /// queued for triple `owner`; a zero one goes straight to the cache.
    void QueueRay(uint32_t srep, uint32_t lrep, uint32_t owner, uint64_t key) {
        const SurfaceSample &smp = ctx_.surface.set.samples[srep];
        Vpl unit = ctx_.vpls[lrep];
        unit.intensity = RGB(1.f);
        ShadowRay ray;
        const float g = VplIrradiance(unit, smp.p, smp.n, ctx_.clamp2, ctx_.scene.rayEpsilon, &ray).r;
        if (g > 0) {
            rays_.push_back(ray);
            rayOwner_.push_back(owner);
            rayValue_.push_back(g * EntryTransmittance(eta_, Dot(smp.n, ray.d)));
            keys_.push_back(key);
        } else if (ctx_.cache.Enabled()) {
            ctx_.cache.Insert(key, 0.f);
        }
    }

    /// Traces the queued shadow rays in one call: each owner's form factor, cached.
    void TraceQueuedRays() {
        if (rays_.empty()) return;
        occluded_.assign(rays_.size(), 0);
        ctx_.scene.visibility->Occluded(rays_, occluded_);
        cnt_->rays += int64_t(rays_.size());
        for (size_t i = 0; i < rays_.size(); ++i) {
            const float ff = occluded_[i] ? 0.f : rayValue_[i];
            triples_[rayOwner_[i]].ff = ff;
            if (ctx_.cache.Enabled()) ctx_.cache.Insert(keys_[i], ff);
        }
    }

    /// Triple i's estimate into the running total, and (bound > 0) its bound into the heap.
    void AddToCut(uint32_t i, float bound) {
        const SurfaceTree &st = ctx_.surface;
        Triple &t = triples_[i];
        if (t.ff != 0) {
            const SampleNode &sn = st.h.Node(t.s);
            const LightNode &ln = ctx_.lights.Node(t.l);
            if (!t.rdValid) {
                const SurfaceSample &rs = st.set.samples[st.rep[t.s]];
                t.rd = profile_->Kernel(xo_ - rs.p, rs.n, no_);
                t.rdValid = true;
            }
            t.est = t.rd * ln.intensity * (sn.area * t.ff);
            for (int k = 0; k < 3; ++k) total_[k] += double(t.est[k]);
        }
        if (bound > 0) {
            boundSq_ += double(bound) * double(bound);
            heap_.push_back({bound, i});
            std::push_heap(heap_.begin(), heap_.end());
        }
    }

    Context &ctx_;
    const DiffusionProfile *profile_ = nullptr;
    float eta_ = 1;
    Vec3f xo_, no_;
    Counters *cnt_ = nullptr;
    ExitNormalization exitNorm_ = ExitNormalization::Jensen;
    double total_[3] = {0, 0, 0};
    double boundSq_ = 0;  ///< sum of the squared bounds of the refinable triples in the cut
    std::vector<Triple> triples_;
    std::vector<std::pair<float, uint32_t>> heap_;
    std::vector<Pending> pending_;
    std::vector<float> bounds_;
    std::vector<ShadowRay> rays_;
    std::vector<uint32_t> rayOwner_;
    std::vector<float> rayValue_;
    std::vector<uint64_t> keys_;
    std::vector<uint8_t> occluded_;
};

void CheckSamples(const SceneInput &scene, const SurfaceSampleSet &samples) {
    if (samples.objects.size() != scene.objects.size())
        throw std::invalid_argument("RenderArbree: the sample set has " + std::to_string(samples.objects.size()) +
                                    " objects, the scene " + std::to_string(scene.objects.size()));
    for (const ObjectSampleRange &o : samples.objects)
        if (size_t(o.first) + o.count > samples.samples.size())
            throw std::invalid_argument("RenderArbree: object range outside the sample array");
}

/// The sample counts of the statistics: surface and camera samples, culled objects, and objects
/// with samples but no camera sample (skipped: nothing they scatter is seen).
void CountSamples(const SceneInput &scene, const SurfaceSampleSet &samples, Stats *st) {
    st->counts.surfaceSamples = int64_t(samples.size());
    st->counts.cameraSamples = int64_t(scene.cameraSamples.size());
    for (const ObjectSampleRange &o : samples.objects) st->counts.culledObjects += o.culled;
    std::vector<int64_t> cameraCount(scene.objects.size(), 0);
    for (const CameraSample &c : scene.cameraSamples) ++cameraCount[c.object];
    for (size_t k = 0; k < scene.objects.size(); ++k)
        if (samples.objects[k].count > 0 && cameraCount[k] == 0) ++st->counts.skippedObjects;
}

/// The scene's lights with every light of non-finite intensity (or geometry) made black, counted
/// in *nonfinite like the other methods' light evaluation: the result is the same as with that
/// light black.
std::vector<Vpl> FiniteLights(std::span<const Vpl> lights, int64_t *nonfinite) {
    std::vector<Vpl> vpls(lights.begin(), lights.end());
    for (Vpl &l : vpls) {
        const bool axis = l.type == VplType::Oriented || l.type == VplType::Spot;
        if (IsFinite(l.intensity) && IsFinite(l.p) && (!axis || IsFinite(l.n))) continue;
        ++*nonfinite;
        l.intensity = RGB(0.f);
        if (!IsFinite(l.p)) l.p = Vec3f(0, 0, 0);
        if (!IsFinite(l.n)) l.n = Vec3f(0, 0, 1);
    }
    return vpls;
}

/// Per light node: the probability of descending to the left child when choosing a light
/// representative, proportional to the children's luminance (their average where both
/// luminances vanish, 1/2 where everything does).
std::vector<float> LeftProbabilities(const LightTree &lights) {
    std::vector<float> pLeft(lights.Nodes().size(), 0.5f);
    for (uint32_t i = 0; i < lights.Nodes().size(); ++i) {
        const LightNode &n = lights.Node(i);
        if (n.IsLeaf()) continue;
        const LightNode &a = lights.Node(i + 1), &b = lights.Node(n.right);
        float wa = Luminance(a.intensity), wb = Luminance(b.intensity);
        if (!(wa + wb > 0)) {
            wa = std::max(0.f, Average(a.intensity));
            wb = std::max(0.f, Average(b.intensity));
        }
        wa = std::max(0.f, wa);
        wb = std::max(0.f, wb);
        pLeft[i] = wa + wb > 0 ? float(double(wa) / (double(wa) + double(wb))) : 0.5f;
    }
    return pLeft;
}

/// Every camera sample's cut (parallel over camera samples): res->radiance and the counts.
void RenderCuts(Context &ctx, const CommonOptions &common, Result *res) {
    const std::span<const CameraSample> cameraSamples = ctx.scene.cameraSamples;
    res->radiance.assign(cameraSamples.size(), RGB());
    std::atomic<int64_t> rays{0}, triples{0}, lookups{0}, hits{0}, nonfinite{0}, cutTotal{0};
    std::atomic<int64_t> cutMax{0};
    detail::ProgressTicker progress(common.progress, "rendering", int64_t(cameraSamples.size()));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, cameraSamples.size(), 8), [&](const auto &r) {
        CutRefiner refiner(ctx);
        refiner.SetExitNormalization(common.exitNormalization);
        Counters cnt;
        for (size_t i = r.begin(); i < r.end(); ++i) {
            RGB L = refiner.Render(cameraSamples[i], &cnt);
            if (!IsFinite(L)) {
                L = RGB();
                ++cnt.nonfinite;
            }
            res->radiance[i] = L;
        }
        rays += cnt.rays;
        triples += cnt.triples;
        lookups += cnt.lookups;
        hits += cnt.hits;
        nonfinite += cnt.nonfinite;
        cutTotal += cnt.cutTotal;
        for (int64_t m = cutMax.load(); cnt.cutMax > m && !cutMax.compare_exchange_weak(m, cnt.cutMax);) {
        }
        progress.Add(int64_t(r.size()));
    });
    progress.Finish();
    Stats &st = res->stats;
    st.counts.shadowRays = rays.load();
    st.counts.gatherNodes = triples.load();
    st.counts.cacheLookups = lookups.load();
    st.counts.cacheHits = hits.load();
    st.counts.nonfinite += nonfinite.load();
    st.counts.cutSizeTotal = cutTotal.load();
    st.counts.cutSizeMax = cutMax.load();
    int64_t used = 0;
    for (const auto &u : ctx.used) used += u.load(std::memory_order_relaxed);
    st.counts.irradianceFull = used;
}

}  // namespace

Result RenderArbree(const SceneInput &scene, const CommonOptions &common, const ArbreeOptions &options) {
    return detail::RenderOnOwnSamples(scene, common, options, "RenderArbree", [&](const SurfaceSampleSet &samples) {
        return RenderArbree(scene, common, options, samples);
    });
}

Result RenderArbree(const SceneInput &sceneIn, const CommonOptions &common, const ArbreeOptions &options,
                    const SurfaceSampleSet &samples) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    detail::ValidateSceneForGather(sceneIn, common, "RenderArbree");
    CheckSamples(sceneIn, samples);
    return detail::RunInArena(common, [&] {
        detail::KernelScene kernels(sceneIn, samples, common);
        const SceneInput &scene = kernels.scene;
        Result res;
        Stats &st = res.stats;
        CountSamples(scene, samples, &st);

        Timer tSurface;
        SurfaceTree surface(samples, MixSeed(common.seed, 12));
        st.seconds.surfaceSamples = tSurface.Seconds() + kernels.seconds;

        Timer tRender;
        std::vector<Vpl> vpls = FiniteLights(scene.lights, &st.counts.nonfinite);
        LightTree lights = LightTree::Build(vpls, MixSeed(common.seed, 11));
        Context ctx{scene, options, surface, lights, vpls, {}, common.vplClampDistance * common.vplClampDistance,
                    FormFactorCache(options.cacheEntries), std::vector<std::atomic<uint8_t>>(samples.size())};
        ctx.repSeed = MixSeed(common.seed, 13);
        ctx.pLeft = LeftProbabilities(lights);
        ctx.eta.resize(scene.objects.size());
        for (size_t k = 0; k < scene.objects.size(); ++k) ctx.eta[k] = scene.media[scene.objects[k].medium].Eta();
        RenderCuts(ctx, common, &res);
        st.seconds.rendering = tRender.Seconds();
        detail::AddSingleScattering(scene, common, &res);
        return res;
    });
}

}  // namespace dms

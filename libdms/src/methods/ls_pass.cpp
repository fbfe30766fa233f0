// Pass 1 of Dual-Matrix Sampling (paper Sec. 4.1): sparse LS sampling, maximal BSSRDF vector,
// cluster importance and selective reconstruction. See dms/methods/ls_pass.h.
#include <dms/methods/ls_pass.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>
#include <boost/iterator/zip_iterator.hpp>
#include <boost/tuple/tuple.hpp>
#include <tbb/parallel_for.h>

#include <dms/diffusion/profile.h>
#include <dms/sampling/camera_clusters.h>
#include <dms/util/random.h>
#include <dms/util/timer.h>

#include "methods/render_common_internal.h"
#include "util/progress_internal.h"

namespace dms {

namespace {

void CheckClusters(const SurfaceClusterView &c, size_t nReceivers, const char *who) {
    if (c.bounds.size() != c.size() || c.object.size() != c.size() || c.area.size() != c.size())
        throw std::invalid_argument(std::string(who) + ": cluster arrays of different sizes");
    for (const Slice &s : c.range)
        if (s.begin >= s.end || s.end > nReceivers)
            throw std::invalid_argument(std::string(who) + ": empty or out-of-range cluster");
}

bool IsActive(std::span<const uint8_t> active, size_t c) { return active.empty() || active[c]; }

const DiffusionProfile &ProfileOf(const SceneInput &scene, uint32_t object) {
    if (object >= scene.objects.size())
        throw std::invalid_argument("ls_pass: object index out of range");
    uint32_t m = scene.objects[object].medium;
    if (m >= scene.media.size()) throw std::invalid_argument("ls_pass: medium index out of range");
    return scene.media[m];
}

/// Per object, over the media its camera samples use (CameraSample::medium; the object's own
/// medium when no camera sample names one): the smallest total reflectance per channel (for the
/// culling bound) and the camera-sample mean of it (a typical level, for relative thresholds).
/// Objects without camera samples get their own medium's.
struct ObjectReflectance {
    std::vector<RGB> min, mean;
};
ObjectReflectance ReflectanceOverCameraMedia(const SceneInput &scene) {
    const size_t nObjects = scene.objects.size();
    ObjectReflectance r;
    r.min.resize(nObjects);
    r.mean.resize(nObjects);
    std::vector<uint8_t> own(nObjects, 0), seen(nObjects, 0);
    std::vector<std::array<double, 3>> sum(nObjects, {0.0, 0.0, 0.0});
    std::vector<int64_t> count(nObjects, 0);
    std::vector<int64_t> cached(scene.media.size(), -1);
    std::vector<RGB> total;  // TotalReflectance of the media met, by first use
    for (const CameraSample &c : scene.cameraSamples) {
        if (c.object >= nObjects) continue;
        const uint32_t m = MediumOf(scene, c);
        if (m >= scene.media.size()) continue;
        if (cached[m] < 0) {
            cached[m] = int64_t(total.size());
            total.push_back(scene.media[m].TotalReflectance());
        }
        const RGB R = total[size_t(cached[m])];
        own[c.object] |= c.medium != kObjectMedium;
        r.min[c.object] = seen[c.object] ? Min(r.min[c.object], R) : R;
        seen[c.object] = 1;
        for (int k = 0; k < 3; ++k) sum[c.object][k] += R[k];
        ++count[c.object];
    }
    for (size_t o = 0; o < nObjects; ++o) {
        if (!own[o]) {  // one medium: exactly the object's (bit-identical to a homogeneous scene)
            r.min[o] = r.mean[o] = ProfileOf(scene, uint32_t(o)).TotalReflectance();
            continue;
        }
        for (int k = 0; k < 3; ++k) r.mean[o][k] = float(sum[o][k] / double(count[o]));
    }
    return r;
}

}  // namespace

SparseLsResult SparseLsSampling(const IrradianceEstimator &estimator, const ReceiverSet &receivers,
                                const SurfaceClusterView &clusters,
                                std::span<const uint8_t> active, int sparseSamples,
                                uint64_t seed) {
    if (sparseSamples < 1) throw std::invalid_argument("SparseLsSampling: sparseSamples < 1");
    if (!active.empty() && active.size() != clusters.size())
        throw std::invalid_argument("SparseLsSampling: active has the wrong size");
    std::vector<uint32_t> counts(clusters.size());
    for (size_t c = 0; c < clusters.size(); ++c)
        counts[c] = IsActive(active, c) ? uint32_t(sparseSamples) : 0;
    return SparseLsSampling(estimator, receivers, clusters, counts, seed);
}

SparseLsResult SparseLsSampling(const IrradianceEstimator &estimator, const ReceiverSet &receivers,
                                const SurfaceClusterView &clusters,
                                std::span<const uint32_t> counts, uint64_t seed,
                                const ProgressCallback &progress) {
    CheckClusters(clusters, receivers.size(), "SparseLsSampling");
    if (counts.size() != clusters.size())
        throw std::invalid_argument("SparseLsSampling: counts has the wrong size");
    if (!clusters.sliceOf.empty() && clusters.sliceOf.size() != clusters.size())
        throw std::invalid_argument("SparseLsSampling: sliceOf has the wrong size");
    const size_t nc = clusters.size();
    SparseLsResult r;
    r.maxIrradiance.assign(nc, RGB());
    r.meanIrradiance.assign(nc, RGB());
    r.offsets.assign(nc + 1, 0);
    for (size_t c = 0; c < nc; ++c)
        r.offsets[c + 1] = r.offsets[c] + std::min<uint32_t>(counts[c], clusters.range[c].size());
    r.samples.resize(r.offsets[nc]);
    r.values.resize(r.offsets[nc]);
    std::vector<int64_t> rays(nc, 0);
    detail::ProgressTicker ticker(progress, "ls_sampling", int64_t(nc));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nc, 8), [&](const tbb::blocked_range<size_t> &br) {
        std::vector<uint32_t> pick;
        for (size_t c = br.begin(); c != br.end(); ++c) {
            const uint32_t k = r.offsets[c + 1] - r.offsets[c];
            if (k == 0) continue;
            const Slice s = clusters.range[c];
            const uint32_t n = s.size();
            pick.clear();
            if (k == n) {
                for (uint32_t i = 0; i < n; ++i) pick.push_back(s.begin + i);
            } else {
                // Floyd's algorithm: k distinct values of [0, n), O(k^2) with k <= 8-ish.
                uint64_t state = seed ^ (0xD1B54A32D192ED03ull * (uint64_t(c) + 1));
                for (uint32_t j = n - k; j < n; ++j) {
                    uint32_t t = uint32_t(SplitMix64(state) % (uint64_t(j) + 1));
                    uint32_t v = s.begin + t;
                    if (std::find(pick.begin(), pick.end(), v) != pick.end()) v = s.begin + j;
                    pick.push_back(v);
                }
                std::sort(pick.begin(), pick.end());
            }
            std::copy(pick.begin(), pick.end(), r.samples.begin() + r.offsets[c]);
            std::span<RGB> vals(r.values.data() + r.offsets[c], k);
            rays[c] = estimator.Estimate(receivers, pick, clusters.SliceIndex(c), vals);
            RGB mx, sum;
            for (const RGB &e : vals) {
                mx = Max(mx, e);
                sum += e;
            }
            r.maxIrradiance[c] = mx;
            r.meanIrradiance[c] = sum / float(k);
        }
        ticker.Add(int64_t(br.size()));
    });
    ticker.Finish();
    for (int64_t x : rays) r.shadowRays += x;
    return r;
}

uint32_t SparseSampleCount(uint32_t n, int maxSamples, float density) {
    if (maxSamples < 1 || !(density >= 0) || !std::isfinite(density))
        throw std::invalid_argument("SparseSampleCount: maxSamples < 1 or bad density");
    double k = std::ceil(double(density) * double(n));
    uint32_t lo = std::min<uint32_t>(2, n);
    return uint32_t(std::clamp<double>(k, lo, std::max<double>(lo, maxSamples)));
}

RGB IrradianceUpperBound(std::span<const Vpl> lights, const Bounds3f &box, float clampDistance2) {
    double e[3] = {0, 0, 0};
    for (const Vpl &l : lights) {
        if (!IsFinite(l.intensity)) continue;  // dropped by every evaluator
        double f;
        if (l.type == VplType::Directional) {
            f = 1;
        } else {
            double d2 = std::max<double>(DistanceSquared(l.p, box), clampDistance2);
            if (!(d2 > 0)) return RGB(std::numeric_limits<float>::infinity());
            f = 1 / d2;
        }
        for (int k = 0; k < 3; ++k) e[k] += std::max(0.f, l.intensity[k]) * f;
    }
    return RGB(float(e[0]), float(e[1]), float(e[2]));
}

std::vector<uint8_t> RelevantClusters(const SurfaceClusterView &clusters,
                                      std::span<const RGB> maxBssrdf, const SceneInput &scene,
                                      ExitNormalization norm, bool relative, float cull,
                                      float clampDistance2) {
    const size_t nc = clusters.size();
    if (maxBssrdf.size() != nc || clusters.area.size() != nc || clusters.object.size() != nc ||
        clusters.bounds.size() != nc)
        throw std::invalid_argument("RelevantClusters: arrays of different sizes");
    const size_t nObjects = scene.objects.size();
    std::vector<RGB> perObject(nObjects);  // 1/TotalReflectance (relative) or ExitMax * Ebound
    if (relative) {
        // Relative to the darkest medium of the object's camera samples: a cluster is culled
        // only if it is negligible for every one of them.
        const ObjectReflectance refl = ReflectanceOverCameraMedia(scene);
        for (size_t o = 0; o < nObjects; ++o) {
            RGB R = refl.min[o];
            for (int k = 0; k < 3; ++k) perObject[o][k] = R[k] > 0 ? 1 / R[k] : 0.f;
        }
    } else {
        std::vector<Bounds3f> box(nObjects);
        for (size_t c = 0; c < nc; ++c) {
            if (clusters.object[c] >= nObjects)
                throw std::invalid_argument("RelevantClusters: object out of range");
            box[clusters.object[c]].Extend(clusters.bounds[c]);
        }
        for (size_t o = 0; o < nObjects; ++o)
            perObject[o] = IrradianceUpperBound(scene.lights, box[o], clampDistance2) *
                           ExitFactor(ProfileOf(scene, uint32_t(o)), 1.f, norm);
    }
    std::vector<uint8_t> keep(nc, 0);
    for (size_t c = 0; c < nc; ++c) {
        uint32_t o = clusters.object[c];
        if (o >= nObjects) throw std::invalid_argument("RelevantClusters: object out of range");
        if (IsBlack(maxBssrdf[c])) continue;
        float m = MaxComponent(maxBssrdf[c] * perObject[o]) * clusters.area[c];
        keep[c] = cull <= 0 || !(m < cull);  // NaN/inf bounds keep the cluster
    }
    return keep;
}

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Point3 = Kernel::Point_3;
using PointAndIndex = boost::tuple<Point3, uint32_t>;
using BaseTraits = CGAL::Search_traits_3<Kernel>;
using Traits = CGAL::Search_traits_adapter<PointAndIndex,
                                           CGAL::Nth_of_tuple_property_map<0, PointAndIndex>,
                                           BaseTraits>;
using KnnSearch = CGAL::Orthogonal_k_neighbor_search<Traits>;
using KdTree = KnnSearch::Tree;
using KnnDistance = KnnSearch::Distance;
}  // namespace

std::vector<RGB> MaxBssrdf(const SurfaceClusterView &clusters, const CameraClusters &cameraClusters,
                           const SceneInput &scene, int knn) {
    if (knn < 1) throw std::invalid_argument("MaxBssrdf: knn < 1");
    if (clusters.bounds.size() != clusters.size() || clusters.object.size() != clusters.size())
        throw std::invalid_argument("MaxBssrdf: cluster arrays of different sizes");
    const size_t nObjects = scene.objects.size();
    // One kd-tree per object over its camera-cluster centres.
    std::vector<std::vector<Point3>> pts(nObjects);
    std::vector<std::vector<uint32_t>> ids(nObjects);
    for (size_t i = 0; i < cameraClusters.clusters.size(); ++i) {
        const CameraCluster &cc = cameraClusters.clusters[i];
        if (cc.object >= nObjects) throw std::invalid_argument("MaxBssrdf: camera cluster object out of range");
        pts[cc.object].emplace_back(cc.centre.x, cc.centre.y, cc.centre.z);
        ids[cc.object].push_back(uint32_t(i));
    }
    std::vector<std::unique_ptr<KdTree>> trees(nObjects);
    for (size_t o = 0; o < nObjects; ++o) {
        if (pts[o].empty()) continue;
        trees[o] = std::make_unique<KdTree>(
            boost::make_zip_iterator(boost::make_tuple(pts[o].begin(), ids[o].begin())),
            boost::make_zip_iterator(boost::make_tuple(pts[o].end(), ids[o].end())));
        trees[o]->build();  // build once, before the concurrent (const) queries
    }
    // The media of each camera cluster's members (CameraSample::medium; spatially varying
    // media): the bound is the max over them, so it bounds the kernel of every member.
    std::vector<uint32_t> mediaBegin(cameraClusters.clusters.size() + 1, 0), media;
    {
        std::vector<uint32_t> local;
        for (size_t i = 0; i < cameraClusters.clusters.size(); ++i) {
            const CameraCluster &cc = cameraClusters.clusters[i];
            local.clear();
            for (uint32_t k = cc.begin; k < cc.end; ++k) {
                // Clusters of other camera samples than the scene's (a caller's own): their
                // object's medium.
                uint32_t m = scene.objects[cc.object].medium;
                if (k < cameraClusters.order.size() && cameraClusters.order[k] < scene.cameraSamples.size()) {
                    const CameraSample &cs = scene.cameraSamples[cameraClusters.order[k]];
                    if (cs.object == cc.object) m = MediumOf(scene, cs);
                }
                if (m >= scene.media.size()) throw std::invalid_argument("MaxBssrdf: medium index out of range");
                local.push_back(m);
            }
            if (local.empty()) local.push_back(scene.objects[cc.object].medium);
            std::sort(local.begin(), local.end());
            local.erase(std::unique(local.begin(), local.end()), local.end());
            media.insert(media.end(), local.begin(), local.end());
            mediaBegin[i + 1] = uint32_t(media.size());
        }
    }
    std::vector<RGB> out(clusters.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, clusters.size(), 16),
                      [&](const tbb::blocked_range<size_t> &br) {
        for (size_t c = br.begin(); c != br.end(); ++c) {
            uint32_t o = clusters.object[c];
            if (o >= nObjects) throw std::invalid_argument("MaxBssrdf: object index out of range");
            if (!trees[o]) continue;
            Vec3f q = clusters.bounds[c].Centroid();
            KnnDistance dist;
            KnnSearch search(*trees[o], Point3(q.x, q.y, q.z), unsigned(knn), 0, true, dist);
            RGB mx;
            for (auto it = search.begin(); it != search.end(); ++it) {
                const uint32_t i = boost::get<1>(it->first);
                const CameraCluster &cc = cameraClusters.clusters[i];
                float d = std::sqrt(DistanceSquared(clusters.bounds[c], cc.bounds));
                for (uint32_t k = mediaBegin[i]; k < mediaBegin[i + 1]; ++k)
                    mx = Max(mx, scene.media[media[k]].KernelUpperBound(d));
            }
            out[c] = mx;
        }
    });
    return out;
}

ClusterImportance ComputeClusterImportance(const SurfaceClusterView &clusters,
                                           std::span<const RGB> maxBssrdf,
                                           const SparseLsResult &sparse, const SceneInput &scene,
                                           ExitNormalization norm) {
    const size_t nc = clusters.size();
    if (maxBssrdf.size() != nc || sparse.maxIrradiance.size() != nc ||
        clusters.area.size() != nc || clusters.object.size() != nc)
        throw std::invalid_argument("ComputeClusterImportance: arrays of different sizes");
    const size_t nObjects = scene.objects.size();
    std::vector<float> exitMax(nObjects);
    for (size_t o = 0; o < nObjects; ++o)
        exitMax[o] = ExitFactor(ProfileOf(scene, uint32_t(o)), 1.f, norm);
    // Camera-weighted mean irradiance per object, reduced in cluster order (deterministic).
    std::vector<double> wsum(nObjects, 0.0);
    std::vector<std::array<double, 3>> esum(nObjects, {0.0, 0.0, 0.0});
    ClusterImportance r;
    r.importance.resize(nc);
    r.scale.resize(nc);
    for (size_t c = 0; c < nc; ++c) {
        uint32_t o = clusters.object[c];
        if (o >= nObjects) throw std::invalid_argument("ComputeClusterImportance: object out of range");
        r.importance[c] = exitMax[o] * MaxComponent(maxBssrdf[c] * sparse.maxIrradiance[c]) *
                          clusters.area[c];
        double w = double(MaxComponent(maxBssrdf[c])) * clusters.area[c];
        wsum[o] += w;
        for (int k = 0; k < 3; ++k) esum[o][k] += w * sparse.meanIrradiance[c][k];
    }
    std::vector<float> scale(nObjects, 0.f);
    // The typical level of the object's radiance: its camera samples' mean total reflectance
    // (the medium's own for a homogeneous object) times the camera-weighted mean irradiance.
    const ObjectReflectance refl = ReflectanceOverCameraMedia(scene);
    for (size_t o = 0; o < nObjects; ++o) {
        if (!(wsum[o] > 0)) continue;
        RGB ebar(float(esum[o][0] / wsum[o]), float(esum[o][1] / wsum[o]), float(esum[o][2] / wsum[o]));
        scale[o] = exitMax[o] * MaxComponent(refl.mean[o] * ebar);
    }
    for (size_t c = 0; c < nc; ++c) r.scale[c] = scale[clusters.object[c]];
    return r;
}

SelectiveReconstructionStats SelectiveReconstruction(
    const IrradianceEstimator &estimator, const ReceiverSet &receivers,
    const SurfaceClusterView &clusters, std::span<const uint8_t> active,
    const SparseLsResult &sparse, std::span<const float> importance,
    std::span<const float> threshold, bool selective, std::span<RGB> irradiance,
    std::vector<uint8_t> *important, const ProgressCallback &progress) {
    CheckClusters(clusters, receivers.size(), "SelectiveReconstruction");
    const size_t nc = clusters.size();
    if ((!active.empty() && active.size() != nc) || sparse.meanIrradiance.size() != nc ||
        sparse.offsets.size() != nc + 1 || importance.size() != nc || threshold.size() != nc ||
        irradiance.size() != receivers.size())
        throw std::invalid_argument("SelectiveReconstruction: arrays of different sizes");
    std::vector<uint8_t> imp(nc, 0);
    if (!clusters.sliceOf.empty() && clusters.sliceOf.size() != nc)
        throw std::invalid_argument("SelectiveReconstruction: sliceOf has the wrong size");
    std::vector<int64_t> rays(nc, 0), full(nc, 0);
    detail::ProgressTicker ticker(progress, "irradiance", int64_t(nc));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nc, 4), [&](const tbb::blocked_range<size_t> &br) {
        std::vector<uint32_t> rest;
        std::vector<RGB> vals;
        for (size_t c = br.begin(); c != br.end(); ++c) {
            const Slice s = clusters.range[c];
            if (!IsActive(active, c)) {
                std::fill(irradiance.begin() + s.begin, irradiance.begin() + s.end, RGB());
                continue;
            }
            // Strict "<": epsilon 0 makes every cluster important, even one with M_C = 0.
            const bool accurate = !selective || !(importance[c] < threshold[c]);
            if (!accurate) {
                std::fill(irradiance.begin() + s.begin, irradiance.begin() + s.end,
                          sparse.meanIrradiance[c]);
                continue;
            }
            imp[c] = 1;
            full[c] = s.size();
            // Sparse samples already hold their estimate; estimate the others.
            const uint32_t *sb = sparse.samples.data() + sparse.offsets[c];
            const uint32_t *se = sparse.samples.data() + sparse.offsets[c + 1];
            rest.clear();
            for (uint32_t j = s.begin; j < s.end; ++j) {
                if (sb != se && *sb == j) {
                    irradiance[j] = sparse.values[sb - sparse.samples.data()];
                    ++sb;
                } else {
                    rest.push_back(j);
                }
            }
            if (rest.empty()) continue;
            vals.resize(rest.size());
            rays[c] = estimator.Estimate(receivers, rest, clusters.SliceIndex(c), vals);
            for (size_t k = 0; k < rest.size(); ++k) irradiance[rest[k]] = vals[k];
        }
        ticker.Add(int64_t(br.size()));
    });
    ticker.Finish();
    SelectiveReconstructionStats st;
    for (size_t c = 0; c < nc; ++c) {
        st.shadowRays += rays[c];
        st.irradianceFull += full[c];
        st.importantClusters += imp[c];
    }
    if (important) *important = std::move(imp);
    return st;
}

namespace {

/// Surface clusters of pass 1 as owned arrays (SurfaceClusterView's columns) with their maximal
/// BSSRDF.
struct ClusterArrays {
    std::vector<Slice> range;
    std::vector<Bounds3f> bounds;
    std::vector<uint32_t> object;
    std::vector<float> area;
    std::vector<RGB> maxBssrdf;
    size_t size() const { return range.size(); }
    SurfaceClusterView View() const { return {range, bounds, object, area}; }
};

/// 1 for every object some camera sample lies on; objects with samples but no camera sample
/// count in stats->counts.skippedObjects.
std::vector<uint8_t> ObjectsSeen(const SceneInput &scene, const SurfaceSampleSet &set, Stats *st) {
    std::vector<uint8_t> seen(scene.objects.size(), 0);
    for (const CameraSample &c : scene.cameraSamples) seen[c.object] = 1;
    for (uint32_t o = 0; o < scene.objects.size(); ++o)
        if (!seen[o] && o < set.objects.size() && set.objects[o].count > 0)
            ++st->counts.skippedObjects;
    return seen;
}

/// Step 1: the cut of S = max(surfaceClusters, ceil(N / surfaceClusterSamples)) clusters, N the
/// samples of the seen objects; clusters of objects without camera samples can reach no camera
/// sample (MaxBssrdf 0) and are dropped before anything is computed for them.
ClusterArrays SeenSurfaceClusters(const SampleHierarchy &h, const SurfaceSampleSet &set,
                                  std::span<const uint8_t> objectSeen,
                                  const DualMatrixOptions &options) {
    int64_t seenSamples = 0;
    for (uint32_t o = 0; o < objectSeen.size() && o < set.objects.size(); ++o)
        if (objectSeen[o]) seenSamples += set.objects[o].count;
    const int64_t bySize =
        (seenSamples + options.surfaceClusterSamples - 1) / options.surfaceClusterSamples;
    const int clusterCount = int(std::min<int64_t>(
        std::max<int64_t>(options.surfaceClusters, bySize), std::numeric_limits<int>::max()));
    ClusterArrays c;
    for (uint32_t node : h.SurfaceClusters(clusterCount)) {
        const SampleNode &nd = h.Node(node);
        const uint32_t obj = set.samples[nd.first].object;
        if (obj >= objectSeen.size() || !objectSeen[obj]) continue;
        c.range.push_back({nd.first, nd.first + nd.count});
        c.bounds.push_back(nd.bounds);
        c.object.push_back(obj);
        c.area.push_back(nd.area);
    }
    return c;
}

/// Step 2: the maximal BSSRDF vector and the camera-first culling; returns the clusters that
/// get light work, with their MaxBssrdf.
ClusterArrays CameraFirstCulling(const ClusterArrays &all, const SceneInput &scene,
                                 const CommonOptions &common, const DualMatrixOptions &options) {
    ClusterArrays kept;
    if (all.size() == 0) return kept;
    CameraClusterOptions cco;
    cco.count = options.cameraClusters;
    const CameraClusters cc = BuildCameraClusters(scene.cameraSamples, cco);
    const SurfaceClusterView view = all.View();
    const std::vector<RGB> maxB = MaxBssrdf(view, cc, scene, options.knn);
    // Without selective reconstruction every sample is accurate: nothing is culled.
    const std::vector<uint8_t> keep = RelevantClusters(
        view, maxB, scene, common.exitNormalization, options.relativeThresholds,
        options.selective ? options.cullFraction * options.epsilon : 0.f,
        common.vplClampDistance * common.vplClampDistance);
    for (size_t c = 0; c < all.size(); ++c) {
        if (!keep[c]) continue;
        kept.range.push_back(all.range[c]);
        kept.bounds.push_back(all.bounds[c]);
        kept.object.push_back(all.object[c]);
        kept.area.push_back(all.area[c]);
        kept.maxBssrdf.push_back(maxB[c]);
    }
    return kept;
}

/// Step 4: sparse samples, k(n) of a cluster of n (SparseSampleCount).
SparseLsResult SparseStage(const IrradianceEstimator &estimator, const ReceiverSet &receivers,
                           const SurfaceClusterView &clusters, const CommonOptions &common,
                           const DualMatrixOptions &options) {
    std::vector<uint32_t> counts(clusters.size());
    for (size_t c = 0; c < clusters.size(); ++c)
        counts[c] = SparseSampleCount(clusters.range[c].size(), options.sparseSamples,
                                      options.sparseDensity);
    return SparseLsSampling(estimator, receivers, clusters, counts, MixSeed(common.seed, 2),
                            common.progress);
}

/// Step 5's thresholds (dms/dual_matrix.h, "Floors"): epsilon per cluster, and pass 2's floor
/// in the units of the gather sum.
std::vector<float> PassOneThresholds(const ClusterImportance &imp, std::span<const uint32_t> object,
                                     const SceneInput &scene, const CommonOptions &common,
                                     const DualMatrixOptions &options, float *gatherFloor) {
    const size_t nc = imp.scale.size();
    float lMax = 0, moFloor = 0;
    for (size_t c = 0; c < nc; ++c) {
        lMax = std::max(lMax, imp.scale[c]);
        const float k = ExitFactor(scene.media[scene.objects[object[c]].medium], 1.f,
                                   common.exitNormalization);
        if (k > 0) moFloor = std::max(moFloor, imp.scale[c] / k);
    }
    *gatherFloor = moFloor * options.thresholdFloor;
    std::vector<float> threshold(nc);
    const float minThr = options.epsilon > 0 ? std::numeric_limits<float>::min() : 0.f;
    for (size_t c = 0; c < nc; ++c)
        threshold[c] = options.relativeThresholds
                           ? std::max(options.epsilon *
                                          std::max(imp.scale[c], options.thresholdFloor * lMax),
                                      minThr)
                           : options.epsilon;
    return threshold;
}

}  // namespace

LightToSurfaceResult LightToSurface(const SampleHierarchy &h, const SurfaceSampleSet &set,
                                    const SceneInput &scene, const CommonOptions &common,
                                    const DualMatrixOptions &options, Stats *st) {
    auto tick = [&](const char *stage) {
        if (common.progress) common.progress(stage, 1, 1);
    };
    LightToSurfaceResult out;

    // Steps 1-2, camera first: surface clusters, camera clusters, maximal BSSRDF, culling.
    Timer tSc;
    const std::vector<uint8_t> objectSeen = ObjectsSeen(scene, set, st);
    ClusterArrays kept = CameraFirstCulling(SeenSurfaceClusters(h, set, objectSeen, options),
                                            scene, common, options);
    // The clusters that get light work, their samples packed into the receivers; LightSlice's
    // slices group consecutive clusters by the work.
    detail::PackedReceivers receivers(set.samples, scene, kept.range);
    std::vector<uint32_t> sliceOf;
    const std::vector<Slice> slices = detail::GroupIntoSlices(
        receivers.packed, kept.object,
        detail::SliceTarget(receivers.set.size(), options.lightSliceSamples,
                            options.lightSliceMinSlices),
        &sliceOf);
    const SurfaceClusterView clusters{receivers.packed, kept.bounds, kept.object, kept.area, sliceOf};
    st->seconds.scSampling = tSc.Seconds();
    tick("sc_sampling");

    // Step 3: LightSlice on the remaining samples.
    Timer tSetup;
    auto estimator = detail::MakeEstimator(
        options.exactLights, options.lightClusters, options.lightSliceNeighbours,
        options.lightSliceGlobalFraction, options.lightSliceReps, MixSeed(common.seed, 1), scene,
        common);
    if (clusters.size() > 0) {
        IrradiancePrepareStats prep;
        estimator->Prepare(receivers.set, slices, scene.lights, *scene.visibility, &prep);
        st->rays.lsSetup = prep.shadowRays;
    }
    st->seconds.lsSetup = tSetup.Seconds();
    tick("ls_setup");

    // Step 4: sparse samples.
    Timer tLs;
    SparseLsResult sparse;
    if (clusters.size() > 0) {
        sparse = SparseStage(*estimator, receivers.set, clusters, common, options);
        st->rays.lsSampling = sparse.shadowRays;
    }
    st->seconds.lsSampling = tLs.Seconds();

    // Step 5: importance and selective reconstruction. The irradiance of every sample exists from
    // here on only (pass 1's peak, the LightSlice setup, does not hold it).
    Timer tIrr;
    out.irradiance.assign(set.samples.size(), RGB());
    if (clusters.size() > 0) {
        const ClusterImportance imp = ComputeClusterImportance(
            clusters, kept.maxBssrdf, sparse, scene, common.exitNormalization);
        std::vector<RGB>().swap(kept.maxBssrdf);
        const std::vector<float> threshold =
            PassOneThresholds(imp, kept.object, scene, common, options, &out.gatherFloor);
        std::vector<RGB> packedIrr(receivers.set.size());
        const SelectiveReconstructionStats sel = SelectiveReconstruction(
            *estimator, receivers.set, clusters, {}, sparse, imp.importance, threshold,
            options.selective, packedIrr, nullptr, common.progress);
        st->counts.irradianceFull = sel.irradianceFull;
        st->rays.irradiance = sel.shadowRays;
        for (size_t c = 0; c < clusters.size(); ++c)
            std::copy(packedIrr.begin() + clusters.range[c].begin,
                      packedIrr.begin() + clusters.range[c].end,
                      out.irradiance.begin() + kept.range[c].begin);
    }
    st->counts.shadowRays = st->rays.lsSetup + st->rays.lsSampling + st->rays.irradiance;
    st->seconds.irradiance = tIrr.Seconds();
    return out;
}

}  // namespace dms

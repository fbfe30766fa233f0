// dms/methods/ls_pass.h: Pass 1 of Dual-Matrix Sampling, the Light-to-Surface reconstruction (paper
// Sec. 4.1, Fig. 3), step by step:
//
//   LightToSurface runs the whole pass as DMS does (camera first, dms/dual_matrix.h); its steps
//   are the functions below:
//   1. surface clusters: a cut of the sample hierarchy (SampleHierarchy::SurfaceClusters);
//      every cluster is a contiguous range of samples (a Slice);
//   2. MaxBssrdf: the K nearest camera clusters of each surface cluster (CGAL kd-tree over the
//      camera-cluster centres of the same object), R_d's upper bound at the shortest box-to-box
//      distance, max over the K -> maximal BSSRDF vector; RelevantClusters culls the clusters
//      that cannot matter to any camera sample;
//   3. LightSlice prepared on the remaining samples (IrradianceEstimator::Prepare);
//   4. SparseLsSampling: a few random samples per cluster, evaluated with the cluster's
//      representative lights -> maximal and mean irradiance per cluster;
//   5. ClusterImportance + SelectiveReconstruction: clusters whose estimated maximal
//      contribution is below epsilon take the mean of their sparse samples; every sample of the
//      others gets its own irradiance from the estimator.
//
// Conventions. Irradiance E_j is what IrradianceEstimator returns: W/m^2 after the Fresnel entry
// factor Ft(eta, w_i) (paper Eq. 3). Scalars compared against thresholds are the max channel.
// Cluster inputs are plain spans (index ranges, boxes, objects, areas) so the pass does not
// depend on how the hierarchy stores them. All functions are deterministic for a seed and
// independent of the number of threads (TBB parallel loops over clusters, fixed-order reductions).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <dms/dual_matrix.h>
#include <dms/export.h>
#include <dms/geometry.h>
#include <dms/lights/light_clusters.h>
#include <dms/multiple_scattering.h>
#include <dms/sampling/camera_clusters.h>
#include <dms/sampling/sample_hierarchy.h>
#include <dms/spectrum.h>

namespace dms {

/// Surface clusters of pass 1 as plain arrays, one entry per cluster. `range` indexes the
/// ReceiverSet (samples in hierarchy order); every range must hold samples of `object` only.
struct SurfaceClusterView {
    std::span<const Slice> range;
    std::span<const Bounds3f> bounds;   ///< bounding box of the member positions
    std::span<const uint32_t> object;   ///< TranslucentObject index
    std::span<const float> area;        ///< A_C = sum of the members' A_j, scene units^2
    /// Estimator slice of each cluster (IrradianceEstimator::Estimate's `slice`). Empty: slice c
    /// for cluster c (the estimator was prepared with slices == range).
    std::span<const uint32_t> sliceOf = {};
    size_t size() const { return range.size(); }
    uint32_t SliceIndex(size_t c) const { return sliceOf.empty() ? uint32_t(c) : sliceOf[c]; }
};

/// Output of SparseLsSampling (the "sampled LS matrix" of Fig. 3, collapsed by row sums).
struct SparseLsResult {
    std::vector<RGB> maxIrradiance;   ///< per cluster, component-wise max over its sparse samples
    std::vector<RGB> meanIrradiance;  ///< per cluster, mean over its sparse samples
    /// Cluster c's sparse samples are samples[offsets[c], offsets[c+1]) (ReceiverSet indices,
    /// increasing) with irradiance values[...] - reused by SelectiveReconstruction.
    std::vector<uint32_t> offsets, samples;
    std::vector<RGB> values;
    int64_t shadowRays = 0;
};

/// Step 3 (paper: "we first randomly select a few surface samples in each surface cluster ...
/// evaluated using these representative lights ... take the maximum"). For every cluster c with
/// active[c] != 0 (active may be empty: all active), draws min(sparseSamples, size) distinct
/// members uniformly at random (seeded by (seed, c)) and estimates their irradiance with
/// slice c of `estimator` (which must have been prepared with slices == clusters.range).
/// Inactive clusters get zero max/mean and no samples. Throws std::invalid_argument on
/// sparseSamples < 1 or mismatched sizes.
DMS_EXPORT SparseLsResult SparseLsSampling(const IrradianceEstimator &estimator,
                                           const ReceiverSet &receivers,
                                           const SurfaceClusterView &clusters,
                                           std::span<const uint8_t> active, int sparseSamples,
                                           uint64_t seed);

/// The same with a count per cluster: min(counts[c], size of c) samples of cluster c (0: none,
/// as an inactive cluster), estimated with slice clusters.SliceIndex(c). `progress` (optional) is
/// called with stage "ls_sampling", counted in clusters, from one thread at a time.
DMS_EXPORT SparseLsResult SparseLsSampling(const IrradianceEstimator &estimator,
                                           const ReceiverSet &receivers,
                                           const SurfaceClusterView &clusters,
                                           std::span<const uint32_t> counts, uint64_t seed,
                                           const ProgressCallback &progress = {});

/// Sparse samples of a cluster of n samples (the rule DMS uses, see dms/dual_matrix.h):
///   k(n) = clamp(ceil(density * n), min(2, n), maxSamples)
/// so a cluster keeps about the same fraction of sparse samples whatever its size, never fewer
/// than two (a maximum needs more than one value) and never more than the paper's maxSamples.
DMS_EXPORT uint32_t SparseSampleCount(uint32_t n, int maxSamples, float density);

/// Upper bound of the irradiance any point of `box` can receive from `lights` (W/m^2, RGB, no
/// occlusion, cosines and Fresnel transmittance taken as 1): directional lights give their
/// intensity, point lights intensity / max(dmin^2, clampDistance2) with dmin the distance from
/// the light to the box. +inf if a point light lies inside the box and there is no clamp.
DMS_EXPORT RGB IrradianceUpperBound(std::span<const Vpl> lights, const Bounds3f &box,
                                    float clampDistance2);

/// Camera-first culling (before any light work). Cluster c of object o can matter when
///   relative:  MaxComponent(maxBssrdf_c * A_c / TotalReflectance_o)            >= cull
///   absolute:  ExitFactor_max(o) * MaxComponent(maxBssrdf_c * Ebound_o) * A_c  >= cull
/// The relative form is the fraction of a camera sample's value the cluster could supply if it
/// were lit like the camera sample's own surroundings (the radiance of a uniformly lit half
/// space is ExitFactor * TotalReflectance * E); the absolute form bounds its radiance with
/// Ebound_o = IrradianceUpperBound over o's box. `cull` is the caller's threshold (DMS:
/// cullFraction * epsilon, or that in radiance units); cull <= 0 keeps every cluster whose
/// MaxBssrdf is not 0. Returns one flag per cluster.
DMS_EXPORT std::vector<uint8_t> RelevantClusters(const SurfaceClusterView &clusters,
                                                 std::span<const RGB> maxBssrdf,
                                                 const SceneInput &scene, ExitNormalization norm,
                                                 bool relative, float cull, float clampDistance2);

/// Step 4 (paper Fig. 4). For each surface cluster C on object o: the `knn` camera clusters of
/// object o whose centres are nearest to the centre of C's box (CGAL Orthogonal_k_neighbor_search
/// on a kd-tree per object; fewer if o has fewer), and MaxBssrdf_C = component-wise max over
/// them of profile_o.RdUpperBound(d(box_C, box_cc)), d the shortest box-to-box distance. An
/// object without camera samples gives MaxBssrdf 0 (its clusters can reach no camera sample).
/// The profile of object o is scene.media[scene.objects[o].medium]. Units 1/scene-unit^2.
/// Throws std::invalid_argument on knn < 1 or an object index out of range.
DMS_EXPORT std::vector<RGB> MaxBssrdf(const SurfaceClusterView &clusters,
                                      const CameraClusters &cameraClusters, const SceneInput &scene,
                                      int knn);

/// Importance of the clusters (step 5), the exact form used by DMS:
///   M_C = ExitFactor_max(o) * MaxComponent(MaxBssrdf_C * MaxIrradiance_C) * A_C
/// (component-wise product, then the max channel) with ExitFactor_max(o) = ExitFactor(profile_o,
/// cos 1, norm), the largest exit factor of the object (F_t is largest at normal incidence).
/// M_C is the paper's Eq. 4 bound for the whole cluster seen from its nearest camera cluster, in
/// radiance units (W/(m^2 sr)). `scale` receives, per cluster, the radiance scale of its object
/// used by relative thresholds:
///   L_scale(o) = ExitFactor_max(o) * MaxComponent(TotalReflectance_o * Ebar_o),
///   Ebar_o = sum_C w_C MeanIrradiance_C / sum_C w_C over o's clusters, w_C = MaxComponent(
///   MaxBssrdf_C) * A_C,
/// i.e. the radiance a camera sample of o would see under the (camera-weighted) mean irradiance of
/// o: a "typical pixel value" of the object. 0 for objects without camera samples.
struct ClusterImportance {
    std::vector<float> importance;  ///< M_C
    std::vector<float> scale;       ///< L_scale of the cluster's object
};
DMS_EXPORT ClusterImportance ComputeClusterImportance(const SurfaceClusterView &clusters,
                                                      std::span<const RGB> maxBssrdf,
                                                      const SparseLsResult &sparse,
                                                      const SceneInput &scene,
                                                      ExitNormalization norm);

/// Output of SelectiveReconstruction.
struct SelectiveReconstructionStats {
    int64_t irradianceFull = 0;     ///< samples given their own (accurate) irradiance
    int64_t importantClusters = 0;  ///< clusters reconstructed accurately
    int64_t shadowRays = 0;
};

/// Step 5 (paper: "If the contribution of a surface cluster is too small (smaller than the
/// acceptable error epsilon), we simply average the estimated irradiance values of the selected
/// samples ... For other surface clusters ... we use LightSlice to compute its irradiance").
/// A cluster is important when `!selective` or importance[c] >= threshold[c] (threshold: epsilon
/// in radiance units, or epsilon * scale for relative thresholds; so epsilon 0 makes every
/// cluster important; DMS keeps thresholds positive for epsilon > 0, see dms/dual_matrix.h, so a
/// black object never forces full refinement). Clusters with active[c] == 0 (objects without camera samples) are neither:
/// their samples get 0 and cost nothing. Every sample of an important cluster gets its own
/// estimate (its sparse samples reuse their pass-1 values, which are the same estimates); every
/// sample of an unimportant active cluster gets meanIrradiance[c]. Writes irradiance[j] for the
/// samples of every cluster (others are left untouched). `important` (optional, size clusters)
/// receives the decision per cluster. `progress` (optional): stage "irradiance", counted
/// in clusters.
DMS_EXPORT SelectiveReconstructionStats SelectiveReconstruction(
    const IrradianceEstimator &estimator, const ReceiverSet &receivers,
    const SurfaceClusterView &clusters, std::span<const uint8_t> active,
    const SparseLsResult &sparse, std::span<const float> importance,
    std::span<const float> threshold, bool selective, std::span<RGB> irradiance,
    std::vector<uint8_t> *important = nullptr, const ProgressCallback &progress = {});

/// Output of LightToSurface.
struct LightToSurfaceResult {
    /// Irradiance E_j of every sample of the set (hierarchy order), W/m^2: accurate, a cluster's
    /// sparse mean, or 0 for culled clusters and objects without camera samples.
    std::vector<RGB> irradiance;
    /// The floor of pass 2's relative delta (GatherSettings::floor, units of the gather sum):
    /// thresholdFloor * the scene's largest object scale (dms/dual_matrix.h).
    float gatherFloor = 0;
};

/// Pass 1 of Dual-Matrix Sampling end to end (dms/dual_matrix.h, steps 1-5), camera first: on
/// `samples` (the set `hierarchy` was built on and reordered) and the scene with its gather
/// kernels. Fills stats->seconds.scSampling, lsSetup, lsSampling, irradiance (without the
/// hierarchy refit, which the caller does with the result), stats->rays.*, counts.irradianceFull,
/// skippedObjects and shadowRays; reports progress ("sc_sampling", "ls_setup", "ls_sampling",
/// "irradiance") through common.progress. Deterministic for common.seed, for any thread count.
DMS_EXPORT LightToSurfaceResult LightToSurface(const SampleHierarchy &hierarchy,
                                               const SurfaceSampleSet &samples,
                                               const SceneInput &scene, const CommonOptions &common,
                                               const DualMatrixOptions &options, Stats *stats);

}  // namespace dms

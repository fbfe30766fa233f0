// dms/sampling/surface_samples.h: Poisson-disk surface samples on translucent objects (the rows of the
// Light-to-Surface matrix and the columns of the Surface-to-Camera matrix, paper Sec. 3).
//
// Every method of the library (reference, DMS, Jensen-Buhler, Arbree) runs on one shared
// SurfaceSampleSet, so that comparisons measure the methods and not their discretisations.
//
// Sampler: per object, dense area-uniform candidates on the
// triangles (counter-based random numbers keyed by (seed, object, triangle, k): independent of the
// thread count), then parallel dart throwing on a uniform grid of cell size 2r whose cells are
// processed in 8 parity "phase groups" (Bowers et al. 2010 / Mitsuba's blue-noise sampler, adapted
// to bigger cells): in each round every still-active cell accepts at most one more candidate, so the
// groups interleave fairly; rounds repeat until no cell has an untried candidate. The result is a
// maximal Poisson-disk set with respect to the candidates: no two samples of an object are closer
// than r (Euclidean distance in 3D), and every candidate lies within r of a sample.
//
// Areas: SampleAreas (default: exact restricted Voronoi areas by clipping the triangles with the
// samples' bisector planes; uniform A/N and Monte Carlo on request). sum_j A_j is the object's
// surface area and A_j follows the local density, unlike pbrt-v2's pi (r/2)^2 (~45% dark).
// Measurement and cost: docs/design.md ("Smooth reconstruction"), bench_surface_samples --areas.
//
// Speed: the candidates are ordered by a stable radix sort of (cell, priority) keys; the 26
// neighbour cells of every cell are found by merge joins in linear-index order (no hashing); a
// conflict test visits at most 8 of the 27 cells around a candidate (the ones on the side of its
// half of its cell, pruned by box distance) and reads compact position / occupancy copies. The
// exact areas clip in each triangle's plane with per-point sorted neighbour lists
// (voronoi_areas.h). The sample set is the same as the former hashed-grid / comparison-sort
// implementation's, bit for bit. bench_surface_samples --bunny gives the cost on the issue-11 mesh.
//
// Memory: 32 bytes per SurfaceSample. Generation needs, transiently, 24 bytes per candidate of the
// object being sampled (candidatesPerDisk * kAreaPerSampleFactor / pi ~ 8.6 candidates per sample
// at the default 15 candidates per disk: ~210 bytes per sample of that object), 56 while they are
// sorted (a sorted copy and the 8-byte keys: ~480 bytes per sample) and 36 while darts are thrown
// (the position copy), plus ~150 bytes per grid cell (cells of size 2r, ~0.6 per sample); the exact
// areas need up to ~170 bytes per sample (neighbour lists within 3r, built per chunk).
//
// CGAL (5.5 has no Poisson-disk sampler): CGAL::Kd_tree is a static tree (an insertion invalidates
// it), so it cannot serve as the conflict structure of incremental dart throwing at millions of
// samples; the grid does that. CGAL's Point_set_3 (normal / area / object property maps) exports
// the result (WriteSurfaceSamplesPly); the tests check it with CGAL's Kd_tree and Fuzzy_sphere
// range queries (support/sample_checks.h).
//
// Known limitation (documented, shared by Mitsuba's sampler): the conflict test is Euclidean, so on
// parts thinner than r the two sides suppress each other; their area still goes to the nearest
// sample, so the total stays right.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <dms/export.h>
#include <dms/geometry.h>
#include <dms/scene_input.h>

namespace dms {

struct SceneInput;
struct CommonOptions;
struct Stats;

/// One surface sample. 32 bytes.
struct SurfaceSample {
    Vec3f p;              ///< position on the surface, world space
    Vec3f n;              ///< unit normal pointing out of the medium (interpolated shading normal
                          ///< if the mesh has normals, flipped to the geometric side; else geometric)
    float area = 0;       ///< A_j, the surface area this sample stands for (scene units^2)
    uint32_t object = 0;  ///< index of its TranslucentObject
};

/// Where one object's samples live in SurfaceSampleSet::samples (they are contiguous).
struct ObjectSampleRange {
    uint32_t first = 0;      ///< index of the object's first sample
    uint32_t count = 0;      ///< number of samples (0 if culled or skipped)
    float radius = 0;        ///< Poisson-disk radius used (0 if not sampled)
    double surfaceArea = 0;  ///< area of the object's triangles (computed even when culled)
    bool culled = false;     ///< outside the view frustum: no samples
};

/// The surface samples of a scene: samples sorted by object (object k occupies
/// [objects[k].first, objects[k].first + objects[k].count)). Within an object the order is
/// spatially coherent (Morton order of grid cells) until a SampleHierarchy reorders it.
struct SurfaceSampleSet {
    std::vector<SurfaceSample> samples;
    std::vector<ObjectSampleRange> objects;  ///< one per TranslucentObject

    std::span<const SurfaceSample> ObjectSamples(uint32_t object) const {
        const ObjectSampleRange &o = objects[object];
        return std::span<const SurfaceSample>(samples).subspan(o.first, o.count);
    }
    size_t size() const { return samples.size(); }
};

/// Mean area per sample of a maximal Poisson-disk set of radius r is kAreaPerSampleFactor * r^2
/// (measured for this sampler at the default 15 candidates per disk: 1.79-1.81 on spheres and
/// planes; fewer candidates per disk give a sparser set. The jammed random sequential
/// adsorption limit is pi/(4 * 0.547) = 1.436). Used to turn target counts into radii and to
/// predict counts before generating; actual counts differ by a few percent.
inline constexpr float kAreaPerSampleFactor = 1.8f;

/// How a sample's area A_j is computed. In every mode sum_j A_j is the object's surface area.
enum class SampleAreas {
    /// The exact restricted Voronoi area: the part of the mesh surface closer (Euclidean, 3D) to
    /// the sample than to any other sample of its object, by clipping the triangles with the
    /// bisector planes (default).
    Voronoi,
    /// The object's area divided by its sample count (A/N).
    Uniform,
    /// Monte Carlo Voronoi area: the candidates closest to the sample, each worth
    /// objectArea / candidateCount (relative noise ~ 1/sqrt(8.6) per sample; the former default).
    MonteCarlo
};

struct DMS_EXPORT SurfaceSamplerOptions {
    /// Candidate density: expected number of area-uniform candidates per disk of area pi r^2
    /// (Mitsuba uses 15). Higher: closer to a truly maximal set, more memory and time. The chance
    /// that a disk of radius r holds no candidate (a possible hole of diameter > 2r) is
    /// exp(-candidatesPerDisk).
    float candidatesPerDisk = 15;
    /// All randomness derives from this seed (and the object/triangle indices).
    uint64_t seed = 0;
    /// How the areas A_j are computed.
    SampleAreas areas = SampleAreas::Voronoi;

    bool IsValid(std::string *why) const;
};

/// Surface area of a mesh (sum of triangle areas, computed in double).
DMS_EXPORT double MeshArea(const TriangleMeshView &mesh);
/// World-space bounds of a mesh's referenced vertices.
DMS_EXPORT Bounds3f MeshBounds(const TriangleMeshView &mesh);

/// Poisson-disk samples on one mesh with radius `radius` (> 0, scene units). The samples get
/// `object` as their object index. Deterministic for (mesh, radius, object, options), independent
/// of the number of threads (runs in the caller's TBB arena). Throws std::invalid_argument on a
/// non-positive or non-finite radius, invalid options, bad indices, or a grid too fine to index
/// (an object extent of more than ~5e5 r along one axis).
DMS_EXPORT std::vector<SurfaceSample> SampleMeshPoissonDisk(const TriangleMeshView &mesh,
                                                            float radius, uint32_t object,
                                                            const SurfaceSamplerOptions &options);

/// The Poisson-disk radius of an object under CommonOptions (paper Sec. 3):
/// surfaceSamplesPerObject > 0 gives r = sqrt(area / (kAreaPerSampleFactor * target));
/// else sampleRadius > 0 is used as is; else radiusPerMfp * the smallest mean free path over the
/// channels of `meanFreePath` (DiffusionProfile::MeanFreePath() of the object's medium).
/// Returns 0 for an object of zero area.
DMS_EXPORT float ResolveSampleRadius(double objectArea, float minMeanFreePath,
                                     const CommonOptions &options);

/// Generates the samples of every translucent object of a scene (CommonOptions: radius/count,
/// seed, maxSurfaceSamples, nthreads). Objects whose bounds lie entirely outside
/// scene.frustum (if any) get no samples and are counted in stats->counts.culledObjects.
/// `stats` (optional) also receives seconds.surfaceSamples and counts.surfaceSamples.
/// Throws std::invalid_argument if the expected total exceeds options.maxSurfaceSamples (the
/// message gives the expected count and the memory it would need), or on invalid input.
DMS_EXPORT SurfaceSampleSet GenerateSurfaceSamples(const SceneInput &scene,
                                                   const CommonOptions &options,
                                                   Stats *stats = nullptr);

/// Writes the samples as a binary PLY point cloud (CGAL Point_set_3 with normal, "area" and
/// "object" properties) for inspection. Returns false if the file cannot be written.
DMS_EXPORT bool WriteSurfaceSamplesPly(const SurfaceSampleSet &set, const std::string &path);

}  // namespace dms

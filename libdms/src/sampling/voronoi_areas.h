// Internal: exact restricted Voronoi areas of the surface samples of one object.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <dms/geometry.h>
#include <dms/scene_input.h>

namespace dms::detail {

/// Area of the part of the mesh surface that is closer (Euclidean distance in 3D) to points[i]
/// than to every other point, for every i (the restricted Voronoi diagram of the points on the
/// surface). `radius` is the Poisson-disk radius of the points (sets the search grid; any value
/// > 0 is correct, one near the typical spacing is fast).
///
/// Method: every triangle is split into sub-triangles with edges <= 8 radius; on each, the cell
/// of the point nearest to its centroid is clipped out of it (Sutherland-Hodgman in the
/// triangle's plane, with the lines where the bisector planes of the point's neighbours cut it,
/// in order of distance, stopping at the security radius: a neighbour farther than twice the
/// largest distance from the point to the clipped polygon cannot clip it), and the cells across
/// the clipped polygon's bisector edges are visited in turn (the cells on a convex polygon are
/// connected through their edges), so every cell meeting the sub-triangle is clipped exactly
/// once. The neighbour lists (sorted, complete within 3 radius) are built once per point, from a
/// grid of cell size 3 radius looked up once per grid cell. The first cell of a triangle is that
/// of a point lying on it (`pointTriangles[i]`: the triangle points[i] lies on, optional), which
/// meets it; else (and should that piece be degenerate: the pieces then miss part of the
/// triangle) that of the point nearest to the centroid, found by a greedy walk over the lists
/// from the previous sub-triangle's seed, accepted only when it provably is the nearest (it ends
/// within 1.5 radius), else by a grid search.
/// In double; sum_i area[i] equals the mesh area up to rounding (~1e-12 relative).
/// Deterministic for any thread count (fixed chunks of 64 sub-triangles; pieces are summed per
/// point in sub-triangle order). Runs in the caller's TBB arena.
std::vector<double> RestrictedVoronoiAreas(const TriangleMeshView &mesh,
                                           std::span<const Vec3f> points, float radius,
                                           std::span<const uint32_t> pointTriangles = {});

}  // namespace dms::detail

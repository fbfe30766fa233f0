// dms_pbrt/shapes.h: turns a Shape directive into an object-space triangle mesh.
//
// Supported (pbrt-v4 parameter names and defaults):
//  - "trianglemesh": point3 P (required), integer indices (3 per triangle; may be omitted iff P
//    has exactly 3 points), normal N (per vertex, optional), point2 uv (per vertex, optional).
//  - "plymesh": string filename (required; relative to the directory of the file containing the
//    Shape directive), see ply.h. Loaded once per path and shared (instancing, repeated use).
//  - "sphere": float radius (default 1), centred at the object-space origin, tessellated as a UV
//    sphere with ShapeOptions::sphereRings x sphereSegments (default 64 x 128: 8066 vertices,
//    16128 triangles), with exact per-vertex normals p / radius. zmin/zmax/phimax are refused.
//    Spheres of equal radius share one mesh.
//  - "bilinearmesh": point3 P, integer indices (4 per patch, pbrt-v4 vertex order p00 p10 p01
//    p11; may be omitted iff P has exactly 4 points), normal N, point2 uv. Each patch becomes
//    the triangles (p00 p10 p11) and (p00 p11 p01) (exact for planar patches).
// Triangles with a repeated index or zero area are skipped and counted (a warning); indices out
// of range, mismatched N/uv counts, non-finite values and meshes with no triangle left are
// SceneErrors at the parameter (or the directive).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/paramdict.h>
#include <dms_pbrt/ply.h>
#include <dms_pbrt/scene_description.h>

namespace dms::pbrt {

struct ShapeOptions {
    int sphereRings = 64;      ///< latitude bands of a tessellated sphere (>= 2)
    int sphereSegments = 128;  ///< longitude segments of a tessellated sphere (>= 3)
    PlyOptions ply;            ///< limits for PLY files
    bool IsValid(std::string *why) const {
        if (sphereRings < 2 || sphereSegments < 3 || sphereRings > 4096 || sphereSegments > 8192) {
            if (why) *why = "ShapeOptions: sphereRings must be in [2, 4096], sphereSegments in [3, 8192]";
            return false;
        }
        return ply.IsValid(why);
    }
};

/// Result of CreateShapeMesh.
struct ShapeMeshResult {
    std::shared_ptr<const TriangleMesh> mesh;
    size_t degenerateSkipped = 0;       ///< zero-area / repeated-index triangles removed
    std::vector<std::string> warnings;  ///< "file:line:col: warning: ..." lines
    bool fromCache = false;             ///< a mesh (PLY, sphere) created by an earlier Shape
};

/// Meshes already created in one parse, shared between Shape directives: PLY files by resolved
/// path, spheres by radius and tessellation (key "sphere:..."). Shared meshes are immutable.
using PlyMeshCache = std::map<std::string, ShapeMeshResult>;

/// Creates the mesh of Shape `name` from its parameters (reads and marks them; the caller calls
/// ReportUnused). `includingFile` is the path of the file containing the directive (for
/// relative PLY names). Throws SceneError for an unknown shape or invalid parameters/geometry.
ShapeMeshResult CreateShapeMesh(const std::string &name, const ParameterDictionary &params,
                                const FileLoc &loc, const std::string &includingFile,
                                const ShapeOptions &opts, PlyMeshCache *plyCache = nullptr);

/// A UV sphere of `radius` about the origin: 2 poles + (rings - 1) * segments vertices,
/// 2 * segments * (rings - 1) outward-facing (counter-clockwise) triangles, normals p / radius.
TriangleMesh MakeSphereMesh(float radius, int rings, int segments);

/// Removes triangles with a repeated index or zero area (computed in double). Returns the count.
size_t RemoveDegenerateTriangles(TriangleMesh &mesh);

}  // namespace dms::pbrt

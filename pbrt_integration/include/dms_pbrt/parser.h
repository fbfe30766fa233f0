// dms_pbrt/parser.h: the pbrt-v4 scene-format subset parser (tokenizer + directives).
//
// Produces a SceneDescription: entities (camera, film, sampler, integrator, filter, materials,
// lights, area lights) with their parameters, transforms and locations, and shapes already
// tessellated into object-space triangle meshes. Entity parameters are validated later by the
// host's Create() functions (through ParameterDictionary); shape parameters are validated here.
// The supported directives and what is refused are listed in docs/scene-format.md.
//
// Every error is a SceneError whose what() is "file:line:col: error: message" (or
// "file: error: message" without a position). Nothing is printed.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

#include <dms_pbrt/scene_description.h>
#include <dms_pbrt/shapes.h>

namespace dms::pbrt {

struct ParseOptions {
    /// Unknown Shape parameters become warnings instead of errors (--permissive). Entity
    /// parameters are checked by the host, which passes the same flag to ReportUnused().
    bool permissive = false;
    /// Receives each warning line ("file:line:col: warning: ...") as it happens; may be empty.
    /// All warnings are also collected in SceneDescription::warnings.
    std::function<void(const std::string &)> warning;
    /// Scene files (main and Included) larger than this are refused.
    size_t maxFileBytes = size_t(1) << 30;
    /// A parameter list with more values than this is refused with the memory it would need
    /// (e.g. a trianglemesh with more than 1e8 indices).
    size_t maxParameterValues = 100'000'000;
    /// The total number of triangles of all distinct meshes (shared PLY/sphere meshes and
    /// instances count once) above which the scene is refused with the memory it would need.
    size_t maxTotalTriangles = 500'000'000;
    /// Nested Include/Import deeper than this is refused (cycles are detected regardless).
    int maxIncludeDepth = 32;
    /// Tessellation and PLY limits.
    ShapeOptions shapes;

    bool IsValid(std::string *why) const {
        if (maxFileBytes == 0 || maxParameterValues == 0 || maxTotalTriangles == 0 ||
            maxIncludeDepth < 1) {
            if (why) *why = "ParseOptions: limits must be positive";
            return false;
        }
        return shapes.IsValid(why);
    }
};

/// Parses the scene file at `path` (Includes relative to the including file).
/// Throws SceneError (and std::invalid_argument for invalid options).
SceneDescription ParseSceneFile(const std::string &path, const ParseOptions &opts = {});

/// Parses scene text. `pseudoFilename` names it in locations and is the base for relative
/// Include/PLY paths (its directory; "" means the current directory).
SceneDescription ParseSceneString(std::string_view text, const std::string &pseudoFilename,
                                  const ParseOptions &opts = {});

}  // namespace dms::pbrt

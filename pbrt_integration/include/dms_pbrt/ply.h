// dms_pbrt/ply.h: a PLY (Stanford polygon file) reader for "plymesh" shapes.
//
// Formats: ascii 1.0, binary_little_endian 1.0, binary_big_endian 1.0. Element "vertex" with
// properties x y z (required), nx ny nz (optional, all three), and u v / s t / texture_u
// texture_v / texture_s texture_t (optional); element "face" with a list property
// "vertex_indices" (or "vertex_index"). Triangles are kept, quads (v0 v1 v2 v3, in cyclic order)
// are split into (v0 v1 v2) and (v0 v2 v3); faces with other vertex counts are skipped and
// counted. Any other element or property is read over and ignored. Property types: char/int8,
// uchar/uint8, short/int16, ushort/uint16, int/int32, uint/uint32, float/float32,
// double/float64.
//
// Compressed ".ply.gz" files are decompressed with zlib first (same limits).
// Robustness (untrusted input): every read is bounds-checked; element counts are checked against
// the bytes left in the file before anything is allocated (a binary element needs at least its
// fixed-size bytes, an ASCII value at least 2 bytes); indices are checked against the vertex
// count; non-finite coordinates are refused. Errors are SceneError with "file:line:col" for
// header problems and ASCII data, "file" alone for binary data.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <dms/geometry.h>

namespace dms::pbrt {

struct PlyOptions {
    size_t maxFileBytes = size_t(4) << 30;  ///< larger files are refused before reading
    size_t maxVertices = size_t(1) << 31;   ///< element counts above these are refused ...
    size_t maxFaces = size_t(1) << 31;      ///< ... (uint32 indices), whatever the file size
    bool IsValid(std::string *why) const {
        if (maxFileBytes == 0 || maxVertices == 0 || maxFaces == 0) {
            if (why) *why = "PlyOptions limits must be positive";
            return false;
        }
        return true;
    }
};

struct PlyMesh {
    std::vector<Vec3f> p;                 ///< positions
    std::vector<Vec3f> n;                 ///< per-vertex normals, or empty
    std::vector<std::array<float, 2>> uv; ///< per-vertex texture coordinates, or empty
    std::vector<uint32_t> indices;        ///< 3 per triangle
    size_t quadCount = 0;                 ///< quads split into two triangles
    size_t skippedFaces = 0;              ///< faces with < 3 or > 4 vertices (ignored)
};

/// Parses PLY data held in memory; `filename` is only used in error messages.
/// Throws SceneError on any malformed, truncated or inconsistent input.
PlyMesh ParsePly(std::string_view data, const std::string &filename, const PlyOptions &opts = {});

/// Decompresses gzip data (one or more concatenated members, through zlib). Throws SceneError
/// ("filename: error: ...") for data that is not gzip, truncated or corrupt, or that would
/// decompress to more than `maxBytes` (checked while inflating: nothing larger is allocated).
std::string GunzipLimited(std::string_view data, size_t maxBytes, const std::string &filename);

/// ParsePly of gzip-compressed PLY data: decompressed under opts.maxFileBytes (the same limit
/// as an uncompressed file), then parsed with the same checks. Errors as ParsePly/GunzipLimited
/// (positions refer to the decompressed text).
PlyMesh ParsePlyGzip(std::string_view data, const std::string &filename, const PlyOptions &opts = {});

/// Reads and parses a PLY file; a name ending in ".gz" is gzip-decompressed first (ParsePlyGzip;
/// the compressed file and the decompressed data are both held to opts.maxFileBytes). Throws
/// SceneError ("path: error: ...") if it cannot be read, is too large, or malformed.
PlyMesh ReadPly(const std::string &path, const PlyOptions &opts = {});

}  // namespace dms::pbrt

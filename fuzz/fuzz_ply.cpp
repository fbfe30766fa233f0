// Fuzzes the PLY reader (binary little/big endian and ASCII, and gzip-compressed PLY: input
// starting with the gzip magic bytes goes through ParsePlyGzip): malformed input must throw
// SceneError, never crash or allocate without bound.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/ply.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    dms::pbrt::PlyOptions opts;
    opts.maxVertices = 1 << 22;
    opts.maxFaces = 1 << 22;
    opts.maxFileBytes = size_t(64) << 20;  // decompressed-size limit for gzip input
    std::string_view bytes(reinterpret_cast<const char *>(data), size);
    try {
        if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b)
            dms::pbrt::ParsePlyGzip(bytes, "fuzz.ply.gz", opts);
        else
            dms::pbrt::ParsePly(bytes, "fuzz.ply", opts);
    } catch (const dms::pbrt::SceneError &) {
    }
    return 0;
}

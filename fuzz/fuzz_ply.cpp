// Fuzzes the PLY reader (binary little/big endian and ASCII): malformed input must throw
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
    try {
        dms::pbrt::ParsePly(std::string_view(reinterpret_cast<const char *>(data), size),
                            "fuzz.ply", opts);
    } catch (const dms::pbrt::SceneError &) {
    }
    return 0;
}

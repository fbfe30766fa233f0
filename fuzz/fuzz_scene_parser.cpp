// Fuzzes the pbrt-v4 scene tokenizer and parser: any input must either parse or throw
// SceneError; never crash, hang, leak or allocate without bound.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <dms_pbrt/parser.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    dms::pbrt::ParseOptions opts;
    opts.maxParameterValues = 1 << 20;  // keep single inputs small and fast
    opts.shapes.ply.maxVertices = 1 << 20;
    opts.shapes.ply.maxFaces = 1 << 20;
    std::string_view text(reinterpret_cast<const char *>(data), size);
    try {
        // A pseudo file name in a directory that does not exist: Include/plymesh paths in the
        // input resolve under it and fail cleanly instead of reading the machine's files.
        dms::pbrt::ParseSceneString(text, "/nonexistent-fuzz-dir/input.pbrt", opts);
    } catch (const dms::pbrt::SceneError &) {
    }
    return 0;
}

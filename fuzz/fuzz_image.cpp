// Fuzzes the image readers (OpenEXR, Radiance .hdr, PFM, PNG) behind dms::pbrt::ReadImage:
// truncated or corrupt data must throw ImageError, never crash, hang or allocate beyond
// kMaxImageBytes.
//
// Input layout: byte 0 selects the format (value % 4: 0 = .exr, 1 = .hdr, 2 = .pfm, 3 = .png);
// the remaining bytes are the file. ReadImage takes a path, so the bytes are written to one
// temporary file per process (in /dev/shm when it exists, else $TMPDIR or /tmp), overwritten by
// every input and removed at exit.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

#include <dms_pbrt/image.h>

namespace {

std::string TempBase() {
    if (access("/dev/shm", W_OK) == 0) return "/dev/shm";
    const char *t = std::getenv("TMPDIR");
    return t && *t ? t : "/tmp";
}

struct TempFiles {
    std::string paths[4];
    TempFiles() {
        static const char *kExt[4] = {".exr", ".hdr", ".pfm", ".png"};
        const std::string base = TempBase() + "/dms_fuzz_image_" + std::to_string(getpid());
        for (int i = 0; i < 4; ++i) paths[i] = base + kExt[i];
    }
    ~TempFiles() {
        for (const std::string &p : paths) std::remove(p.c_str());
    }
};

TempFiles &Files() {
    static TempFiles files;
    return files;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size < 1) return 0;
    const std::string &path = Files().paths[data[0] % 4];
    FILE *f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();  // the harness itself is broken: make it loud
    if (size > 1 && std::fwrite(data + 1, 1, size - 1, f) != size - 1) std::abort();
    std::fclose(f);
    try {
        dms::pbrt::Image img = dms::pbrt::ReadImage(path);
        // Touch every pixel so a reader that claims a size it did not fill is caught by ASan.
        if (img.pixels.size() != size_t(img.width) * size_t(img.height)) std::abort();
        volatile int64_t nonFinite = dms::pbrt::CountNonFinite(img);
        (void)nonFinite;
    } catch (const dms::pbrt::ImageError &) {
    }
    return 0;
}

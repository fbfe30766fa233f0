// Replays every input kept under fuzz/regressions/<target>/ (crashers the fuzzers found, now
// fixed), the seed corpus under fuzz/corpus/<target>/ and the tests' .pbrt/.ply files through
// the same entry points as the libFuzzer targets in fuzz/, so they are checked in the default suite (and under ASan/UBSan by
// scripts/test-sanitize.sh). Each input must either parse or throw the reader's error type with
// a non-empty "file...: error: ..." message; anything else (a crash, another exception) fails.
#include <dms_pbrt/image.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/ply.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace dms::pbrt;

const fs::path kFuzzDir = fs::path(DMS_TEST_DATA_DIR) / ".." / "fuzz";

std::vector<fs::path> Inputs(const std::string &target) {
    std::vector<fs::path> out;
    for (const char *kind : {"regressions", "corpus"}) {
        fs::path d = kFuzzDir / kind / target;
        if (!fs::is_directory(d)) continue;
        for (const auto &e : fs::directory_iterator(d))
            if (e.is_regular_file() && e.path().filename().string()[0] != '.') out.push_back(e.path());
    }
    // The checked-in inputs the fuzzers are seeded with (scripts/fuzz.sh) as well.
    const fs::path tests(DMS_TEST_DATA_DIR);
    const char *ext = target == "scene_parser" ? ".pbrt" : target == "ply" ? ".ply" : nullptr;
    if (ext)
        for (const auto &e : fs::recursive_directory_iterator(tests))
            if (e.is_regular_file() && e.file_size() < (256 << 10) &&
                (e.path().extension() == ext ||
                 (target == "ply" && e.path().string().ends_with(".ply.gz"))))
                out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

std::string Slurp(const fs::path &p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Same options as fuzz/fuzz_scene_parser.cpp.
void ParseScene(const std::string &text) {
    ParseOptions opts;
    opts.maxParameterValues = 1 << 20;
    opts.shapes.ply.maxVertices = 1 << 20;
    opts.shapes.ply.maxFaces = 1 << 20;
    try {
        ParseSceneString(text, "/nonexistent-fuzz-dir/input.pbrt", opts);
    } catch (const SceneError &e) {
        EXPECT_NE(std::string(e.what()).find("error:"), std::string::npos) << e.what();
    }
}

TEST(FuzzRegressions, SceneParser) {
    std::vector<fs::path> in = Inputs("scene_parser");
    if (in.empty()) GTEST_SKIP() << "no inputs under " << kFuzzDir;
    for (const fs::path &p : in) {
        SCOPED_TRACE(p.string());
        ParseScene(Slurp(p));
    }
}

TEST(FuzzRegressions, Ply) {
    std::vector<fs::path> in = Inputs("ply");
    if (in.empty()) GTEST_SKIP() << "no inputs under " << kFuzzDir;
    for (const fs::path &p : in) {
        SCOPED_TRACE(p.string());
        // Same options and dispatch as fuzz/fuzz_ply.cpp (gzip magic -> ParsePlyGzip).
        PlyOptions opts;
        opts.maxVertices = 1 << 22;
        opts.maxFaces = 1 << 22;
        opts.maxFileBytes = size_t(64) << 20;
        const std::string bytes = Slurp(p);
        try {
            if (bytes.size() >= 2 && uint8_t(bytes[0]) == 0x1f && uint8_t(bytes[1]) == 0x8b)
                ParsePlyGzip(bytes, "fuzz.ply.gz", opts);
            else
                ParsePly(bytes, "fuzz.ply", opts);
        } catch (const SceneError &e) {
            EXPECT_NE(std::string(e.what()).find("error:"), std::string::npos) << e.what();
        }
    }
}

// fuzz/fuzz_image.cpp's layout: byte 0 % 4 picks .exr/.hdr/.pfm/.png, the rest is the file.
TEST(FuzzRegressions, Image) {
    std::vector<fs::path> in = Inputs("image");
    if (in.empty()) GTEST_SKIP() << "no inputs under " << kFuzzDir;
    static const char *kExt[4] = {".exr", ".hdr", ".pfm", ".png"};
    const fs::path tmp = fs::temp_directory_path() / ("dms_fuzz_regr_" + std::to_string(getpid()));
    fs::create_directories(tmp);
    for (const fs::path &p : in) {
        SCOPED_TRACE(p.string());
        std::string bytes = Slurp(p);
        if (bytes.empty()) continue;
        fs::path file = tmp / (std::string("input") + kExt[uint8_t(bytes[0]) % 4]);
        {
            std::ofstream out(file, std::ios::binary | std::ios::trunc);
            out.write(bytes.data() + 1, std::streamsize(bytes.size() - 1));
        }
        // The generated seeds (fuzz/make_image_corpus.py) are valid images named
        // "<format>_..._<W>x<H>": they must decode, at that size.
        int w = 0, h = 0;
        const std::string name = p.filename().string();
        const bool seed = p.parent_path().parent_path().filename() == "corpus" &&
                          std::sscanf(name.substr(name.rfind('_') + 1).c_str(), "%dx%d", &w, &h) == 2;
        try {
            Image img = ReadImage(file.string());
            EXPECT_EQ(img.pixels.size(), size_t(img.width) * size_t(img.height));
            if (seed) {
                EXPECT_EQ(img.width, w);
                EXPECT_EQ(img.height, h);
                EXPECT_EQ(CountNonFinite(img), 0);
            }
        } catch (const ImageError &e) {
            EXPECT_FALSE(seed) << "a valid seed image failed to decode: " << e.what();
            EXPECT_NE(std::string(e.what()).find("error:"), std::string::npos) << e.what();
        }
    }
    fs::remove_all(tmp);
}

}  // namespace

// Image I/O (dms_pbrt/image.h): EXR/PFM roundtrips, PNG preview decoded with libpng, the
// Radiance .hdr reader on hand-written RGBE files, bad files (truncated, corrupt, huge) and
// atomic writes.
#include <dms_pbrt/image.h>

#include <gtest/gtest.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <ImfTiledRgbaFile.h>
#include <png.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "shared_data.h"

using namespace dms;
using namespace dms::pbrt;
namespace fs = std::filesystem;

namespace {

// A fresh directory per test.
class ImagesTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("dms_test_images_" + std::to_string(getpid()) + "_" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string P(const std::string &name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

std::vector<uint8_t> ReadBytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string &path, const std::vector<uint8_t> &b) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(b.data()), std::streamsize(b.size()));
}

Image TestImage(int w, int h, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> U(-2.f, 50.f);
    Image img(w, h);
    for (RGB &c : img.pixels) c = RGB(U(rng), U(rng) * 1e-3f, U(rng) * 1e4f);
    return img;
}

int CountTempFiles(const fs::path &dir) {
    int n = 0;
    for (const auto &e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
    return n;
}

// Decodes a PNG with libpng (8-bit RGB) independently of ReadImage.
std::vector<uint8_t> DecodePng(const std::string &path, int *w, int *h) {
    png_image png;
    std::memset(&png, 0, sizeof(png));
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str())) return {};
    png.format = PNG_FORMAT_RGB;
    std::vector<uint8_t> buf(PNG_IMAGE_SIZE(png));
    if (!png_image_finish_read(&png, nullptr, buf.data(), 0, nullptr)) return {};
    *w = int(png.width);
    *h = int(png.height);
    return buf;
}

uint8_t ExpectedSrgb8(double linear) {
    double v = std::min(std::max(linear, 0.0), 1.0);
    double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
    return uint8_t(std::lround(s * 255));
}

// RGBE bytes of a value that is exactly representable: m * 2^(e - 136).
std::array<uint8_t, 4> Rgbe(uint8_t r, uint8_t g, uint8_t b, uint8_t e) { return {r, g, b, e}; }

std::string HdrHeader(int w, int h) {
    return "#?RADIANCE\n# test\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n-Y " + std::to_string(h) +
           " +X " + std::to_string(w) + "\n";
}

// Checks that reading `path` throws an ImageError naming the file.
void ExpectImageError(const std::string &path, const std::string &needle = "") {
    try {
        Image img = ReadImage(path);
        ADD_FAILURE() << "no error reading " << path << " (" << img.width << "x" << img.height
                      << ")";
    } catch (const ImageError &e) {
        EXPECT_EQ(e.File(), path);
        EXPECT_EQ(std::string(e.what()), path + ": error: " + e.Message());
        if (!needle.empty()) {
            EXPECT_NE(e.Message().find(needle), std::string::npos) << e.what();
        }
    }
}

}  // namespace

TEST(Image, BasicsAndLimits) {
    Image img(3, 2, RGB(1, 2, 3));
    EXPECT_EQ(img.pixels.size(), 6u);
    img.At(2, 1) = RGB(7);
    EXPECT_EQ(img.pixels[5], RGB(7));
    std::string why;
    EXPECT_TRUE(ImageDimensionsOk(1920, 1080, &why));
    EXPECT_FALSE(ImageDimensionsOk(1000000, 1000000, &why));
    EXPECT_NE(why.find("GiB"), std::string::npos) << why;
    EXPECT_FALSE(ImageDimensionsOk(0, 10, &why));
    EXPECT_THROW(Image(1 << 20, 1 << 20), std::invalid_argument);
    ImageError e("a.exr", "boom");
    EXPECT_STREQ(e.what(), "a.exr: error: boom");
    WriteOptions opts;
    EXPECT_TRUE(opts.IsValid(&why));
    opts.exposure = NAN;
    EXPECT_FALSE(opts.IsValid(&why));
}

TEST(Image, NonFiniteCountAndReplace) {
    Image img(4, 1, RGB(1));
    img.At(0, 0).g = NAN;
    img.At(2, 0) = RGB(INFINITY, -INFINITY, 2);
    EXPECT_EQ(CountNonFinite(img), 2);
    EXPECT_EQ(ReplaceNonFinite(img, 0.5f), 2);
    EXPECT_EQ(CountNonFinite(img), 0);
    EXPECT_EQ(img.At(0, 0), RGB(1, 0.5f, 1));
    EXPECT_EQ(img.At(2, 0), RGB(0.5f, 0.5f, 2));
    EXPECT_FLOAT_EQ(SrgbToLinear(LinearToSrgb(0.3f)), 0.3f);
}

TEST_F(ImagesTest, ExrRoundtripIsExact) {
    Image img = TestImage(37, 23, 1);
    img.At(0, 0) = RGB(1e-30f, 3.4e38f, -0.f);
    WriteImage(img, P("a.exr"));
    Image back = ReadImage(P("a.exr"));
    ASSERT_EQ(back.width, 37);
    ASSERT_EQ(back.height, 23);
    for (size_t i = 0; i < img.pixels.size(); ++i) ASSERT_EQ(back.pixels[i], img.pixels[i]) << i;
    EXPECT_EQ(CountTempFiles(dir_), 0);
    // Upper-case extension works too.
    WriteImage(img, P("b.EXR"));
    EXPECT_EQ(ReadImage(P("b.EXR")).pixels, img.pixels);
}

TEST_F(ImagesTest, ExrVariants) {
    // Half RGBA scanline with an offset data window, written by OpenEXR's RGBA interface.
    {
        Imath::Box2i display({0, 0}, {9, 9}), data({2, 3}, {6, 5});  // 5 x 3
        Imf::RgbaOutputFile out(P("half.exr").c_str(), display, data, Imf::WRITE_RGBA);
        std::vector<Imf::Rgba> px(15);
        for (int i = 0; i < 15; ++i)
            px[size_t(i)] = Imf::Rgba(half(i * 0.5f), half(1.f), half(-i), half(0.25f));
        out.setFrameBuffer(px.data() - 2 - 3 * 5, 1, 5);
        out.writePixels(3);
    }
    Image h = ReadImage(P("half.exr"));
    ASSERT_EQ(h.width, 5);
    ASSERT_EQ(h.height, 3);
    EXPECT_EQ(h.At(3, 1), RGB(4.f, 1.f, -8.f));  // pixel 8
    // Tiled RGB.
    {
        Imf::TiledRgbaOutputFile out(P("tiled.exr").c_str(), 20, 13, 8, 8, Imf::ONE_LEVEL,
                                     Imf::ROUND_DOWN, Imf::WRITE_RGB);
        std::vector<Imf::Rgba> px(20 * 13);
        for (int i = 0; i < 20 * 13; ++i)
            px[size_t(i)] = Imf::Rgba(half(float(i % 20)), half(float(i / 20)), half(2.f));
        out.setFrameBuffer(px.data(), 1, 20);
        out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
    }
    Image t = ReadImage(P("tiled.exr"));
    ASSERT_EQ(t.width, 20);
    ASSERT_EQ(t.height, 13);
    EXPECT_EQ(t.At(17, 11), RGB(17.f, 11.f, 2.f));
    // Y only (float): grey.
    {
        Imf::Header header(4, 2);
        header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
        std::vector<float> y = {0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 0.125f};
        Imf::FrameBuffer fb;
        fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char *>(y.data()), sizeof(float),
                                  4 * sizeof(float)));
        Imf::OutputFile out(P("y.exr").c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(2);
    }
    Image g = ReadImage(P("y.exr"));
    ASSERT_EQ(g.width, 4);
    EXPECT_EQ(g.At(3, 1), RGB(0.125f));
    EXPECT_EQ(g.At(1, 0), RGB(1.f));
    // Only an unrelated channel: a clear error listing the channels.
    {
        Imf::Header header(2, 2);
        header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
        std::vector<float> z(4, 1.f);
        Imf::FrameBuffer fb;
        fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char *>(z.data()), sizeof(float),
                                  2 * sizeof(float)));
        Imf::OutputFile out(P("z.exr").c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(2);
    }
    ExpectImageError(P("z.exr"), "channels: Z");
}

TEST_F(ImagesTest, PfmRoundtripIsExact) {
    Image img = TestImage(9, 4, 2);
    WriteImage(img, P("a.pfm"));
    Image back = ReadImage(P("a.pfm"));
    ASSERT_EQ(back.width, 9);
    ASSERT_EQ(back.height, 4);
    EXPECT_EQ(back.pixels, img.pixels);
    const auto bytes = ReadBytes(P("a.pfm"));
    ASSERT_GT(bytes.size(), 5u);
    WriteBytes(P("t.pfm"), std::vector<uint8_t>(bytes.begin(), bytes.end() - 5));
    ExpectImageError(P("t.pfm"), "truncated");
}

TEST_F(ImagesTest, PngPreviewIsTonemappedSrgb) {
    Image img(5, 3, RGB(0));
    img.At(0, 0) = RGB(0.5f, 0.25f, 1.f);
    img.At(1, 0) = RGB(7.f, -1.f, 0.001f);
    img.At(4, 2) = RGB(0.18f, 0.02f, 0.9f);
    WriteImage(img, P("a.png"));
    int w = 0, h = 0;
    auto px = DecodePng(P("a.png"), &w, &h);
    ASSERT_EQ(w, 5);
    ASSERT_EQ(h, 3);
    ASSERT_EQ(px.size(), 45u);
    EXPECT_EQ(px[0], 188);  // 0.5 linear -> 0.7354 sRGB
    EXPECT_EQ(px[0], ExpectedSrgb8(0.5));
    EXPECT_EQ(px[1], ExpectedSrgb8(0.25));
    EXPECT_EQ(px[2], 255);
    EXPECT_EQ(px[3], 255);  // clamped
    EXPECT_EQ(px[4], 0);
    EXPECT_EQ(px[5], ExpectedSrgb8(0.001));
    const size_t last = 3 * (2 * 5 + 4);
    EXPECT_EQ(px[last + 0], ExpectedSrgb8(0.18));
    EXPECT_EQ(px[last + 1], ExpectedSrgb8(0.02));
    EXPECT_EQ(px[last + 2], ExpectedSrgb8(0.9));
    // Exposure scales before the OETF.
    WriteOptions opts;
    opts.exposure = 2;
    WriteImage(img, P("b.png"), opts);
    px = DecodePng(P("b.png"), &w, &h);
    ASSERT_EQ(px.size(), 45u);
    EXPECT_EQ(px[1], ExpectedSrgb8(0.5));
    EXPECT_EQ(px[last + 0], ExpectedSrgb8(0.36));
    // ReadImage decodes PNG back to linear.
    Image back = ReadImage(P("a.png"));
    EXPECT_NEAR(back.At(0, 0).r, 0.5f, 0.003f);
}

TEST_F(ImagesTest, HdrFlatAndRle) {
    // Flat: width 4 (< 8 is never RLE-encoded).
    {
        std::string s = HdrHeader(4, 2);
        std::vector<uint8_t> b(s.begin(), s.end());
        for (int i = 0; i < 8; ++i) {
            auto p = i == 5 ? Rgbe(0, 0, 0, 0)
                            : Rgbe(128, uint8_t(64 + i), 32, uint8_t(129 + i % 2));
            b.insert(b.end(), p.begin(), p.end());
        }
        WriteBytes(P("flat.hdr"), b);
    }
    Image f = ReadImage(P("flat.hdr"));
    ASSERT_EQ(f.width, 4);
    ASSERT_EQ(f.height, 2);
    EXPECT_EQ(f.At(0, 0), RGB(1.f, 0.5f, 0.25f));               // e = 129: m / 128
    EXPECT_EQ(f.At(3, 0), RGB(2.f, 67.f / 64.f, 0.5f));         // i = 3, e = 130: m / 64
    EXPECT_EQ(f.At(1, 1), RGB(0.f));                            // i = 5: e = 0
    // New-style RLE: width 16, each channel mixes runs and literals.
    const int w = 16, h = 3;
    std::vector<std::array<uint8_t, 4>> expected(size_t(w * h));
    std::string s = HdrHeader(w, h);
    std::vector<uint8_t> b(s.begin(), s.end());
    for (int y = 0; y < h; ++y) {
        b.insert(b.end(), {2, 2, uint8_t(w >> 8), uint8_t(w & 0xff)});
        for (int c = 0; c < 4; ++c) {
            // run of 10 copies, then 6 literals
            uint8_t runValue = c == 3 ? uint8_t(128 + y) : uint8_t(10 * (c + 1));
            b.push_back(128 + 10);
            b.push_back(runValue);
            b.push_back(6);
            for (int x = 10; x < 16; ++x) b.push_back(c == 3 ? uint8_t(130) : uint8_t(x + c + y));
            for (int x = 0; x < w; ++x)
                expected[size_t(y * w + x)][size_t(c)] =
                    x < 10 ? runValue : (c == 3 ? uint8_t(130) : uint8_t(x + c + y));
        }
    }
    WriteBytes(P("rle.hdr"), b);
    Image r = ReadImage(P("rle.hdr"));
    ASSERT_EQ(r.width, w);
    ASSERT_EQ(r.height, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const auto &e = expected[size_t(y * w + x)];
            float scale = std::ldexp(1.f, int(e[3]) - 136);
            ASSERT_EQ(r.At(x, y), RGB(e[0] * scale, e[1] * scale, e[2] * scale)) << x << "," << y;
        }
    // Truncated inside the RLE data, and a run that overflows the row.
    std::vector<uint8_t> t(b.begin(), b.end() - 3);
    WriteBytes(P("trunc.hdr"), t);
    ExpectImageError(P("trunc.hdr"), "truncated");
    std::vector<uint8_t> bad = b;
    bad[s.size() + 4] = 128 + 40;  // first run of row 0 longer than the row
    WriteBytes(P("overflow.hdr"), bad);
    ExpectImageError(P("overflow.hdr"), "corrupt");
}

TEST_F(ImagesTest, CorruptHdrPfmPngNeverCrash) {
    // Seeds: an RLE .hdr (as in HdrFlatAndRle), a PFM and a PNG; random byte edits and
    // truncations give an ImageError naming the file or a consistent image.
    const int w = 24, h = 6;
    std::string hs = HdrHeader(w, h);
    std::vector<uint8_t> hdr(hs.begin(), hs.end());
    for (int y = 0; y < h; ++y) {
        hdr.insert(hdr.end(), {2, 2, 0, uint8_t(w)});
        for (int c = 0; c < 4; ++c) {
            hdr.insert(hdr.end(), {128 + 12, uint8_t(100 + c), 12});
            for (int x = 0; x < 12; ++x) hdr.push_back(uint8_t(x * 7 + c + y));
        }
    }
    WriteBytes(P("seed.hdr"), hdr);
    WriteImage(TestImage(13, 7, 8), P("seed.pfm"));
    Image small = TestImage(13, 7, 8);
    for (RGB &c : small.pixels) c = c * 0.01f;
    WriteImage(small, P("seed.png"));
    const std::vector<std::pair<std::string, std::vector<uint8_t>>> seeds = {
        {".hdr", hdr}, {".pfm", ReadBytes(P("seed.pfm"))}, {".png", ReadBytes(P("seed.png"))}};
    std::mt19937 rng(5);
    for (const auto &[ext, good] : seeds) {
        ASSERT_NO_THROW(ReadImage(P("seed" + ext))) << ext;
        int errors = 0;
        for (int trial = 0; trial < 150; ++trial) {
            auto bad = good;
            for (int k = 0; k < 3; ++k) bad[rng() % bad.size()] = uint8_t(rng());
            if (trial % 4 == 0) bad.resize(rng() % bad.size());
            const std::string f = P("bad" + ext);
            WriteBytes(f, bad);
            try {
                Image r = ReadImage(f);
                EXPECT_EQ(r.pixels.size(), size_t(r.width) * size_t(r.height));
            } catch (const ImageError &e) {
                EXPECT_EQ(e.File(), f);
                ++errors;
            }
        }
        EXPECT_GT(errors, 0) << ext;
    }
}

TEST_F(ImagesTest, HdrBadHeadersAndHugeSizes) {
    WriteBytes(P("nomagic.hdr"), {'P', '6', '\n'});
    ExpectImageError(P("nomagic.hdr"), "#?");
    std::string xyze = "#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n";
    WriteBytes(P("xyze.hdr"), std::vector<uint8_t>(xyze.begin(), xyze.end()));
    ExpectImageError(P("xyze.hdr"), "xyze");
    std::string orient = "#?RADIANCE\n\n+X 1 -Y 1\n";
    WriteBytes(P("orient.hdr"), std::vector<uint8_t>(orient.begin(), orient.end()));
    ExpectImageError(P("orient.hdr"), "resolution");
    std::string huge = HdrHeader(100000, 100000) + "xxxx";
    WriteBytes(P("huge.hdr"), std::vector<uint8_t>(huge.begin(), huge.end()));
    ExpectImageError(P("huge.hdr"), "GiB");
    std::string noend = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n";
    WriteBytes(P("noend.hdr"), std::vector<uint8_t>(noend.begin(), noend.end()));
    ExpectImageError(P("noend.hdr"), "truncated");
    ExpectImageError(P("missing.hdr"), "not found");
    ExpectImageError(P("file.tga"), "");
}

TEST_F(ImagesTest, SharedEnvironmentMapReads) {
    if (dms_test::SharedData("envmaps").empty()) GTEST_SKIP() << dms_test::SharedDataMissing("envmaps");
    fs::path envs = dms_test::SharedDataDir() / "envmaps";
    std::vector<fs::path> files;
    if (fs::is_directory(envs))
        for (const auto &e : fs::directory_iterator(envs))
            if (e.path().extension() == ".hdr") files.push_back(e.path());
    if (files.empty()) GTEST_SKIP() << "no .hdr files in " << envs;
    for (const auto &f : files) {
        Image img = ReadImage(f.string());
        EXPECT_EQ(img.width, 1024) << f;
        EXPECT_EQ(img.height, 512) << f;
        EXPECT_EQ(CountNonFinite(img), 0);
        double sum = 0;
        for (const RGB &c : img.pixels) {
            ASSERT_GE(std::min(c.r, std::min(c.g, c.b)), 0.f);
            sum += Luminance(c);
        }
        EXPECT_GT(sum / double(img.pixels.size()), 1e-3) << f;
    }
}

TEST_F(ImagesTest, TruncatedAndCorruptExrNeverCrash) {
    Image img = TestImage(64, 40, 3);
    WriteImage(img, P("good.exr"));
    const auto good = ReadBytes(P("good.exr"));
    ASSERT_GT(good.size(), 1000u);
    // Every truncation must fail with an ImageError naming the file.
    for (size_t len : {size_t(0), size_t(3), size_t(8), size_t(40), size_t(200), good.size() / 2,
                       good.size() - 100, good.size() - 1}) {
        std::vector<uint8_t> t(good.begin(), good.begin() + std::ptrdiff_t(len));
        WriteBytes(P("trunc.exr"), t);
        SCOPED_TRACE(len);
        ExpectImageError(P("trunc.exr"));
    }
    // Corrupt bytes: an ImageError or a correctly sized image, never a crash.
    std::mt19937 rng(11);
    int errors = 0;
    for (int trial = 0; trial < 60; ++trial) {
        auto bad = good;
        for (int k = 0; k < 4; ++k) bad[rng() % bad.size()] = uint8_t(rng());
        if (trial % 3 == 0) bad[rng() % 400] = uint8_t(rng());  // hit the header more often
        WriteBytes(P("bad.exr"), bad);
        try {
            Image r = ReadImage(P("bad.exr"));
            EXPECT_EQ(r.pixels.size(), size_t(r.width) * size_t(r.height));
        } catch (const ImageError &e) {
            EXPECT_EQ(e.File(), P("bad.exr"));
            ++errors;
        }
    }
    EXPECT_GT(errors, 0);
    WriteBytes(P("text.exr"), {'h', 'e', 'l', 'l', 'o'});
    ExpectImageError(P("text.exr"));
}

TEST_F(ImagesTest, ExrWithHugeDataWindowIsRefused) {
    {
        Imath::Box2i window({0, 0}, {199999, 199999});
        Imf::Header header(window, window);
        header.channels().insert("R", Imf::Channel(Imf::HALF));
        header.channels().insert("G", Imf::Channel(Imf::HALF));
        header.channels().insert("B", Imf::Channel(Imf::HALF));
        Imf::OutputFile out(P("huge.exr").c_str(), header);  // no pixels written
    }
    ExpectImageError(P("huge.exr"), "GiB");
}

TEST_F(ImagesTest, FailedWritesLeaveDestinationUntouched) {
    const std::string dest = P("out.exr");
    Image img = TestImage(8, 8, 4);
    WriteImage(img, dest);
    const auto before = ReadBytes(dest);
    // Non-finite pixel: refused, nothing replaced.
    Image nan = img;
    nan.At(3, 3).g = NAN;
    try {
        WriteImage(nan, dest);
        ADD_FAILURE() << "NaN image was written";
    } catch (const ImageError &e) {
        EXPECT_EQ(e.File(), dest);
        EXPECT_NE(e.Message().find("non-finite"), std::string::npos);
    }
    Image inf = img;
    inf.At(0, 7).r = INFINITY;
    EXPECT_THROW(WriteImage(inf, P("out.png")), ImageError);
    EXPECT_FALSE(fs::exists(P("out.png")));
    // Inconsistent image, bad options, unsupported extension.
    Image broken = img;
    broken.pixels.pop_back();
    EXPECT_THROW(WriteImage(broken, dest), ImageError);
    WriteOptions opts;
    opts.exposure = -1;
    EXPECT_THROW(WriteImage(img, P("out.png"), opts), ImageError);
    EXPECT_THROW(WriteImage(img, P("out.jpg")), ImageError);
    EXPECT_EQ(ReadBytes(dest), before);
    EXPECT_EQ(CountTempFiles(dir_), 0);
    // Missing directory: an error naming the file.
    const std::string nowhere = P("no/such/dir/out.exr");
    try {
        WriteImage(img, nowhere);
        ADD_FAILURE();
    } catch (const ImageError &e) {
        EXPECT_EQ(e.File(), nowhere);
    }
    // The destination is a directory: rename fails, the temp file is removed.
    fs::create_directories(P("isdir.exr"));
    fs::create_directories(P("isdir.exr/keep"));
    EXPECT_THROW(WriteImage(img, P("isdir.exr")), ImageError);
    EXPECT_TRUE(fs::is_directory(P("isdir.exr/keep")));
    EXPECT_EQ(CountTempFiles(dir_), 0);
    // A successful write replaces the file atomically and leaves no temporary.
    Image other = TestImage(8, 8, 5);
    WriteImage(other, dest);
    EXPECT_EQ(ReadImage(dest).pixels, other.pixels);
    EXPECT_EQ(CountTempFiles(dir_), 0);
}

// PLY reader: ASCII / binary little and big endian, quads, normals, uv, other elements and
// property types; truncated, corrupt and absurd files (never a crash or a huge allocation).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/ply.h>

#include "shared_data.h"

using namespace dms;
using namespace dms::pbrt;
namespace fs = std::filesystem;

namespace {

const std::string kScenes = std::string(DMS_TEST_DATA_DIR) + "/scenes";

std::string ReadAll(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string PlyError(const std::string &data) {
    try {
        ParsePly(data, "m.ply");
    } catch (const SceneError &e) {
        return e.what();
    }
    return "no error";
}

// The unit quad fixture: 4 vertices, 1 quad -> 2 triangles, normals +z, uv = (x, y).
void ExpectUnitQuad(const PlyMesh &m) {
    ASSERT_EQ(m.p.size(), 4u);
    EXPECT_EQ(m.p[2].x, 1.f);
    EXPECT_EQ(m.p[2].y, 1.f);
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(m.quadCount, 1u);
    ASSERT_EQ(m.n.size(), 4u);
    EXPECT_EQ(m.n[3].z, 1.f);
    ASSERT_EQ(m.uv.size(), 4u);
    EXPECT_EQ(m.uv[1][0], 1.f);
    EXPECT_EQ(m.uv[3][1], 1.f);
}

std::string BinaryTriangle(bool little, int nVerts = 3, int nFaces = 1) {
    std::string h = "ply\nformat " + std::string(little ? "binary_little_endian" : "binary_big_endian") +
                    " 1.0\nelement vertex " + std::to_string(nVerts) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(nFaces) + "\nproperty list uchar int vertex_indices\nend_header\n";
    auto put = [&](const void *p, size_t n) {
        std::string b(static_cast<const char *>(p), n);
        if (!little) std::reverse(b.begin(), b.end());
        h += b;
    };
    float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (float f : v) put(&f, 4);
    uint8_t c = 3;
    h += char(c);
    for (int i : {0, 1, 2}) put(&i, 4);
    return h;
}

}  // namespace

TEST(Ply, FixturesAsciiLittleBigEndianAgree) {
    ExpectUnitQuad(ReadPly(kScenes + "/quad_ascii.ply"));
    ExpectUnitQuad(ReadPly(kScenes + "/quad_le.ply"));
    ExpectUnitQuad(ReadPly(kScenes + "/quad_be.ply"));
}

TEST(Ply, DoublesSmallIndexTypesStNamesAndPolygonSkipped) {
    PlyMesh m = ReadPly(kScenes + "/tri_double.ply");
    ASSERT_EQ(m.p.size(), 5u);
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(m.skippedFaces, 1u);  // the pentagon
    EXPECT_TRUE(m.n.empty());
    ASSERT_EQ(m.uv.size(), 5u);     // "s t" names
    EXPECT_FLOAT_EQ(m.uv[4][1], 1.f);
    EXPECT_FLOAT_EQ(m.uv[2][0], 1.f);
}

TEST(Ply, InMemoryBinaryBothEndiannesses) {
    for (bool little : {true, false}) {
        PlyMesh m = ParsePly(BinaryTriangle(little), "t.ply");
        ASSERT_EQ(m.p.size(), 3u);
        EXPECT_EQ(m.p[1].x, 1.f);
        EXPECT_EQ(m.p[2].y, 1.f);
        EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
    }
}

TEST(Ply, CrlfHeaderAndCommentsAccepted) {
    std::string a = "ply\r\nformat ascii 1.0\r\ncomment hi\r\nobj_info x\r\nelement vertex 3\r\n"
                    "property float x\r\nproperty float y\r\nproperty float z\r\nelement face 1\r\n"
                    "property list uchar uint vertex_indices\r\nend_header\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n";
    PlyMesh m = ParsePly(a, "crlf.ply");
    EXPECT_EQ(m.indices.size(), 3u);
}

TEST(Ply, TruncatedAtEveryByteNeverCrashes) {
    // Every prefix of valid binary and ASCII files either fails with a SceneError or (if only
    // trailing data after the last element is cut) parses.
    for (const std::string &f : {std::string("quad_le.ply"), std::string("quad_ascii.ply"),
                                 std::string("tri_double.ply")}) {
        std::string full = ReadAll(kScenes + "/" + f);
        ASSERT_FALSE(full.empty());
        for (size_t n = 0; n < full.size(); ++n) {
            try {
                ParsePly(std::string_view(full).substr(0, n), f);
                // A prefix can only parse if it ends inside trailing whitespace of ASCII data.
                EXPECT_GE(n + 2, full.size()) << f << " prefix " << n << " parsed";
            } catch (const SceneError &) {
            }
        }
    }
}

TEST(Ply, CorruptHeaders) {
    EXPECT_NE(PlyError("").find("not a PLY file"), std::string::npos);
    EXPECT_NE(PlyError("PLY\n").find("not a PLY file"), std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 2.0\nend_header\n").find("bad PLY format line"), std::string::npos);
    EXPECT_NE(PlyError("ply\nformat binary_middle_endian 1.0\nend_header\n").find("unknown PLY format"),
              std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n").find("bad element count"),
              std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 1.0\nproperty float x\nend_header\n").find("before any element"),
              std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n")
                  .find("unknown PLY property type"),
              std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n")
                  .find("lacks x, y or z"),
              std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 0\nproperty list float int vertex_indices\nend_header\n")
                  .find("list count type must be an integer"),
              std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 0\nproperty int flags\nend_header\n")
                  .find("lacks a \"vertex_indices\" list"),
              std::string::npos);
    EXPECT_NE(PlyError("ply\nelement vertex 0\nend_header\n").find("no format line"), std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 1.0\nbogus line\nend_header\n").find("unexpected PLY header line"),
              std::string::npos);
    EXPECT_NE(PlyError("ply\nformat ascii 1.0\n" + std::string(10000, 'x') + "\n").find("too long"),
              std::string::npos);
    EXPECT_NE(PlyError("\x1f\x8b\x08").find("gzip"), std::string::npos);
    // Header errors carry the header line.
    EXPECT_EQ(PlyError("ply\nformat ascii 1.0\nelement vertex abc\n").rfind("m.ply:3:1: error: ", 0), 0u);
}

TEST(Ply, AbsurdCountsRefusedBeforeAllocation) {
    // 2e9 vertices declared in a file of a few hundred bytes: refused by the size check.
    std::string big = BinaryTriangle(true, 2000000000, 1);
    std::string e = PlyError(big);
    EXPECT_NE(e.find("more data than the file holds"), std::string::npos) << e;
    // Over the hard limit regardless of file size.
    std::string huge = BinaryTriangle(true, 3, 1);
    huge.replace(huge.find("face 1"), 6, "face 99999999999");
    EXPECT_NE(PlyError(huge).find("more than the limit"), std::string::npos);
    // A list length that cannot fit in the rest of the file.
    std::string lst = BinaryTriangle(true);
    lst[lst.size() - 13] = char(250);  // the face's count byte
    EXPECT_NE(PlyError(lst).find("runs past the end of the file"), std::string::npos) << PlyError(lst);
    // ASCII: counts vs bytes too.
    std::string a = "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n0 0 0\n";
    EXPECT_NE(PlyError(a).find("more data than the file holds"), std::string::npos);
}

TEST(Ply, BadDataValues) {
    std::string h = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    EXPECT_NE(PlyError(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").find("vertex index 3 out of range"),
              std::string::npos);
    EXPECT_NE(PlyError(h + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n").find("vertex index -1 out of range"),
              std::string::npos);
    EXPECT_EQ(PlyError(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n").rfind("m.ply:13:7: error: ", 0), 0u)
        << PlyError(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n");
    EXPECT_NE(PlyError(h + "0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n").find("invalid number \"x\""), std::string::npos);
    EXPECT_NE(PlyError(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n").find("non-integer"), std::string::npos);
    EXPECT_NE(PlyError(h + "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n").find("negative list length"), std::string::npos);
    EXPECT_NE(PlyError(h + "0 0 0\n1 0 0\n").find("more data than the file holds"), std::string::npos);
    EXPECT_NE(PlyError(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1").find("truncated ASCII"), std::string::npos);
    // Binary: a NaN coordinate.
    std::string b = BinaryTriangle(true);
    float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&b[b.find("end_header\n") + 11 + 4], &nan, 4);
    EXPECT_NE(PlyError(b).find("vertex 0 has a non-finite coordinate"), std::string::npos);
    // Binary out-of-range index: no line, byte offset in the message.
    std::string c = BinaryTriangle(true);
    int bad = 7;
    std::memcpy(&c[c.size() - 4], &bad, 4);
    std::string e = PlyError(c);
    EXPECT_EQ(e.rfind("m.ply: error: face 0: vertex index 7 out of range", 0), 0u) << e;
}

TEST(Ply, RandomByteFlipsNeverCrash) {
    const std::string base = ReadAll(kScenes + "/quad_le.ply");
    const std::string baseA = ReadAll(kScenes + "/quad_ascii.ply");
    uint64_t s = 99;
    auto rnd = [&]() {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return uint32_t(s >> 33);
    };
    for (int it = 0; it < 4000; ++it) {
        std::string d = (it & 1) ? base : baseA;
        for (int k = 0; k < 1 + int(rnd() % 3); ++k) d[rnd() % d.size()] = char(rnd() & 0xff);
        try {
            PlyMesh m = ParsePly(d, "f.ply");
            for (uint32_t i : m.indices) ASSERT_LT(i, m.p.size());
        } catch (const SceneError &) {
        }
    }
}

TEST(Ply, MissingFileAndGz) {
    try {
        ReadPly(kScenes + "/nope.ply");
        FAIL();
    } catch (const SceneError &e) {
        EXPECT_EQ(std::string(e.what()), kScenes + "/nope.ply: error: cannot open PLY file: no such file");
    }
    EXPECT_THROW(ReadPly(kScenes + "/mesh.ply.gz"), SceneError);
}

TEST(Ply, SharedStanfordMeshes) {
    const fs::path f = dms_test::SharedData("meshes/stanford_dragon_100k.ply");
    if (f.empty()) GTEST_SKIP() << dms_test::SharedDataMissing("meshes/stanford_dragon_100k.ply");
    PlyMesh m = ReadPly(f.string());
    EXPECT_GT(m.indices.size() / 3, 99000u);
    for (uint32_t i : m.indices) ASSERT_LT(i, m.p.size());
}

// pbrt-v4 scenes understood: pbrt-v4's integrator names and parameters, the Film / Sampler /
// PixelFilter / Camera parameters (used, or noted as not used), pixel filters, compressed PLY,
// textures (constant, checkerboard, scale, mix, imagemap), the subsurface reflectance/mfp
// inversion, and that misspelt names still fail with file:line:col.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <dms/diffusion/media.h>
#include <dms_pbrt/beam_diffusion.h>
#include <dms_pbrt/camera.h>
#include <dms_pbrt/filter.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/image.h>
#include <dms_pbrt/integrator.h>
#include <dms_pbrt/materials.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/ply.h>
#include <dms_pbrt/textures.h>

using namespace dms;
using namespace dms::pbrt;
namespace fs = std::filesystem;

namespace {

const std::string kTestDir = DMS_TEST_DATA_DIR;

SceneDescription Parse(const std::string &text, const std::string &file = "test.pbrt") {
    return ParseSceneString(text, file);
}

template <typename F>
std::string ErrorOf(F &&f) {
    try {
        f();
    } catch (const SceneError &e) {
        return e.what();
    }
    ADD_FAILURE() << "no SceneError";
    return "";
}

bool Contains(const std::string &s, const std::string &sub) { return s.find(sub) != std::string::npos; }

int CountNotes(const std::vector<std::string> &v) {
    int n = 0;
    for (const auto &s : v) n += Contains(s, ": note: ");
    return n;
}

std::string Join(const std::vector<std::string> &v) {
    std::string s;
    for (const auto &x : v) s += x + "\n";
    return s;
}

// pbrt-v4's type of each integrator parameter (for writing them in a scene).
std::string TypedValue(const std::string &name) {
    static const std::map<std::string, std::string> t = {
        {"maxdepth", "integer"}, {"lightsampler", "string"}, {"regularize", "bool"},
        {"samplelights", "bool"}, {"samplebsdf", "bool"}, {"visualizestrategies", "bool"},
        {"visualizeweights", "bool"}, {"bootstrapsamples", "integer"}, {"chains", "integer"},
        {"mutationsperpixel", "integer"}, {"largestepprobability", "float"}, {"sigma", "float"},
        {"cossample", "bool"}, {"maxdistance", "float"}, {"photonsperiteration", "integer"},
        {"radius", "float"}, {"seed", "integer"}, {"function", "string"}, {"filename", "string"},
        {"skipbad", "bool"}, {"imagefilename", "string"}};
    const std::string &ty = t.at(name);
    std::string v = ty == "integer" ? "3" : ty == "float" ? "0.5" : ty == "bool" ? "true" : "\"x\"";
    return "\"" + ty + " " + name + "\" " + v;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Integrators

TEST(PbrtV4Integrators, EveryNameRendersWithTheDefaultMethodAndOneNote) {
    for (const auto &[name, params] : PbrtV4IntegratorParameters()) {
        SCOPED_TRACE(name);
        std::string text = "Integrator \"" + name + "\"";
        for (const std::string &p : params) {
            text += ' ';
            text += TypedValue(p);
        }
        SceneDescription s = Parse(text + "\nWorldBegin\n");
        std::vector<std::string> w;
        auto integ = SubsurfaceIntegrator::Create(s.integrator, "", false, &w);
        ASSERT_TRUE(integ);
        EXPECT_EQ(integ->Settings().method, Method::DualMatrix);
        ASSERT_EQ(w.size(), 1u) << Join(w);
        EXPECT_EQ(w[0].rfind("test.pbrt:1:1: note: Integrator \"" + name + "\"", 0), 0u) << w[0];
        EXPECT_TRUE(Contains(w[0], "rendering with the method \"dms\"")) << w[0];
        for (const std::string &p : params) EXPECT_TRUE(Contains(w[0], " " + p + "\"")) << p << ": " << w[0];
    }
    // --method picks the method; the note says which.
    SceneDescription s = Parse("Integrator \"volpath\" \"integer maxdepth\" 16\nWorldBegin\n");
    std::vector<std::string> w;
    auto integ = SubsurfaceIntegrator::Create(s.integrator, "jb", false, &w);
    EXPECT_EQ(integ->Settings().method, Method::JensenBuhler);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_TRUE(Contains(w[0], "method \"jb\"; not used: \"integer maxdepth\"")) << w[0];
    // Our own parameters still work next to a pbrt-v4 name.
    SceneDescription s2 = Parse("Integrator \"path\" \"integer envvpls\" 7\nWorldBegin\n");
    w.clear();
    EXPECT_EQ(SubsurfaceIntegrator::Create(s2.integrator, "", false, &w)->Settings().vpl.envVpls, 7);
}

TEST(PbrtV4Integrators, TyposStayErrors) {
    SceneDescription s = Parse("\n  Integrator \"volpth\"\nWorldBegin\n");
    EXPECT_EQ(ErrorOf([&] { SubsurfaceIntegrator::Create(s.integrator, "", false, nullptr); })
                  .rfind("test.pbrt:2:3: error: unknown integrator \"volpth\"", 0),
              0u);
    // A parameter of another pbrt-v4 integrator, or a misspelt one, is unknown for this one.
    SceneDescription s2 = Parse("Integrator \"volpath\" \"integer chains\" 3\nWorldBegin\n");
    EXPECT_EQ(ErrorOf([&] { SubsurfaceIntegrator::Create(s2.integrator, "", false, nullptr); }),
              "test.pbrt:1:22: error: unknown parameter \"integer chains\" for Integrator \"volpath\"");
    SceneDescription s3 = Parse("Integrator \"volpath\" \"integer maxdpeth\" 3\nWorldBegin\n");
    EXPECT_TRUE(Contains(ErrorOf([&] { SubsurfaceIntegrator::Create(s3.integrator, "", false, nullptr); }),
                         "test.pbrt:1:22: error: unknown parameter \"integer maxdpeth\""));
}

// ---------------------------------------------------------------------------------------------
// Film, Camera, Sampler

TEST(PbrtV4Film, IsoAndExposureScaleTheImageTheRestIsNoted) {
    SceneDescription s = Parse(
        "Camera \"perspective\" \"float shutteropen\" 0.25 \"float shutterclose\" 0.75\n"
        "Film \"rgb\" \"float iso\" 400 \"bool savefp16\" false \"float maxcomponentvalue\" 10\n"
        "  \"float diagonal\" 35 \"string sensor\" \"canon_eos_100d\" \"float whitebalance\" 5000\n"
        "WorldBegin\n");
    std::vector<std::string> notes;
    Film f = Film::Create(s.film, &notes, PerspectiveCamera::ShutterExposure(s.camera));
    EXPECT_FLOAT_EQ(f.options.exposureTime, 0.5f);
    EXPECT_FLOAT_EQ(f.options.iso, 400.f);
    EXPECT_FLOAT_EQ(f.options.ImagingRatio(), 2.f);  // pbrt-v4: exposure time * ISO / 100
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_EQ(notes[0].rfind("test.pbrt:2:1: note: Film \"rgb\": not used by this renderer: ", 0), 0u) << notes[0];
    for (const char *p : {"bool savefp16", "float maxcomponentvalue", "float diagonal", "string sensor",
                          "float whitebalance"})
        EXPECT_TRUE(Contains(notes[0], p)) << p;
    EXPECT_NO_THROW(s.film.parameters.ReportUnused(false, "Film"));
    // Defaults: ratio 1; the default sensor and white balance are not noted.
    SceneDescription d = Parse("Film \"rgb\" \"string sensor\" \"cie1931\" \"float whitebalance\" 0\nWorldBegin\n");
    notes.clear();
    Film fd = Film::Create(d.film, &notes, PerspectiveCamera::ShutterExposure(d.camera));
    EXPECT_FLOAT_EQ(fd.options.ImagingRatio(), 1.f);
    EXPECT_TRUE(notes.empty()) << Join(notes);
    EXPECT_NO_THROW(d.film.parameters.ReportUnused(false, "Film"));
    // Our "exposuretime" overrides the shutter.
    SceneDescription e = Parse("Film \"rgb\" \"float exposuretime\" 3 \"float iso\" 50\nWorldBegin\n");
    EXPECT_FLOAT_EQ(Film::Create(e.film, nullptr, 1.f).options.ImagingRatio(), 1.5f);
    // Bad values and typos.
    SceneDescription b = Parse("Film \"rgb\" \"float iso\" -1\nWorldBegin\n");
    EXPECT_EQ(ErrorOf([&] { Film::Create(b.film); }), "test.pbrt:1:12: error: \"iso\" must be positive and finite");
    SceneDescription t = Parse("Film \"rgb\" \"float isoo\" 100\nWorldBegin\n");
    Film::Create(t.film);
    EXPECT_EQ(ErrorOf([&] { t.film.parameters.ReportUnused(false, "Film \"rgb\""); }),
              "test.pbrt:1:12: error: unknown parameter \"float isoo\" for Film \"rgb\"");
    SceneDescription z = Parse("Camera \"perspective\" \"float shutteropen\" 1 \"float shutterclose\" 1\nWorldBegin\n");
    EXPECT_TRUE(Contains(ErrorOf([&] { PerspectiveCamera::ShutterExposure(z.camera); }), "shutter does not open"));
}

TEST(PbrtV4Camera, FocalDistanceNotedLensStillRefused) {
    SceneDescription s = Parse("Camera \"perspective\" \"float fov\" 40 \"float focaldistance\" 3 \"float lensradius\" 0\nWorldBegin\n");
    Film film;
    std::vector<std::string> notes;
    PerspectiveCamera::Create(s.camera, film, &notes);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_TRUE(Contains(notes[0], "note: Camera \"perspective\": not used by this renderer (no lens): \"float focaldistance\""));
    EXPECT_NO_THROW(s.camera.parameters.ReportUnused(false, "Camera"));
    SceneDescription l = Parse("Camera \"perspective\" \"float lensradius\" 0.1\nWorldBegin\n");
    EXPECT_TRUE(Contains(ErrorOf([&] { PerspectiveCamera::Create(l.camera, film); }), "depth of field"));
}

TEST(PbrtV4Sampler, EverySamplerAndItsParameters) {
    struct Case {
        std::string text;
        int spp;
        std::vector<std::string> noted;
    };
    const Case cases[] = {
        {"\"zsobol\" \"integer pixelsamples\" 8 \"integer seed\" 3 \"string randomization\" \"owen\"", 8, {"integer seed", "string randomization"}},
        {"\"paddedsobol\" \"string randomization\" \"none\"", 16, {"string randomization"}},
        {"\"halton\" \"integer pixelsamples\" 1024", 1024, {}},
        {"\"sobol\" \"integer pixelsamples\" 32 \"integer seed\" 1", 32, {"integer seed"}},
        {"\"pmj02bn\" \"integer pixelsamples\" 64", 64, {}},
        {"\"independent\"", 4, {}},  // pbrt-v4's default for "independent"
        {"\"stratified\" \"integer xsamples\" 2 \"integer ysamples\" 3 \"bool jitter\" false", 6, {"bool jitter"}},
    };
    for (const Case &c : cases) {
        SCOPED_TRACE(c.text);
        SceneDescription s = Parse("Sampler " + c.text + "\nWorldBegin\n");
        std::vector<std::string> notes;
        EXPECT_EQ(SamplerPixelSamples(s.sampler, &notes), c.spp);
        EXPECT_NO_THROW(s.sampler.parameters.ReportUnused(false, "Sampler"));
        EXPECT_EQ(notes.size(), c.noted.empty() ? 0u : 1u) << Join(notes);
        for (const auto &n : c.noted) EXPECT_TRUE(Contains(Join(notes), n)) << n;
    }
    SceneDescription bad = Parse("Sampler \"sobl\"\nWorldBegin\n");
    EXPECT_EQ(ErrorOf([&] { SamplerPixelSamples(bad.sampler, nullptr); }).rfind("test.pbrt:1:1: error: unknown sampler \"sobl\"", 0), 0u);
    SceneDescription typo = Parse("Sampler \"halton\" \"integer pixelsample\" 4\nWorldBegin\n");
    SamplerPixelSamples(typo.sampler, nullptr);
    EXPECT_TRUE(Contains(ErrorOf([&] { typo.sampler.parameters.ReportUnused(false, "Sampler"); }),
                         "test.pbrt:1:18: error: unknown parameter \"integer pixelsample\""));
}

// ---------------------------------------------------------------------------------------------
// Pixel filters

namespace {
// Moments of the sampled offsets (stratified u) against the filter's own moments by
// independent quadrature of the formula.
void ExpectFilterDistribution(const PixelFilter &f, double radius,
                              const std::function<double(double)> &f1d) {
    const int n = 1 << 16;
    double m1 = 0, m2 = 0, maxAbs = 0;
    for (int i = 0; i < n; ++i) {
        float x = f.Sample((float(i) + 0.5f) / n, 0.5f)[0];
        m1 += x;
        m2 += double(x) * x;
        maxAbs = std::max(maxAbs, std::abs(double(x)));
    }
    m1 /= n;
    m2 /= n;
    double w = 0, w2 = 0;
    const int q = 200000;
    for (int i = 0; i < q; ++i) {
        double x = -radius + (i + 0.5) * 2 * radius / q;
        w += f1d(x);
        w2 += f1d(x) * x * x;
    }
    EXPECT_NEAR(m1, 0, 1e-4);
    EXPECT_NEAR(m2, w2 / w, 2e-4 * (w2 / w));
    EXPECT_LE(maxAbs, radius);
}
}  // namespace

TEST(PbrtV4Filter, GaussianBoxTriangleDistributions) {
    // pbrt-v4's default: gaussian, radius 1.5, sigma 0.5.
    SceneDescription s = Parse("WorldBegin\n");
    std::vector<std::string> notes;
    PixelFilter def = PixelFilter::Create(s.filter, &notes);
    EXPECT_TRUE(notes.empty());
    EXPECT_EQ(def.Options().type, PixelFilterOptions::Type::Gaussian);
    EXPECT_FLOAT_EQ(def.Options().xRadius, 1.5f);
    EXPECT_FLOAT_EQ(def.Options().sigma, 0.5f);
    auto gauss = [](double x, double sig, double r) {
        auto g = [&](double t) { return std::exp(-t * t / (2 * sig * sig)); };
        return std::max(0.0, g(x) - g(r));
    };
    ExpectFilterDistribution(def, 1.5, [&](double x) { return gauss(x, 0.5, 1.5); });
    EXPECT_NEAR(def.Evaluate(1.5f, 0.f), 0.f, 1e-7);
    SceneDescription g2 = Parse("PixelFilter \"gaussian\" \"float xradius\" 2 \"float yradius\" 1 \"float sigma\" 0.8\nWorldBegin\n");
    PixelFilter gf = PixelFilter::Create(g2.filter, nullptr);
    EXPECT_NO_THROW(g2.filter.parameters.ReportUnused(false, "PixelFilter"));
    ExpectFilterDistribution(gf, 2.0, [&](double x) { return gauss(x, 0.8, 2.0); });
    EXPECT_LE(std::abs(gf.Sample(0.3f, 0.9999f)[1]), 1.f);
    // Box, radius 0.5: the offset is u - 0.5 (uniform over the pixel).
    SceneDescription b = Parse("PixelFilter \"box\"\nWorldBegin\n");
    PixelFilter box = PixelFilter::Create(b.filter, nullptr);
    for (float u : {0.f, 0.1f, 0.5f, 0.77f, 0.999f}) EXPECT_NEAR(box.Sample(u, u)[0], u - 0.5f, 1e-6f);
    SceneDescription t = Parse("PixelFilter \"triangle\" \"float xradius\" 1\nWorldBegin\n");
    PixelFilter tri = PixelFilter::Create(t.filter, nullptr);
    ExpectFilterDistribution(tri, 1.0, [](double x) { return std::max(0.0, 1 - std::abs(x)); });
    // Filters with negative lobes: the default gaussian, with a note.
    SceneDescription m = Parse("PixelFilter \"mitchell\" \"float B\" 0.3 \"float C\" 0.3\nWorldBegin\n");
    notes.clear();
    PixelFilter mf = PixelFilter::Create(m.filter, &notes);
    EXPECT_EQ(mf.Options().type, PixelFilterOptions::Type::Gaussian);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_TRUE(Contains(notes[0], "PixelFilter \"mitchell\": not implemented")) << notes[0];
    EXPECT_TRUE(Contains(notes[0], "\"float B\", \"float C\"")) << notes[0];
    SceneDescription sinc = Parse("PixelFilter \"sinc\" \"float tau\" 2\nWorldBegin\n");
    notes.clear();
    PixelFilter::Create(sinc.filter, &notes);
    EXPECT_EQ(notes.size(), 1u);
    // Errors.
    SceneDescription u = Parse("PixelFilter \"gausian\"\nWorldBegin\n");
    EXPECT_EQ(ErrorOf([&] { PixelFilter::Create(u.filter, nullptr); }).rfind("test.pbrt:1:1: error: unknown pixel filter \"gausian\"", 0), 0u);
    SceneDescription bad = Parse("PixelFilter \"gaussian\" \"float sigma\" 0\nWorldBegin\n");
    EXPECT_TRUE(Contains(ErrorOf([&] { PixelFilter::Create(bad.filter, nullptr); }), "test.pbrt:1:24: error:"));
}

// ---------------------------------------------------------------------------------------------
// Compressed PLY

TEST(PbrtV4Ply, GzipSameMeshAsPlainUnderTheSameLimits) {
    PlyMesh plain = ReadPly(kTestDir + "/scenes/quad_le.ply");
    PlyMesh gz = ReadPly(kTestDir + "/scenes/quad_le.ply.gz");
    EXPECT_EQ(gz.p.size(), plain.p.size());
    EXPECT_EQ(gz.indices, plain.indices);
    for (size_t i = 0; i < gz.p.size(); ++i) EXPECT_EQ(gz.p[i].x, plain.p[i].x);
    // The decompressed size is held to maxFileBytes (no allocation beyond it).
    PlyOptions small;
    small.maxFileBytes = 300;  // the compressed file (225 bytes) fits, the PLY does not
    EXPECT_TRUE(Contains(ErrorOf([&] { ReadPly(kTestDir + "/scenes/quad_le.ply.gz", small); }), "exceed the limit"));
    // Truncated, corrupt, not gzip, concatenated members.
    std::ifstream in(kTestDir + "/scenes/quad_le.ply.gz", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_TRUE(Contains(ErrorOf([&] { ParsePlyGzip(bytes.substr(0, bytes.size() / 2), "m.ply.gz"); }),
                         "m.ply.gz: error: truncated gzip data"));
    std::string corrupt = bytes;
    for (size_t i = 12; i < 40 && i < corrupt.size(); ++i) corrupt[i] = char(0xff);
    EXPECT_TRUE(Contains(ErrorOf([&] { ParsePlyGzip(corrupt, "m.ply.gz"); }), "m.ply.gz: error:"));
    EXPECT_TRUE(Contains(ErrorOf([&] { ParsePlyGzip("ply\nformat ascii 1.0\n", "m.ply.gz"); }), "not a gzip file"));
    std::string twice = GunzipLimited(bytes + bytes, 1 << 20, "x");
    EXPECT_EQ(twice.size(), 2 * GunzipLimited(bytes, 1 << 20, "x").size());
    // Through the parser, relative to the scene.
    SceneDescription s = ParseSceneFile(kTestDir + "/scenes/pbrtv4/gz_mesh.pbrt");
    ASSERT_EQ(s.shapes.size(), 1u);
    EXPECT_EQ(s.shapes[0].mesh->indices, plain.indices);
}

// ---------------------------------------------------------------------------------------------
// Textures

namespace {
TextureEvalContext At(float u, float v) {
    TextureEvalContext c;
    c.uv = {u, v};
    c.n = Vec3f(0, 0, 1);
    return c;
}

struct Textures {
    SceneDescription scene;
    TextureSet set;
    std::vector<std::string> diag;
};

Textures MakeTextures(const std::string &defs, const std::string &file = "test.pbrt") {
    Textures t;
    t.scene = ParseSceneString("WorldBegin\n" + defs, file);
    t.set = CreateTextures(t.scene, false, &t.diag);
    return t;
}

void ExpectRgb(RGB a, RGB b, float eps = 1e-5f) {
    EXPECT_NEAR(a.r, b.r, eps);
    EXPECT_NEAR(a.g, b.g, eps);
    EXPECT_NEAR(a.b, b.b, eps);
}
}  // namespace

TEST(PbrtV4Textures, ConstantCheckerboardScaleMix) {
    Textures t = MakeTextures(
        "Texture \"c\" \"spectrum\" \"constant\" \"rgb value\" [0.1 0.2 0.3]\n"
        "Texture \"f\" \"float\" \"constant\" \"float value\" 0.25\n"
        "Texture \"k\" \"spectrum\" \"checkerboard\" \"rgb tex1\" [1 0 0] \"texture tex2\" \"c\"\n"
        "  \"float uscale\" 4 \"float vscale\" 2 \"float udelta\" 0.5 \"string mapping\" \"uv\" \"integer dimension\" 2\n"
        "Texture \"s\" \"spectrum\" \"scale\" \"texture tex\" \"k\" \"texture scale\" \"f\"\n"
        "Texture \"m\" \"spectrum\" \"mix\" \"texture tex1\" \"c\" \"rgb tex2\" [1 1 1] \"float amount\" 0.75\n"
        "Texture \"fk\" \"float\" \"checkerboard\" \"float tex1\" 0 \"float tex2\" 1 \"float uscale\" 2 \"float vscale\" 2\n"
        "Texture \"mm\" \"spectrum\" \"mix\" \"rgb tex1\" [0 0 0] \"rgb tex2\" [1 1 1] \"texture amount\" \"fk\"\n");
    EXPECT_TRUE(t.diag.empty()) << Join(t.diag);
    const TextureSet &s = t.set;
    ExpectRgb(s.spectrumTextures.at("c")->Evaluate(At(0.3f, 0.7f)), RGB(0.1f, 0.2f, 0.3f));
    ExpectRgb(s.floatTextures.at("f")->Evaluate(At(0, 0)), RGB(0.25f));
    // (s, t) = (4u + 0.5, 2v): floor(s) + floor(t) even -> tex1.
    const Texture &k = *s.spectrumTextures.at("k");
    ExpectRgb(k.Evaluate(At(0.1f, 0.1f)), RGB(1, 0, 0));             // s = 0.9, t = 0.2: even -> tex1
    ExpectRgb(k.Evaluate(At(0.2f, 0.1f)), RGB(0.1f, 0.2f, 0.3f));  // s = 1.3: floor 1 -> odd -> tex2
    ExpectRgb(k.Evaluate(At(0.05f, 0.1f)), RGB(1, 0, 0));            // s = 0.7: even -> tex1
    ExpectRgb(k.Evaluate(At(0.2f, 0.6f)), RGB(1, 0, 0));             // 1 + 1 = 2: even
    ExpectRgb(k.Evaluate(At(-0.2f, 0.1f)), RGB(0.1f, 0.2f, 0.3f));   // s = -0.3: floor -1, odd
    ExpectRgb(s.spectrumTextures.at("s")->Evaluate(At(0.05f, 0.1f)), RGB(0.25f, 0, 0));
    ExpectRgb(s.spectrumTextures.at("m")->Evaluate(At(0, 0)), RGB(0.25f * 0.1f + 0.75f, 0.25f * 0.2f + 0.75f, 0.25f * 0.3f + 0.75f));
    ExpectRgb(s.spectrumTextures.at("mm")->Evaluate(At(0.25f, 0.25f)), RGB(0.f));
    ExpectRgb(s.spectrumTextures.at("mm")->Evaluate(At(0.75f, 0.25f)), RGB(1.f));
    // The mean over uv (the summary a homogeneous medium uses): half and half.
    TexturedValue tv;
    tv.texture = s.floatTextures.at("fk");
    ExpectRgb(MeanOverUv(tv), RGB(0.5f), 1e-6f);
}

TEST(PbrtV4Textures, ImageMapPngAndExr) {
    const fs::path dir = fs::temp_directory_path() / ("dms_pbrtv4_tex_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    // 2 x 2: row 0 (top) red, green; row 1 blue, grey.
    Image img(2, 2);
    img.At(0, 0) = RGB(0.8f, 0.1f, 0.1f);
    img.At(1, 0) = RGB(0.1f, 0.8f, 0.1f);
    img.At(0, 1) = RGB(0.1f, 0.1f, 0.8f);
    img.At(1, 1) = RGB(0.5f, 0.5f, 0.5f);
    WriteImage(img, (dir / "m.exr").string());
    WriteImage(img, (dir / "m.png").string());  // 8-bit sRGB encoding of the values
    const std::string file = (dir / "scene.pbrt").string();
    Textures t = MakeTextures(
        "Texture \"e\" \"spectrum\" \"imagemap\" \"string filename\" \"m.exr\" \"string filter\" \"point\"\n"
        "Texture \"p\" \"spectrum\" \"imagemap\" \"string filename\" \"m.png\" \"string filter\" \"point\"\n"
        "Texture \"lin\" \"spectrum\" \"imagemap\" \"string filename\" \"m.png\" \"string filter\" \"point\" \"string encoding\" \"linear\"\n"
        "Texture \"gam\" \"spectrum\" \"imagemap\" \"string filename\" \"m.png\" \"string filter\" \"point\" \"string encoding\" \"gamma 2.2\"\n"
        "Texture \"inv\" \"spectrum\" \"imagemap\" \"string filename\" \"m.exr\" \"string filter\" \"point\" \"bool invert\" true \"float scale\" 0.5\n"
        "Texture \"bil\" \"spectrum\" \"imagemap\" \"string filename\" \"m.exr\"\n"
        "Texture \"clamp\" \"spectrum\" \"imagemap\" \"string filename\" \"m.exr\" \"string wrap\" \"clamp\" \"string filter\" \"point\"\n"
        "Texture \"black\" \"spectrum\" \"imagemap\" \"string filename\" \"m.exr\" \"string wrap\" \"black\" \"string filter\" \"point\"\n"
        "Texture \"uvs\" \"spectrum\" \"imagemap\" \"string filename\" \"m.exr\" \"string filter\" \"point\" \"float uscale\" 2 \"float udelta\" 0.5\n"
        "Texture \"tri\" \"spectrum\" \"imagemap\" \"string filename\" \"m.exr\" \"string filter\" \"trilinear\" \"float maxanisotropy\" 4\n"
        "Texture \"fl\" \"float\" \"imagemap\" \"string filename\" \"m.exr\" \"string filter\" \"point\"\n",
        file);
    const TextureSet &s = t.set;
    // Image row 0 is the top: pbrt-v4 looks up (s, 1 - t), so v near 1 is row 0.
    ExpectRgb(s.spectrumTextures.at("e")->Evaluate(At(0.25f, 0.75f)), img.At(0, 0));
    ExpectRgb(s.spectrumTextures.at("e")->Evaluate(At(0.75f, 0.75f)), img.At(1, 0));
    ExpectRgb(s.spectrumTextures.at("e")->Evaluate(At(0.25f, 0.25f)), img.At(0, 1));
    // PNG: sRGB-decoded by default (8-bit quantisation), raw with "linear", v^2.2 with gamma.
    const RGB top = img.At(0, 0);
    ExpectRgb(s.spectrumTextures.at("p")->Evaluate(At(0.25f, 0.75f)), top, 4e-3f);
    RGB raw = s.spectrumTextures.at("lin")->Evaluate(At(0.25f, 0.75f));
    EXPECT_NEAR(raw.r, LinearToSrgb(top.r), 3e-3f);
    RGB gam = s.spectrumTextures.at("gam")->Evaluate(At(0.25f, 0.75f));
    EXPECT_NEAR(gam.r, std::pow(raw.r, 2.2f), 1e-5f);
    // invert after scale: max(0, 1 - 0.5 v).
    ExpectRgb(s.spectrumTextures.at("inv")->Evaluate(At(0.25f, 0.75f)),
              RGB(1 - 0.5f * top.r, 1 - 0.5f * top.g, 1 - 0.5f * top.b));
    // Bilinear at the image centre: the mean of the four texels (wrap repeat).
    RGB mean = (img.At(0, 0) + img.At(1, 0) + img.At(0, 1) + img.At(1, 1)) * 0.25f;
    ExpectRgb(s.spectrumTextures.at("bil")->Evaluate(At(0.5f, 0.5f)), mean);
    // Repeat wraps, clamp clamps, black is black outside.
    ExpectRgb(s.spectrumTextures.at("e")->Evaluate(At(1.25f, 0.75f)), img.At(0, 0));
    ExpectRgb(s.spectrumTextures.at("clamp")->Evaluate(At(1.75f, 0.75f)), img.At(1, 0));
    ExpectRgb(s.spectrumTextures.at("black")->Evaluate(At(1.25f, 0.75f)), RGB(0.f));
    // uv mapping: s = 2u + 0.5; u = 0.05 -> s = 0.6 -> column 1.
    ExpectRgb(s.spectrumTextures.at("uvs")->Evaluate(At(0.05f, 0.75f)), img.At(1, 0));
    // A float texture of an RGB image: the mean of the channels.
    ExpectRgb(s.floatTextures.at("fl")->Evaluate(At(0.25f, 0.75f)), RGB((top.r + top.g + top.b) / 3));
    // trilinear / ewa and maxanisotropy: evaluated as bilinear, noted.
    const std::string d = Join(t.diag);
    EXPECT_TRUE(Contains(d, "\"filter\" \"trilinear\" is evaluated as \"bilinear\"")) << d;
    EXPECT_TRUE(Contains(d, "not used by this renderer: \"float maxanisotropy\"")) << d;
    EXPECT_EQ(CountNotes(t.diag), int(t.diag.size()));
    fs::remove_all(dir);
}

TEST(PbrtV4Textures, ErrorsHaveLocations) {
    auto err = [](const std::string &defs) {
        return ErrorOf([&] { MakeTextures(defs); });
    };
    EXPECT_EQ(err("Texture \"a\" \"spectrum\" \"checkerbord\"\n").rfind(
                  "test.pbrt:2:1: error: Texture \"a\" (spectrum \"checkerbord\"): unknown texture class \"checkerbord\"", 0),
              0u);
    EXPECT_TRUE(Contains(err("Texture \"a\" \"spectrum\" \"fbm\"\n"), "test.pbrt:2:1: error:"));
    EXPECT_TRUE(Contains(err("Texture \"a\" \"spectrum\" \"checkerboard\" \"rgb tex3\" [1 1 1]\n"),
                         "test.pbrt:2:39: error: unknown parameter \"rgb tex3\""));
    EXPECT_TRUE(Contains(err("Texture \"a\" \"spectrum\" \"scale\" \"texture tex\" \"nope\"\n"),
                         "test.pbrt:2:32: error: parameter \"texture tex\": spectrum texture \"nope\" is not defined"));
    EXPECT_TRUE(Contains(err("Texture \"f\" \"float\" \"constant\"\nTexture \"a\" \"spectrum\" \"scale\" \"texture tex\" \"f\"\n"),
                         "there is a float texture of that name"));
    EXPECT_TRUE(Contains(err("Texture \"a\" \"spectrum\" \"imagemap\" \"string filename\" \"none.png\"\n"),
                         "test.pbrt:2:35: error: Texture \"a\" (spectrum \"imagemap\"): cannot read image"));
    EXPECT_TRUE(Contains(err("Texture \"a\" \"spectrum\" \"imagemap\" \"string filename\" \"x.png\" \"string encoding\" \"srgb\"\n"),
                         "encoding \"srgb\" unknown"));
    EXPECT_TRUE(Contains(err("Texture \"a\" \"spectrum\" \"checkerboard\" \"string mapping\" \"spherical\"\n"),
                         "not supported (only \"uv\")"));
    EXPECT_TRUE(Contains(err("Texture \"a\" \"spectrum\" \"checkerboard\" \"string mapping\" \"uvw\"\n"), "unknown"));
    // Parser-level: the type keyword, a redefinition, outside the world block.
    EXPECT_EQ(ErrorOf([&] { Parse("WorldBegin\nTexture \"a\" \"color\" \"constant\"\n"); }),
              "test.pbrt:2:13: error: Texture \"a\": texture type \"color\" unknown (must be \"float\" or \"spectrum\")");
    EXPECT_TRUE(Contains(ErrorOf([&] {
                             Parse("WorldBegin\nTexture \"a\" \"float\" \"constant\"\nTexture \"a\" \"float\" \"constant\"\n");
                         }),
                         "test.pbrt:3:1: error: Texture \"a\" (float) already defined at test.pbrt:2:1"));
    EXPECT_TRUE(Contains(ErrorOf([&] { Parse("Texture \"a\" \"float\" \"constant\"\nWorldBegin\n"); }),
                         "test.pbrt:1:1: error: Texture is not allowed before WorldBegin"));
}

TEST(PbrtV4Textures, DiffuseReflectanceTextureAtAHit) {
    // A quad z = 0 over [0,2]^2 with uv = p/2 and a 2 x 2 checkerboard; rays down the z axis.
    SceneDescription s = ParseSceneString(
        "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\n"
        "Texture \"k\" \"spectrum\" \"checkerboard\" \"rgb tex1\" [0.9 0.1 0.1] \"rgb tex2\" [0.1 0.1 0.9]\n"
        "  \"float uscale\" 2 \"float vscale\" 2\n"
        "Material \"diffuse\" \"texture reflectance\" \"k\"\n"
        "Shape \"trianglemesh\" \"point3 P\" [0 0 0  2 0 0  2 2 0  0 2 0] \"point2 uv\" [0 0  1 0  1 1  0 1]\n"
        "  \"integer indices\" [0 1 2  0 2 3]\n"
        "Material \"diffuse\" \"texture reflectance\" \"k\"\n"
        "Shape \"trianglemesh\" \"point3 P\" [5 0 0  7 0 0  7 2 0] \"integer indices\" [0 1 2]\n",
        "hit.pbrt");
    auto scene = HostScene::Build(s);
    auto probe = [&](float x, float y) {
        SurfaceHit h;
        EXPECT_TRUE(scene->Geometry().Intersect(Ray{{x, y, 1}, {0, 0, -1}, 0.f, 10.f}, &h));
        return h;
    };
    SurfaceHit h = probe(0.5f, 0.5f);  // uv (0.25, 0.25): s, t = 0.5, 0.5 -> even
    TextureEvalContext c = scene->TextureContext(h);
    EXPECT_NEAR(c.uv[0], 0.25f, 1e-5f);
    EXPECT_NEAR(c.uv[1], 0.25f, 1e-5f);
    ExpectRgb(scene->Reflectance(h), RGB(0.9f, 0.1f, 0.1f));
    ExpectRgb(scene->Reflectance(probe(1.5f, 0.5f)), RGB(0.1f, 0.1f, 0.9f));
    ExpectRgb(scene->Reflectance(probe(1.5f, 1.5f)), RGB(0.9f, 0.1f, 0.1f));
    // No uv: pbrt-v4's default parameterisation (0,0), (1,0), (1,1).
    SurfaceHit t = probe(6.5f, 0.5f);  // b1 = 0.5, b2 = 0.25
    TextureEvalContext ct = scene->TextureContext(t);
    EXPECT_NEAR(ct.uv[0], 0.75f, 1e-5f);
    EXPECT_NEAR(ct.uv[1], 0.25f, 1e-5f);
    // The constant summary of the textured material is its mean (half and half).
    const Material &m = scene->MaterialOf(h);
    ASSERT_TRUE(m.reflectanceTexture);
    ExpectRgb(m.reflectance, RGB(0.5f, 0.1f, 0.5f), 1e-5f);
    // A sphere carries pbrt-v4's uv: v = 1 at the top (+z), u = phi / 2pi.
    SceneDescription sp = Parse("WorldBegin\nShape \"sphere\"\n");
    const TriangleMesh &mesh = *sp.shapes[0].mesh;
    ASSERT_EQ(mesh.uv.size(), mesh.p.size());
    EXPECT_FLOAT_EQ(mesh.uv.front()[1], 1.f);
    EXPECT_FLOAT_EQ(mesh.uv.back()[1], 0.f);
    for (size_t i = 1; i + 1 < mesh.p.size(); i += 37) {
        const Vec3f p = mesh.p[i];
        double phi = std::atan2(double(p.y), double(p.x));
        if (phi < 0) phi += 2 * std::numbers::pi;
        double u = mesh.uv[i][0];
        EXPECT_TRUE(std::abs(u - phi / (2 * std::numbers::pi)) < 1e-5 || (std::abs(u - 1) < 1e-6 && phi < 1e-6));
        EXPECT_NEAR(mesh.uv[i][1], 1 - std::acos(double(p.z)) / std::numbers::pi, 1e-5);
    }
}

// ---------------------------------------------------------------------------------------------
// Subsurface: reflectance + mfp, g, eta; textured reflectance; rough boundary

TEST(PbrtV4Subsurface, BeamDiffusionInversionRoundTripsAndIsMonotone) {
    for (auto [g, eta] : {std::pair{0.0, 1.0}, std::pair{0.0, 1.33}, std::pair{0.7, 1.5}}) {
        {
            SCOPED_TRACE("g " + std::to_string(g) + " eta " + std::to_string(eta));
            const BeamDiffusionAlbedoTable &t = GetBeamDiffusionAlbedoTable(g, eta);
            EXPECT_EQ(&t, &GetBeamDiffusionAlbedoTable(g, eta));  // cached
            for (size_t i = 1; i < t.RhoEff().size(); ++i) EXPECT_GT(t.RhoEff()[i], t.RhoEff()[i - 1]);
            EXPECT_EQ(t.RhoEff()[0], 0.0);  // rho = 0: nothing scatters
            for (double r : {0.05, 0.2, 0.5, 0.8}) {
                if (r >= t.RhoEff().back()) continue;
                double rho = t.InvertEffectiveAlbedo(r);
                // The table interpolation against the direct integral.
                EXPECT_NEAR(BeamDiffusionAlbedoTable::EffectiveAlbedoDirect(rho, g, eta), r, 2e-3 * r + 2e-4);
            }
        }
    }
    // Against a closed form: with eta = 1 and g = 0 the single-scattering term integrated over
    // the plane is the single-scattering reflectance of an isotropic half-space under normal
    // incidence, (alpha / 2) (1 - ln 2) (integrate e^{-t (1 + 1/mu)} over depth and exit cosine).
    for (double alpha : {0.3, 0.9}) {
        double sum = 0;
        for (double r0 = 1e-6; r0 < 60; r0 *= 1.01) {  // log grid, midpoint rule
            double r1 = r0 * 1.01, r = 0.5 * (r0 + r1);
            sum += 2 * std::numbers::pi * r * BeamDiffusionSingle(alpha, 1 - alpha, 0.0, 1.0, r) * (r1 - r0);
        }
        EXPECT_NEAR(sum, alpha / 2 * (1 - std::log(2.0)), 0.01 * alpha) << alpha;
    }
}

TEST(PbrtV4Subsurface, ReflectanceMfpGEtaScaleAsPbrtV4) {
    SceneDescription s = Parse(
        "WorldBegin\n"
        "Material \"subsurface\" \"rgb reflectance\" [0.8 0.5 0.2] \"rgb mfp\" [1 2 4] \"float g\" 0.5\n"
        "  \"float eta\" 1.4 \"float scale\" 2\n"
        "Material \"subsurface\" \"rgb reflectance\" [0.8 0.5 0.2] \"float mfp\" 0.5\n");
    std::vector<std::string> w;
    MaterialSet set = CreateMaterials(s, false, &w);
    EXPECT_TRUE(w.empty()) << Join(w);
    ASSERT_EQ(set.mediumParameters.size(), 2u);
    const SubsurfaceParameters &a = set.mediumParameters[0];
    const BeamDiffusionAlbedoTable &t = GetBeamDiffusionAlbedoTable(0.5, double(1.4f));
    const double refl[3] = {0.8, 0.5, 0.2}, mfp[3] = {1, 2, 4};
    for (int k = 0; k < 3; ++k) {
        // sigma_t = 1 / (scale * mfp); rho from the table; sigma_s' = rho sigma_t (1 - g).
        double st = 1 / (2 * mfp[k]);
        double rho = t.InvertEffectiveAlbedo(refl[k]);
        EXPECT_NEAR(a.sigma_a[k], (1 - rho) * st, 1e-5 * st);
        EXPECT_NEAR(a.sigma_s_prime[k], rho * st * 0.5, 1e-5 * st);
        EXPECT_NEAR(BeamDiffusionAlbedoTable::EffectiveAlbedoDirect(rho, 0.5, 1.4), refl[k], 3e-3);
    }
    EXPECT_FLOAT_EQ(set.media[0].Eta(), 1.4f);
    const SubsurfaceParameters &b = set.mediumParameters[1];
    EXPECT_NEAR(b.sigma_a.r + b.sigma_s_prime.r, 2.0, 1e-5);  // g = 0: sigma_t = 1 / mfp
}

TEST(PbrtV4Subsurface, TexturedReflectanceRoughBoundaryAndNamedG) {
    SceneDescription s = ParseSceneFile(kTestDir + "/scenes/pbrtv4/textured.pbrt");
    std::vector<std::string> w;
    TextureSet tex = CreateTextures(s, false, &w);
    MaterialSet set = CreateMaterials(s, false, &w, tex);
    ASSERT_EQ(set.mediumParameters.size(), 1u);
    const SubsurfaceParameters &p = set.mediumParameters[0];
    EXPECT_TRUE(p.texturedReflectance);
    const Material *sub = nullptr;
    for (const Material &m : set.materials)
        if (m.kind == MaterialKind::Subsurface) sub = &m;
    ASSERT_TRUE(sub);
    ASSERT_TRUE(sub->reflectanceTexture);  // evaluated per camera sample (spatially varying medium)
    EXPECT_TRUE(HasSpatiallyVaryingMedium(p));
    // The object's own medium uses the texture's mean over uv.
    TexturedValue tv;
    tv.texture = sub->reflectanceTexture;
    ExpectRgb(p.reflectance, MeanOverUv(tv), 1e-6f);
    const std::string d = Join(w);
    EXPECT_EQ(CountNotes(w), int(w.size())) << d;
    // No approximation any more: the medium varies over the surface.
    EXPECT_FALSE(Contains(d, "approximation: \"texture reflectance\"")) << d;
    EXPECT_TRUE(Contains(d, "not used by this renderer (the boundary is rendered smooth): \"float uroughness\", "
                            "\"float vroughness\", \"bool remaproughness\"")) << d;
    // pbrt-v4 ignores g with a named medium (it warns): a note, not an error.
    SceneDescription n = Parse("WorldBegin\nMaterial \"subsurface\" \"string name\" \"Skin1\" \"float g\" 0.3\n");
    w.clear();
    CreateMaterials(n, false, &w);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_TRUE(Contains(w[0], "test.pbrt:2:45: note: Material \"subsurface\": \"g\" is not used with \"name\""));
    // A zero roughness is just smooth: no note. A misspelt one is unknown.
    SceneDescription z = Parse("WorldBegin\nMaterial \"subsurface\" \"float roughness\" 0\n");
    w.clear();
    CreateMaterials(z, false, &w);
    EXPECT_TRUE(w.empty()) << Join(w);
    SceneDescription typo = Parse("WorldBegin\nMaterial \"subsurface\" \"float urougness\" 0.1\n");
    EXPECT_EQ(ErrorOf([&] { CreateMaterials(typo, false, nullptr); }),
              "test.pbrt:2:23: error: unknown parameter \"float urougness\" for Material \"subsurface\"");
}

// ---------------------------------------------------------------------------------------------
// The whole scenes build (rendering is tested by test_dms_render).

TEST(PbrtV4Scenes, SkinSphereAndTexturedBuildWithOnlyNotes) {
    for (const char *f : {"skin1_sphere.pbrt", "textured.pbrt"}) {
        SCOPED_TRACE(f);
        SceneDescription s = ParseSceneFile(kTestDir + "/scenes/pbrtv4/" + f);
        std::vector<std::string> w;
        auto integ = SubsurfaceIntegrator::Create(s.integrator, "", false, &w);
        auto scene = HostScene::Build(s);
        w.insert(w.end(), scene->Warnings().begin(), scene->Warnings().end());
        EXPECT_EQ(CountNotes(w), int(w.size())) << Join(w);
        EXPECT_GE(w.size(), 1u);
    }
}

// dms_render as a user runs it: exit codes, one-line errors, outputs (EXR, PNG, stats JSON),
// atomic writes, determinism across thread counts for every method.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <dms_pbrt/image.h>

#include "shared_data.h"

namespace fs = std::filesystem;

namespace {

const std::string kTests = DMS_TEST_DATA_DIR;
const std::string kSmall = kTests + "/scenes/render/small.pbrt";

struct RunResult {
    int status = -1;
    std::string out, err;
};

std::string ReadFile(const fs::path &p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

fs::path TempDir() {
    fs::path d = fs::temp_directory_path() /
                 ("dms_render_test_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

RunResult Render(const std::string &args) {
    fs::path dir = fs::temp_directory_path() / ("dms_render_io_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::string cmd = std::string(DMS_RENDER_EXE) + " " + args + " >" + (dir / "out").string() +
                      " 2>" + (dir / "err").string() + " </dev/null";
    int rc = std::system(cmd.c_str());
    RunResult r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = ReadFile(dir / "out");
    r.err = ReadFile(dir / "err");
    return r;
}

int Lines(const std::string &s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

std::string ExpectLine(const fs::path &scene) {
    std::ifstream in(scene);
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("# expect: ", 0) == 0) return line.substr(10);
    return "";
}

}  // namespace

TEST(DmsRender, VersionNamesEveryDependency) {
    RunResult r = Render("--version");
    ASSERT_EQ(r.status, 0);
    for (const char *lib : {"dms_render", "Embree 3.", "OpenEXR 3.", "CGAL 5.", "Ceres 2."})
        EXPECT_NE(r.out.find(lib), std::string::npos) << lib << " missing in:\n" << r.out;
}

TEST(DmsRender, RendersSmallSceneWithStats) {
    fs::path dir = TempDir();
    RunResult r = Render(kSmall + " --quiet --png --outfile " + (dir / "img.exr").string() +
                         " --stats-json " + (dir / "stats.json").string());
    ASSERT_EQ(r.status, 0) << r.err;
    ASSERT_TRUE(fs::exists(dir / "img.exr"));
    ASSERT_TRUE(fs::exists(dir / "img.png"));
    dms::pbrt::Image img = dms::pbrt::ReadImage((dir / "img.exr").string());
    EXPECT_EQ(img.width, 48);
    EXPECT_EQ(img.height, 36);
    double sum = 0;
    for (const dms::RGB &c : img.pixels) {
        ASSERT_TRUE(std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b));
        sum += c.g;
    }
    EXPECT_GT(sum, 0);

    nlohmann::json j = nlohmann::json::parse(ReadFile(dir / "stats.json"));
    EXPECT_EQ(j["method"], "dms");
    EXPECT_EQ(j["resolution"][0], 48);
    EXPECT_EQ(j["resolution"][1], 36);
    for (const char *k : {"total", "parse", "bvh", "vpl", "surface_samples", "ls_sampling",
                          "sc_sampling", "irradiance", "rendering"}) {
        ASSERT_TRUE(j["seconds"].contains(k)) << k;
        EXPECT_GE(j["seconds"][k].get<double>(), 0.0) << k;
    }
    for (const char *k : {"vpls", "surface_samples", "irradiance_full", "camera_samples",
                          "shadow_rays", "gather_nodes", "nonfinite"})
        ASSERT_TRUE(j["counts"].contains(k)) << k;
    EXPECT_GE(j["counts"]["vpls"].get<int64_t>(), 128 + 32);  // env + area, plus indirect
    EXPECT_GT(j["counts"]["surface_samples"].get<int64_t>(), 3000);
    EXPECT_GT(j["counts"]["camera_samples"].get<int64_t>(), 0);
    EXPECT_LE(j["counts"]["irradiance_full"].get<int64_t>(), j["counts"]["surface_samples"].get<int64_t>());
    EXPECT_GT(j["counts"]["gather_nodes"].get<int64_t>(), 0);
    EXPECT_EQ(j["counts"]["nonfinite"].get<int64_t>(), 0);
}

// pbrt-v4's command line: only the file asked for, .pfm output, --pixelbounds, --stats,
// --mse-reference-image and --flag=value.
TEST(DmsRender, PbrtV4CommandLine) {
    fs::path dir = TempDir();
    const std::string base = kSmall + " --quiet --spp 1 --nthreads 2 ";
    // --outfile x.png writes the PNG and nothing else.
    RunResult r = Render(base + "--outfile=" + (dir / "only.png").string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "only.png"));
    EXPECT_FALSE(fs::exists(dir / "only.exr"));

    // .pfm, and the same pixels as the .exr of the same render.
    r = Render(base + "--outfile " + (dir / "a.pfm").string());
    ASSERT_EQ(r.status, 0) << r.err;
    r = Render(base + "--outfile " + (dir / "a.exr").string());
    ASSERT_EQ(r.status, 0) << r.err;
    const dms::pbrt::Image pfm = dms::pbrt::ReadImage((dir / "a.pfm").string());
    const dms::pbrt::Image exr = dms::pbrt::ReadImage((dir / "a.exr").string());
    ASSERT_EQ(pfm.width, 48);
    ASSERT_EQ(pfm.height, 36);
    ASSERT_EQ(pfm.pixels.size(), exr.pixels.size());
    double sum = 0;
    for (size_t i = 0; i < pfm.pixels.size(); ++i) {
        EXPECT_EQ(pfm.pixels[i].g, exr.pixels[i].g) << i;
        sum += pfm.pixels[i].g;
    }
    ASSERT_GT(sum, 0);

    // --mse-reference-image: 0 against the same render; against a copy with every value doubled,
    // the mean of the squared values; --stats prints the JSON with it.
    r = Render(base + "--stats --outfile " + (dir / "b.exr").string() + " --mse-reference-image " +
               (dir / "a.exr").string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("MSE 0 against"), std::string::npos) << r.out;
    nlohmann::json j = nlohmann::json::parse(r.out.substr(0, r.out.rfind("MSE")));
    EXPECT_EQ(j["mse"].get<double>(), 0.0);
    dms::pbrt::Image doubled = exr;
    double expected = 0;
    for (dms::RGB &c : doubled.pixels) {
        expected += double(c.r) * c.r + double(c.g) * c.g + double(c.b) * c.b;
        c = c * 2.f;
    }
    expected /= 3.0 * double(exr.pixels.size());
    dms::pbrt::WriteImage(doubled, (dir / "doubled.exr").string());
    r = Render(base + "--outfile " + (dir / "c.exr").string() +
               " --stats-json " + (dir / "c.json").string() +
               " --mse-reference-image=" + (dir / "doubled.exr").string());
    ASSERT_EQ(r.status, 0) << r.err;
    j = nlohmann::json::parse(ReadFile(dir / "c.json"));
    EXPECT_NEAR(j["mse"].get<double>(), expected, 1e-6 * expected);

    // A reference of another size fails before anything is written.
    r = Render(base + "--outfile " + (dir / "d.exr").string() + " --pixelbounds 0 10 0 5" +
               " --mse-reference-image " + (dir / "a.exr").string());
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("error: --mse-reference-image"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "d.exr"));

    // --pixelbounds renders exactly those pixels; outside the raster is an error.
    r = Render(base + "--outfile " + (dir / "e.exr").string() + " --pixelbounds 4 20 2 11");
    ASSERT_EQ(r.status, 0) << r.err;
    const dms::pbrt::Image crop = dms::pbrt::ReadImage((dir / "e.exr").string());
    EXPECT_EQ(crop.width, 16);
    EXPECT_EQ(crop.height, 9);
    for (const char *bad : {"--pixelbounds 0 49 0 36", "--pixelbounds 5 5 0 36",
                            "--pixelbounds 0 10 0", "--pixelbounds -1 10 0 10"}) {
        r = Render(base + "--outfile " + (dir / "f.exr").string() + " " + bad);
        EXPECT_EQ(r.status, 1) << bad;
        EXPECT_NE(r.err.find("error: "), std::string::npos) << bad << "\n" << r.err;
    }
    EXPECT_FALSE(fs::exists(dir / "f.exr"));

    // The Film's own "pixelbounds" (pbrt-v4), winning over its "cropwindow" with a note.
    std::string text = ReadFile(kSmall);
    const std::string film = "\"string filename\" [ \"small.exr\" ]";
    ASSERT_NE(text.find(film), std::string::npos);
    text.replace(text.find(film), film.size(),
                 "\"integer pixelbounds\" [ 0 8 0 4 ] \"float cropwindow\" [ 0 0.5 0 0.5 ] " + film);
    const fs::path scene = dir / "pixelbounds.pbrt";  // the scene names no other file
    { std::ofstream(scene) << text; }
    r = Render(scene.string() + " --spp 1 --quiet --outfile " + (dir / "g.exr").string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("\"pixelbounds\" is used"), std::string::npos) << r.err;
    const dms::pbrt::Image g = dms::pbrt::ReadImage((dir / "g.exr").string());
    EXPECT_EQ(g.width, 8);
    EXPECT_EQ(g.height, 4);
}

// The same scene and seed give a bit-identical image with 1 and 2 threads, for every method.
TEST(DmsRender, DeterministicAcrossThreadCountsForEveryMethod) {
    fs::path dir = TempDir();
    for (const char *method : {"dms", "jb", "arbree", "reference"}) {
        std::vector<std::string> files;
        for (int threads : {1, 2, 2}) {
            std::string f = (dir / (std::string(method) + std::to_string(files.size()) + ".exr")).string();
            RunResult r = Render(kSmall + " --quiet --method " + method + " --seed 7 --nthreads " +
                           std::to_string(threads) + " --outfile " + f);
            ASSERT_EQ(r.status, 0) << method << ": " << r.err;
            files.push_back(f);
        }
        dms::pbrt::Image a = dms::pbrt::ReadImage(files[0]);
        for (size_t k = 1; k < files.size(); ++k) {
            dms::pbrt::Image b = dms::pbrt::ReadImage(files[k]);
            ASSERT_EQ(a.pixels.size(), b.pixels.size());
            for (size_t i = 0; i < a.pixels.size(); ++i)
                ASSERT_TRUE(a.pixels[i] == b.pixels[i]) << method << " pixel " << i << " run " << k;
        }
    }
}

// DMS with epsilon = delta = 0 and every light exactly is the reference (paper's limit case).
TEST(DmsRender, DualMatrixWithZeroThresholdsEqualsReference) {
    fs::path dir = TempDir();
    std::string common = kSmall + " --quiet --seed 3 --set diffuseshading=exact ";
    RunResult a = Render(common + "--method reference --outfile " + (dir / "ref.exr").string());
    RunResult b = Render(common + "--method dms --set epsilon=0 --set delta=0 --set exactlights=true "
                   "--outfile " + (dir / "dms.exr").string());
    ASSERT_EQ(a.status, 0) << a.err;
    ASSERT_EQ(b.status, 0) << b.err;
    dms::pbrt::Image ref = dms::pbrt::ReadImage((dir / "ref.exr").string());
    dms::pbrt::Image img = dms::pbrt::ReadImage((dir / "dms.exr").string());
    double maxRel = 0;
    for (size_t i = 0; i < ref.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            double r = ref.pixels[i][c], d = std::abs(img.pixels[i][c] - r);
            maxRel = std::max(maxRel, d / std::max(r, 1e-3));
        }
    EXPECT_LT(maxRel, 1e-4);
}

// Every bad scene: exit 1, one line "...: error: ...", and an existing output file untouched.
TEST(DmsRender, BadInputGivesOneLineErrorAndKeepsOutput) {
    fs::path dir = TempDir();
    fs::path out = dir / "keep.exr";
    int cases = 0;
    for (const char *sub : {"bad_input", "bad_input/render"}) {
        for (const auto &e : fs::directory_iterator(fs::path(kTests) / sub)) {
            if (e.path().extension() != ".pbrt") continue;
            if (e.path().filename().string().rfind("include_cycle_b", 0) == 0) continue;
            {
                std::ofstream f(out, std::ios::binary);
                f << "previous render";
            }
            RunResult r = Render(e.path().string() + " --quiet --outfile " + out.string());
            ++cases;
            EXPECT_EQ(r.status, 1) << e.path() << "\n" << r.err;
            EXPECT_EQ(Lines(r.err), 1) << e.path() << "\n" << r.err;
            EXPECT_NE(r.err.find("error: "), std::string::npos) << e.path() << "\n" << r.err;
            std::string expect = ExpectLine(e.path());
            if (!expect.empty()) {
                EXPECT_NE(r.err.find(expect), std::string::npos)
                    << e.path() << ": expected \"" << expect << "\" in\n" << r.err;
            }
            EXPECT_EQ(ReadFile(out), "previous render") << e.path();
        }
    }
    EXPECT_GT(cases, 50);
    for (const auto &e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename(), "keep.exr") << "left behind: " << e.path();
}

TEST(DmsRender, CommandLineMisuseIsAnError) {
    fs::path dir = TempDir();
    std::string out = " --outfile " + (dir / "x.exr").string();
    for (const std::string &args :
         {std::string("--no-such-flag"), std::string("--spp"), std::string("--spp abc"),
          std::string("--spp 0"), std::string("--nthreads -2"), std::string("--set"),
          std::string("--set novalue"), std::string("--set foo=1"), std::string("--set delta=abc"),
          std::string("--set surfaceclusters=-5"), std::string("--method path"),
          std::string("--cropwindow 0 1 0"), std::string("--cropwindow 0.5 0.2 0 1"),
          std::string("no_such_scene.pbrt"), kSmall + " more.pbrt",
          kSmall + " --outfile /nonexistent-dir/x.exr", kSmall + " --outfile x.tiff"}) {
        RunResult r = Render(args + (args.find("--outfile") == std::string::npos ? out : ""));
        EXPECT_EQ(r.status, 1) << args << "\n" << r.err;
        EXPECT_NE(r.err.find("error: "), std::string::npos) << args << "\n" << r.err;
    }
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
}

// A fitted profile file (in mm) used with a scene "scale" gives the image of the better dipole
// it was fitted to: the file's lengths are converted to scene units like the coefficients.
TEST(DmsRender, FittedProfileFileMatchesBetterDipole) {
    fs::path dir = TempDir();
    std::string text = ReadFile(kSmall);
    const std::string from = "\"string name\" [ \"Skin1\" ] \"float scale\" [ 20 ]";
    ASSERT_NE(text.find(from), std::string::npos);
    std::string fitted = text;
    fitted.replace(fitted.find(from), from.size(),
                   from + " \"float eta\" [ 1.3 ] \"string profile\" [ \"" DMS_SOURCE_DIR
                          "/data/profiles/skin1.json\" ]");
    std::ofstream(dir / "fitted.pbrt") << fitted;
    std::string dipole = text;
    dipole.replace(dipole.find(from), from.size(), from + " \"float eta\" [ 1.3 ]");
    std::ofstream(dir / "dipole.pbrt") << dipole;
    // The kernels are compared: single scattering off (a fitted profile carries no
    // single-scattering coefficients, the dipole medium does), and the planar kernel (a fitted
    // profile has no sources to orient).
    for (const char *name : {"fitted", "dipole"}) {
        RunResult r = Render((dir / (std::string(name) + ".pbrt")).string() +
                             " --quiet --method reference --set singlescattering=false --set kernel=planar --outfile " +
                             (dir / (std::string(name) + ".exr")).string());
        ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    }
    dms::pbrt::Image a = dms::pbrt::ReadImage((dir / "dipole.exr").string());
    dms::pbrt::Image b = dms::pbrt::ReadImage((dir / "fitted.exr").string());
    double se = 0, sum = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            double d = b.pixels[i][c] - a.pixels[i][c];
            se += d * d;
            sum += a.pixels[i][c];
        }
    double n = 3.0 * a.pixels.size();
    EXPECT_LT(std::sqrt(se / n) / (sum / n), 0.01);
}

// ---- pbrt-v4 scenes render unchanged (issue 15) ----
namespace {

// Renders `scene` unchanged at low cost (a crop of the image, 1 spp, few VPLs and samples);
// exit 0 and the only diagnostics are notes. Returns stderr.
std::string RenderPbrtV4Scene(const std::string &scene, const std::string &crop) {
    fs::path dir = TempDir();
    RunResult r = Render("\"" + scene + "\" --quiet --spp 1 --cropwindow " + crop +
                         " --set envvpls=64 --set areavpls=16 --set indirectvpls=32"
                         " --set surfacesamples=3000 --set surfaceclusters=64 --set cameraclusters=64"
                         " --set lightclusters=32 --outfile " + (dir / "out.exr").string());
    EXPECT_EQ(r.status, 0) << r.err;
    std::istringstream lines(r.err);
    std::string line;
    while (std::getline(lines, line))
        EXPECT_NE(line.find(": note: "), std::string::npos) << "not a note: " << line;
    EXPECT_TRUE(fs::exists(dir / "out.exr"));
    if (fs::exists(dir / "out.exr")) {
        dms::pbrt::Image img = dms::pbrt::ReadImage((dir / "out.exr").string());
        double sum = 0;
        for (const auto &p : img.pixels) sum += p.r + p.g + p.b;
        EXPECT_GT(sum, 0);  // not black
    }
    fs::remove_all(dir);
    return r.err;
}

bool Has(const std::string &s, const std::string &sub) { return s.find(sub) != std::string::npos; }

}  // namespace

TEST(DmsRenderPbrtV4, SkinSphereAndTexturedScenes) {
    std::string err = RenderPbrtV4Scene(kTests + "/scenes/pbrtv4/skin1_sphere.pbrt", "0.3 0.7 0.3 0.7");
    EXPECT_TRUE(Has(err, "note: Integrator \"volpath\" is pbrt-v4's; rendering with the method \"dms\"; not used: \"integer maxdepth\"")) << err;
    EXPECT_TRUE(Has(err, "note: Film \"rgb\": not used by this renderer: \"bool savefp16\"")) << err;
    EXPECT_EQ(Lines(err), 2) << err;
    err = RenderPbrtV4Scene(kTests + "/scenes/pbrtv4/textured.pbrt", "0.2 0.8 0.2 0.8");
    EXPECT_FALSE(Has(err, "approximation: \"texture reflectance\"")) << err;  // spatially varying
    EXPECT_TRUE(Has(err, "the boundary is rendered smooth")) << err;
}

TEST(DmsRenderPbrtV4, IsoScalesTheImage) {
    // The same scene at iso 100 and 400: the image is 4x brighter (pbrt-v4's imaging ratio).
    fs::path dir = TempDir();
    std::string base = ReadFile(kSmall);
    auto scene = [&](const std::string &iso) {
        std::string s = base;
        size_t at = s.find("Film \"rgb\"");
        s.insert(at + 10, " \"float iso\" " + iso);
        fs::path p = dir / ("iso" + iso + ".pbrt");
        std::ofstream(p) << s;
        return p;
    };
    for (const char *iso : {"100", "400"}) {
        std::string args = "\"";
        args += scene(iso).string();
        args += "\" --quiet --spp 1 --outfile ";
        RunResult r = Render(args +
                             (dir / (std::string("iso") + iso + ".exr")).string());
        ASSERT_EQ(r.status, 0) << r.err;
    }
    dms::pbrt::Image a = dms::pbrt::ReadImage((dir / "iso100.exr").string());
    dms::pbrt::Image b = dms::pbrt::ReadImage((dir / "iso400.exr").string());
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(b.pixels[i][c], 4 * a.pixels[i][c], 1e-5f + 1e-6f * b.pixels[i][c]);
    fs::remove_all(dir);
}

TEST(DmsRenderPbrtV4, SharedPbrtV4Scenes) {
    if (dms_test::SharedData("scenes").empty()) GTEST_SKIP() << dms_test::SharedDataMissing("scenes");
    const fs::path dir = dms_test::SharedDataDir() / "scenes";
    int rendered = 0;
    for (const char *f : {"cornell_box_sss_blocks.pbrt", "cornell_box_sss_dragon.pbrt",
                          "pbrt-v4-scenes/sssdragon/dragon_10.pbrt",
                          "pbrt-v4-scenes/sssdragon/dragon_250.pbrt", "pbrt-v4-scenes/head/head.pbrt"}) {
        const fs::path p = dir / f;
        if (!fs::exists(p)) continue;
        // head.pbrt is kept without its assets: render it only when they are there.
        if (p.filename() == "head.pbrt" && !fs::exists(p.parent_path() / "geometry" / "head.ply")) continue;
        SCOPED_TRACE(f);
        std::string err = RenderPbrtV4Scene(p.string(), "0.45 0.55 0.45 0.55");
        if (p.filename().string().rfind("cornell", 0) == 0) {
            EXPECT_TRUE(Has(err, "Integrator \"volpath\" is pbrt-v4's")) << err;
        }
        ++rendered;
    }
    if (rendered == 0) GTEST_SKIP() << "no shared pbrt-v4 scenes under " << dir;
}

TEST(DmsRenderPbrtV4, MisspeltNamesFailWithLocation) {
    fs::path dir = TempDir();
    const std::string base = ReadFile(kTests + "/scenes/pbrtv4/skin1_sphere.pbrt");
    struct Case {
        std::string from, to, expect;
    };
    const Case cases[] = {
        {"\"integer maxdepth\"", "\"integer maxdeph\"", ":12:22: error: unknown parameter \"integer maxdeph\""},
        {"Integrator \"volpath\"", "Integrator \"volpth\"", ":12:1: error: unknown integrator \"volpth\""},
        {"\"bool savefp16\"", "\"bool savefp61\"", ":9:46: error: unknown parameter \"bool savefp61\""},
        {"PixelFilter \"gaussian\"", "PixelFilter \"gaussain\"", ":11:1: error: unknown pixel filter \"gaussain\""},
        {"Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]",
         "Texture \"t\" \"spectrum\" \"checkerbaord\"\n  Material \"diffuse\" \"texture reflectance\" \"t\"",
         ":21:3: error: Texture \"t\" (spectrum \"checkerbaord\"): unknown texture class \"checkerbaord\""},
    };
    for (const Case &c : cases) {
        SCOPED_TRACE(c.to);
        std::string s = base;
        size_t at = s.find(c.from);
        ASSERT_NE(at, std::string::npos);
        s.replace(at, c.from.size(), c.to);
        fs::path p = dir / "typo.pbrt";
        std::ofstream(p) << s;
        std::string args = "\"";
        args += p.string();
        args += "\" --quiet --spp 1 --outfile ";
        args += (dir / "t.exr").string();
        RunResult r = Render(args);
        EXPECT_EQ(r.status, 1);
        // One error line (notes about what was read before it may precede it).
        int errors = 0;
        std::istringstream lines(r.err);
        std::string line, last;
        while (std::getline(lines, line)) {
            errors += Has(line, ": error: ");
            if (!Has(line, ": note: ")) last = line;
        }
        EXPECT_EQ(errors, 1) << r.err;
        EXPECT_EQ(last.rfind(p.string() + c.expect, 0), 0u) << r.err;
    }
    fs::remove_all(dir);
}

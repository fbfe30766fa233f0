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
    RunResult r = Render(kSmall + " --quiet --outfile " + (dir / "img.png").string() + " --stats-json " +
                   (dir / "stats.json").string());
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
    // single-scattering coefficients, the dipole medium does).
    for (const char *name : {"fitted", "dipole"}) {
        RunResult r = Render((dir / (std::string(name) + ".pbrt")).string() +
                             " --quiet --method reference --set singlescattering=false --outfile " +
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

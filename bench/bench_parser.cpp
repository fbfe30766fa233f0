// Scene-format parser speed: PLY meshes (binary/ASCII) from the shared data and a large
// generated trianglemesh scene. Prints a table and writes CSV.
//   bench_parser [MESH_DIR] [--csv=bench_parser.csv]   (MESH_DIR default: DMS_SHARED_DATA_DIR/meshes;
//   support/bench_cli.h)
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <algorithm>
#include <string>
#include <vector>

#include <dms_pbrt/parser.h>
#include <dms_pbrt/ply.h>

#include "bench_cli.h"

namespace fs = std::filesystem;
using namespace dms::pbrt;

namespace {
template <typename F>
double BestSeconds(int reps, F f) {
    double best = 1e30;
    for (int i = 0; i < reps; ++i) {
        auto t0 = std::chrono::steady_clock::now();
        f();
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        best = std::min(best, s);
    }
    return best;
}
}  // namespace

int main(int argc, char **argv) {
    std::string dir, csvPath = "bench_parser.csv";
    CLI::App app{"Scene-format parser speed: PLY meshes and a generated trianglemesh scene.",
                 "bench_parser"};
    app.add_option("meshdir", dir, "directory of .ply meshes (default: DMS_SHARED_DATA_DIR/meshes)");
    dms_bench::AddCsvOption(app, &csvPath);
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
    if (dir.empty()) {
        if (std::string(DMS_SHARED_DATA_DIR).empty())
            std::printf("bench_parser: DMS_SHARED_DATA_DIR not set: the shared meshes are skipped\n");
        else
            dir = std::string(DMS_SHARED_DATA_DIR) + "/meshes";
    }
    std::ofstream csv(csvPath);
    csv << "input,bytes,triangles,seconds,mtriangles_per_s,mb_per_s\n";
    std::printf("%-40s %10s %10s %10s %10s\n", "input", "MB", "triangles", "ms", "Mtri/s");
    std::vector<fs::path> files;
    if (fs::exists(dir))
        for (const auto &e : fs::directory_iterator(dir))
            if (e.path().extension() == ".ply") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path &f : files) {
        size_t tris = 0;
        double s = BestSeconds(5, [&] { tris = ReadPly(f.string()).indices.size() / 3; });
        double mb = double(fs::file_size(f)) / 1e6;
        std::printf("%-40s %10.2f %10zu %10.2f %10.2f\n", f.filename().c_str(), mb, tris, s * 1e3,
                    tris / s / 1e6);
        csv << f.filename().string() << "," << fs::file_size(f) << "," << tris << "," << s << ","
            << tris / s / 1e6 << "," << mb / s << "\n";
    }
    // A text trianglemesh of 200k triangles (a grid), through the whole scene parser.
    const int n = 317;  // (n-1)^2 * 2 ~ 200k triangles
    std::ostringstream os;
    os << "WorldBegin\nShape \"trianglemesh\" \"point3 P\" [";
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) os << ' ' << i * 0.01 << ' ' << j * 0.01 << " 0";
    os << " ] \"integer indices\" [";
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
            os << ' ' << a << ' ' << b << ' ' << d << ' ' << a << ' ' << d << ' ' << c;
        }
    os << " ]\n";
    const std::string text = os.str();
    size_t tris = 0;
    double s = BestSeconds(3, [&] {
        tris = ParseSceneString(text, "grid.pbrt").shapes[0].mesh->TriangleCount();
    });
    double mb = double(text.size()) / 1e6;
    std::printf("%-40s %10.2f %10zu %10.2f %10.2f\n", "trianglemesh text (generated)", mb, tris,
                s * 1e3, tris / s / 1e6);
    csv << "trianglemesh_text," << text.size() << "," << tris << "," << s << "," << tris / s / 1e6
        << "," << mb / s << "\n";
    return 0;
}

// bench_surface_samples: time to generate ~100k and ~1M Poisson-disk surface samples on an
// icosphere (327,680 triangles), with 1 and all threads. Prints wall and process CPU seconds
// (the CPU time tells the cost when the machine is shared) and writes CSV.
//   usage: bench_surface_samples [out.csv] [--quick]
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include <tbb/task_arena.h>

#include <dms/surface_samples.h>

#include "samples_test_meshes.h"

int main(int argc, char **argv) {
    std::string csvPath = "bench_surface_samples.csv";
    bool quick = false;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--quick") == 0) quick = true;
        else csvPath = argv[i];
    }
    const int subdiv = 7;  // 327,680 triangles
    dms::test::OwnedMesh mesh = dms::test::MakeIcosphere(subdiv);
    const double area = dms::MeshArea(mesh.View());
    std::ofstream csv(csvPath);
    csv << "target,threads,triangles,radius,samples,seconds,cpu_seconds,samples_per_second,area_per_sample_over_r2\n";
    std::printf("%10s %8s %10s %10s %10s %10s %14s\n", "target", "threads", "radius", "samples", "seconds",
                "cpu_s", "samples/s");
    const int hw = tbb::this_task_arena::max_concurrency();
    for (double target : {1e5, 1e6}) {
        if (quick && target > 1e5) break;
        float r = float(std::sqrt(area / (dms::kAreaPerSampleFactor * target)));
        for (int threads : {1, hw}) {
            tbb::task_arena arena(threads);
            dms::SurfaceSamplerOptions o;
            o.seed = 1;
            size_t n = 0;
            double best = 1e30, cpu = 0;
            for (int rep = 0; rep < 2; ++rep) {
                std::clock_t c0 = std::clock();
                auto t0 = std::chrono::steady_clock::now();
                arena.execute([&] { n = dms::SampleMeshPoissonDisk(mesh.View(), r, 0, o).size(); });
                double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                if (wall < best) { best = wall; cpu = double(std::clock() - c0) / CLOCKS_PER_SEC; }
            }
            std::printf("%10.0f %8d %10.5f %10zu %10.3f %10.3f %14.0f\n", target, threads, r, n, best, cpu, n / best);
            csv << target << ',' << threads << ',' << mesh.NumTriangles() << ',' << r << ',' << n << ','
                << best << ',' << cpu << ',' << n / best << ',' << area / n / (double(r) * r) << '\n';
            if (hw == 1) break;
        }
    }
    std::printf("CSV: %s\n", csvPath.c_str());
    return 0;
}

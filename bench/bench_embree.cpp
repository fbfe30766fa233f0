// Embree host throughput: occlusion (rtcOccluded1/4/8/16) and closest-hit queries on the
// Cornell box + dragon scene (shared data), 1 and all threads. Prints rays/s, writes CSV.
// Shadow rays twice: 4 random VPLs per hit in pixel order (incoherent packets) and the same
// count ordered light by light over blocks of 32 neighbouring hits (as interleaved MRCS).
//   bench_embree [scene.pbrt] [out.csv] [--csv=out.csv]   (support/bench_cli.h; scripts/bench.py
//   passes scene and CSV positionally)
#include <chrono>
#include <ctime>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <dms_pbrt/embree_scene.h>
#include <dms_pbrt/host_scene.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/vpls.h>

#include "bench_cli.h"

using namespace dms;
using namespace dms::pbrt;
using Clock = std::chrono::steady_clock;

int main(int argc, char **argv) {
    std::string path, csv = "bench_embree.csv";
    CLI::App app{"Embree host throughput: occlusion and closest-hit queries, 1 and all threads.",
                 "bench_embree"};
    app.add_option("scene", path,
                   "pbrt-v4 scene (default: DMS_SHARED_DATA_DIR's cornell_box_sss_dragon.pbrt)");
    app.add_option("csvfile", csv, "CSV file to write (as --csv)");
    dms_bench::AddCsvOption(app, &csv);
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
    if (path.empty() && std::string(DMS_SHARED_DATA_DIR).empty()) {
        std::printf("bench_embree: no scene given and DMS_SHARED_DATA_DIR not set: skipped\n");
        return 0;
    }
    if (path.empty()) path = std::string(DMS_SHARED_DATA_DIR) + "/scenes/cornell_box_sss_dragon.pbrt";
    SceneDescription desc;
    try {
        desc = ParseSceneFile(path);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "bench_embree: %s\n", e.what());
        return 1;
    }
    HostSceneOptions ho;
    ho.permissive = true;
    auto t0 = Clock::now();
    auto scene = HostScene::Build(desc, ho);
    double build = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("scene: %s, %lld triangles, build %.3f s\n", path.c_str(),
                (long long)scene->Geometry().TriangleCount(), build);

    // Shadow rays: from eye-ray hits (a 512x512 grid) to area-light VPLs.
    VplOptions vo;
    vo.envVpls = 0;
    vo.indirectVpls = 0;
    vo.areaVpls = 256;
    VplSet vpls = GenerateVpls(*scene, vo);
    const Film &film = scene->GetFilm();
    std::vector<Ray> eye, shadow;
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x)
            eye.push_back(scene->Camera().GenerateRay((x + 0.5f) * film.FullWidth() / 512.f, (y + 0.5f) * film.FullHeight() / 512.f));
    std::mt19937 rng(1);
    std::vector<Vec3f> hitPoints;
    for (const Ray &r : eye) {
        SurfaceHit h;
        if (!scene->Geometry().Intersect(r, &h) || vpls.vpls.empty()) continue;
        hitPoints.push_back(h.p);
        for (int k = 0; k < 4; ++k) {
            const Vpl &l = vpls.vpls[rng() % vpls.vpls.size()];
            Vec3f d = l.p - h.p;
            float len = Length(d);
            shadow.push_back(Ray{h.p, d / len, scene->RayEpsilon(), len * 0.999f});
        }
    }
    // The same number of rays ordered as interleaved MRCS issues them: per block of 32
    // neighbouring hits, 4 VPLs, light by light (one light, nearby origins: coherent packets).
    std::vector<Ray> coherent;
    for (size_t b = 0; b < hitPoints.size() && !vpls.vpls.empty(); b += 32)
        for (int k = 0; k < 4; ++k) {
            const Vpl &l = vpls.vpls[rng() % vpls.vpls.size()];
            for (size_t i = b; i < std::min(hitPoints.size(), b + 32); ++i) {
                Vec3f d = l.p - hitPoints[i];
                float len = Length(d);
                coherent.push_back(Ray{hitPoints[i], d / len, scene->RayEpsilon(), len * 0.999f});
            }
        }
    FILE *f = std::fopen(csv.c_str(), "w");
    if (f) std::fprintf(f, "query,packet,threads,rays,seconds,mrays_per_s,cpu_seconds,mrays_per_cpu_s\n");
    int hw = tbb::this_task_arena::max_concurrency();
    for (int threads : {1, hw}) {
        tbb::task_arena arena(threads);
        // One HostScene per forced packet width, built from the same description.
        for (int width : {1, 4, 8, 16}) {
            HostSceneOptions wo = ho;
            wo.packetWidth = width;
            auto s = HostScene::Build(desc, wo);
            for (int order = 0; order < 2; ++order) {
                const std::vector<Ray> &rays = order == 0 ? shadow : coherent;
                const char *name = order == 0 ? "occluded" : "occluded_coherent";
                std::vector<uint8_t> occ(rays.size());
                auto run = [&] {
                    arena.execute([&] {
                        tbb::parallel_for(size_t(0), (rays.size() + 1023) / 1024, [&](size_t b) {
                            size_t lo = b * 1024, hi = std::min(rays.size(), lo + 1024);
                            s->Geometry().Occluded(std::span<const Ray>(rays).subspan(lo, hi - lo),
                                                   std::span<uint8_t>(occ).subspan(lo, hi - lo));
                        });
                    });
                };
                run();  // warm up
                auto a = Clock::now();
                std::clock_t c0 = std::clock();
                for (int rep = 0; rep < 3; ++rep) run();
                double sec = std::chrono::duration<double>(Clock::now() - a).count() / 3;
                double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC / 3;  // all threads' CPU time
                std::printf("%-17s packet %2d threads %d: %.2f Mrays/s wall, %.2f Mrays per CPU-second (%zu rays)\n",
                            name, width, threads, rays.size() / sec * 1e-6, rays.size() / cpu * 1e-6, rays.size());
                if (f) std::fprintf(f, "%s,%d,%d,%zu,%.6f,%.3f,%.6f,%.3f\n", name, width, threads, rays.size(),
                                    sec, rays.size() / sec * 1e-6, cpu, rays.size() / cpu * 1e-6);
            }
            std::vector<SurfaceHit> hits(eye.size());
            std::vector<uint8_t> found(eye.size());
            auto runI = [&] {
                arena.execute([&] {
                    tbb::parallel_for(size_t(0), (eye.size() + 1023) / 1024, [&](size_t b) {
                        size_t lo = b * 1024, hi = std::min(eye.size(), lo + 1024);
                        s->Geometry().Intersect(std::span<const Ray>(eye).subspan(lo, hi - lo),
                                                std::span<SurfaceHit>(hits).subspan(lo, hi - lo),
                                                std::span<uint8_t>(found).subspan(lo, hi - lo));
                    });
                });
            };
            runI();
            auto a = Clock::now();
            std::clock_t c0 = std::clock();
            for (int rep = 0; rep < 3; ++rep) runI();
            double sec = std::chrono::duration<double>(Clock::now() - a).count() / 3;
            double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC / 3;
            std::printf("intersect packet %2d threads %d: %.2f Mrays/s wall, %.2f Mrays per CPU-second (%zu rays)\n",
                        width, threads, eye.size() / sec * 1e-6, eye.size() / cpu * 1e-6, eye.size());
            if (f) std::fprintf(f, "intersect,%d,%d,%zu,%.6f,%.3f,%.6f,%.3f\n", width, threads, eye.size(), sec,
                                eye.size() / sec * 1e-6, cpu, eye.size() / cpu * 1e-6);
        }
    }
    if (f) std::fclose(f);
    return 0;
}

// bench_light_clusters: LightSlice irradiance at DMS scale (4096 slices of 25 receivers, 3000
// VPLs, a sphere occluder) for several budgets, and MRCS shading of 256^2 diffuse points;
// timings, shadow rays and relative RMSE against the exact sums. Prints a table, writes CSV.
//   usage: bench_light_clusters [--csv=bench_light_clusters.csv] [--quick]   (support/bench_cli.h)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include <dms/lights/light_clusters.h>
#include <dms/lights/row_column_sampling.h>

#include "bench_cli.h"
#include "lights_test_scene.h"

using namespace dms;
using namespace lightstest;

namespace {

double Since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double RelativeRmse(const std::vector<RGB> &a, const std::vector<RGB> &b) {
    double se = 0, mean = 0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            se += double(a[i][c] - b[i][c]) * (a[i][c] - b[i][c]);
            mean += b[i][c];
        }
    return std::sqrt(se / (3.0 * a.size())) / (mean / (3.0 * a.size()));
}

/// Estimates every receiver of every `stride`-th slice; returns them in slice order.
std::vector<RGB> EstimateSlices(const IrradianceEstimator &est, const Receivers &r, int stride,
                                int64_t *rays) {
    std::vector<RGB> out;
    ReceiverSet set = r.Set();
    for (uint32_t s = 0; s < r.slices.size(); s += stride) {
        std::vector<uint32_t> idx(r.slices[s].size());
        std::iota(idx.begin(), idx.end(), r.slices[s].begin);
        std::vector<RGB> e(idx.size());
        *rays += est.Estimate(set, idx, s, e);
        out.insert(out.end(), e.begin(), e.end());
    }
    return out;
}

}  // namespace

int main(int argc, char **argv) {
    std::string csvPath = "bench_light_clusters.csv";
    bool quick = false;
    CLI::App app{"LightSlice irradiance at DMS scale and MRCS shading of diffuse points.",
                 "bench_light_clusters"};
    dms_bench::AddCsvOption(app, &csvPath);
    app.add_flag("--quick", quick, "a smaller problem");
    if (int rc = dms_bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
    std::ofstream csv(csvPath);
    csv << "method,budget,receivers,lights,prepare_s,reduced_s,global_s,refine_s,estimate_s,"
           "prepare_rays,estimate_rays_per_receiver,rays_per_s,rel_rmse\n";

    const int grid = quick ? 24 : 64;
    Receivers r = MakeFloor(grid, 5, 1.3f, 1);
    std::vector<Vpl> lights = MakeLights(quick ? 1000 : 3000, true, 2);
    SphereVisibility vis = MakeOccluder();
    const int stride = 8;  // exact reference on every 8th slice

    ExactIrradianceEstimator exact;
    exact.Prepare(r.Set(), r.slices, lights, vis);
    int64_t exactRays = 0;
    auto t0 = std::chrono::steady_clock::now();
    std::vector<RGB> ref = EstimateSlices(exact, r, stride, &exactRays);
    double exactS = Since(t0);
    std::printf("receivers %zu, slices %zu, lights %zu; exact on %zu receivers: %.2f s, %.3g rays/s\n",
                r.p.size(), r.slices.size(), lights.size(), ref.size(), exactS, exactRays / exactS);

    std::printf("%8s %9s %9s %9s %9s %11s %12s %10s\n", "budget", "prepare", "reduced", "global",
                "refine", "estimate", "rays/recv", "relRMSE");
    for (int budget : {50, 100, 300, 600}) {
        LightSliceOptions o;
        o.budget = budget;
        o.seed = 3;
        LightSliceEstimator ls(o);
        IrradiancePrepareStats st;
        t0 = std::chrono::steady_clock::now();
        ls.Prepare(r.Set(), r.slices, lights, vis, &st);
        double prepS = Since(t0);
        int64_t rays = 0;
        t0 = std::chrono::steady_clock::now();
        std::vector<RGB> all = EstimateSlices(ls, r, 1, &rays);
        double estS = Since(t0);
        std::vector<RGB> sub;
        for (uint32_t s = 0; s < r.slices.size(); ++s)
            for (uint32_t i = r.slices[s].begin; i < r.slices[s].end; ++i)
                if (s % stride == 0) sub.push_back(all[i]);
        double err = RelativeRmse(sub, ref);
        double rpr = double(rays) / double(r.p.size());
        std::printf("%8d %9.2f %9.2f %9.2f %9.2f %11.2f %12.1f %10.4f\n", budget, prepS,
                    st.seconds.reducedMatrix, st.seconds.globalClustering, st.seconds.refinement,
                    estS, rpr, err);
        csv << "lightslice," << budget << ',' << r.p.size() << ',' << lights.size() << ',' << prepS
            << ',' << st.seconds.reducedMatrix << ',' << st.seconds.globalClustering << ','
            << st.seconds.refinement << ',' << estS << ',' << st.shadowRays << ',' << rpr << ','
            << rays / estS << ',' << err << '\n';
    }

    // MRCS on diffuse points.
    const int res = quick ? 96 : 256;
    std::vector<ShadingPoint> pts = CurvedFloorPoints(res, [](float, float) { return RGB(0.7f, 0.5f, 0.3f); });
    MrcsOptions mo;
    MrcsStats est;
    t0 = std::chrono::steady_clock::now();
    std::vector<RGB> refL = ShadeDiffuseExact(pts, lights, vis, mo, &est);
    double exS = Since(t0);
    for (int c : {100, 300}) {
        mo.columns = c;
        MrcsStats ms;
        t0 = std::chrono::steady_clock::now();
        std::vector<RGB> L = ShadeDiffuseMrcs(pts, lights, vis, mo, &ms);
        double s = Since(t0);
        double err = RelativeRmse(L, refL);
        double rpp = double(ms.shadowRays) / double(pts.size());
        std::printf("MRCS %zu points, rows %d, columns %d: %.2f s (exact %.2f s), %.1f rays/point, "
                    "relRMSE %.4f\n",
                    pts.size(), mo.rows, c, s, exS, rpp, err);
        csv << "mrcs," << c << ',' << pts.size() << ',' << lights.size() << ",0,0,0,0," << s << ','
            << ms.shadowRays << ',' << rpp << ',' << ms.shadowRays / s << ',' << err << '\n';
    }
    return 0;
}

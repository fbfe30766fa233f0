// The work of the bounded gathers on small fixed scenes, as counts (no timing): Arbree's cut size
// and triples (paper Eq. 6 through KernelUpperBound(KernelPairRangeOf(...))) and pass 2's
// visited nodes (Eq. 4 with the normal-cone bound and the d^2 bound table) of dms and jb. Each is
// bounded above by ~1.3x what it measured when these tests were written, with the error it buys
// bounded too: a looser kernel bound (e.g. the bound over every normal in place of the
// normal-aware one) or a broken stop rule makes the counts grow and fails here, a tighter-but-
// wrong one fails the error checks (and the brute-force bound tests of test_kernel_geometry).
#include <dms/arbree.h>
#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/sampling/surface_samples.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <tuple>
#include <vector>

#include "dms_test_scene.h"
#include "metrics.h"

using namespace dms;
using namespace dms_test;

namespace {

CommonOptions Common() {
    CommonOptions c;
    c.surfaceSamplesPerObject = 1500;
    c.nthreads = 2;
    c.seed = 5;
    return c;
}

struct Fixture {
    TestScene ts;
    SceneInput scene;
    SurfaceSampleSet set;
    std::vector<RGB> ref;
};

/// ~1500 samples on the icosphere, 40 directional + 20 omni VPLs, 200 camera samples, an occluder.
const Fixture &Scene() {
    static const Fixture *f = [] {
        auto *x = new Fixture;
        x->ts = MakeSphereScene(3, 0.05f, 40, 20, 0.3f, 200, Normalize(Vec3f(0.3f, 0, 1)), 0.2f, true, 4);
        x->scene = x->ts.Input();
        x->set = GenerateSurfaceSamples(x->scene, Common());
        x->ref = BruteForce(x->scene, Common(), x->set);
        return x;
    }();
    return *f;
}

}  // namespace

TEST(GatherCost, ArbreeCutStaysSmall) {
    const Fixture &f = Scene();
    struct Case {
        float relativeError;
        double maxMeanCut, maxTriplesPerCamera, maxRmse;
    };
    // Measured: mean cut 2154 (largest 2595), 4306 triples per camera sample, RMSE/mean 1.04%.
    for (const Case &k : {Case{0.05f, 2800, 5600, 0.02}}) {
        ArbreeOptions o;
        o.relativeError = k.relativeError;
        const Result r = RenderArbree(f.scene, Common(), o, f.set);
        const Stats::Counts &c = r.stats.counts;
        const double meanCut = double(c.cutSizeTotal) / double(c.cameraSamples);
        const double triples = double(c.gatherNodes) / double(c.cameraSamples);
        const double rmse = RelativeRmse(r.radiance, f.ref);
        std::printf("arbree %.2f: mean cut %.1f (largest %lld), triples/camera %.1f, RMSE/mean %.5f\n",
                    k.relativeError, meanCut, (long long)c.cutSizeMax, triples, rmse);
        EXPECT_LE(meanCut, k.maxMeanCut);
        EXPECT_LE(triples, k.maxTriplesPerCamera);
        EXPECT_LE(rmse, k.maxRmse);
    }
}

TEST(GatherCost, PassTwoVisitsFewNodes) {
    const Fixture &f = Scene();
    const Result d = RenderDualMatrix(f.scene, Common(), DualMatrixOptions{}, f.set);
    const Result j = RenderJensenBuhler(f.scene, Common(), JensenBuhlerOptions{}, f.set);
    // Measured: dms 182 nodes per camera sample (RMSE/mean 0.30%: delta 0.1 with the second-order
    // node estimate; the first-order delta 0.01 of before: 610, 0.044% - on this small sphere the
    // oriented kernel's normal spread, which the estimate does not expand, dominates), jb 701
    // (0.072%; first order 0.064%).
    for (const auto &[name, r, maxNodes, maxRmse] :
         {std::tuple<const char *, const Result *, double, double>{"dms", &d, 240, 0.004},
          std::tuple<const char *, const Result *, double, double>{"jb", &j, 910, 0.005}}) {
        const double nodes = double(r->stats.counts.gatherNodes) / double(r->stats.counts.cameraSamples);
        const double rmse = RelativeRmse(r->radiance, f.ref);
        std::printf("%s: pass-2 nodes/camera %.1f, RMSE/mean %.5f\n", name, nodes, rmse);
        EXPECT_LE(nodes, maxNodes) << name;
        EXPECT_LE(rmse, maxRmse) << name;
    }
}

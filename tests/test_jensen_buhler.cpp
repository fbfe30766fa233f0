// The Jensen-Buhler baseline (paper Eq. 5, pbrt-v2 style) on the shared samples: exact with
// maxError 0 and exact lights, converging as maxError falls, deterministic, irradiance at every
// sample.
#include <dms/jensen_buhler.h>
#include <dms/reference.h>
#include <dms/sampling/surface_samples.h>

#include <gtest/gtest.h>

#include "dms_test_scene.h"

using namespace dms;
using namespace dms_test;

namespace {

CommonOptions Common(int threads = 2) {
    CommonOptions c;
    c.surfaceSamplesPerObject = 2500;
    c.nthreads = threads;
    c.seed = 9;
    return c;
}

struct Fixture {
    TestScene ts;
    SceneInput scene;
    SurfaceSampleSet set;
    std::vector<RGB> ref;
};

const Fixture &Default() {
    static const Fixture *f = [] {
        auto *x = new Fixture;
        x->ts = MakeSphereScene(3, 0.08f, 120, 40, 0.3f, 1000, Normalize(Vec3f(0.3f, 0, 1)), 0.2f,
                                true, 4);
        x->scene = x->ts.Input();
        x->set = GenerateSurfaceSamples(x->scene, Common());
        x->ref = BruteForce(x->scene, Common(), x->set);
        return x;
    }();
    return *f;
}

}  // namespace

TEST(JensenBuhler, MaxErrorZeroExactLightsEqualsBruteForce) {
    const Fixture &f = Default();
    JensenBuhlerOptions o;
    o.maxError = 0;
    o.exactLights = true;
    o.slices = 128;
    Result r = RenderJensenBuhler(f.scene, Common(), o, f.set);
    EXPECT_LT(MaxRelDiff(r.radiance, f.ref), 1e-4);
    Result rr = RenderReference(f.scene, Common(), f.set);
    EXPECT_LT(MaxRelDiff(r.radiance, rr.radiance), 1e-4);
    EXPECT_EQ(r.stats.counts.irradianceFull, int64_t(f.set.size()));
    EXPECT_EQ(r.stats.counts.nonfinite, 0);
}

TEST(JensenBuhler, ErrorFallsWithMaxError) {
    const Fixture &f = Default();
    JensenBuhlerOptions o;
    o.exactLights = true;
    o.slices = 128;
    const double mean = Mean(f.ref);
    double prev = 1e30;
    int64_t prevNodes = 0;
    for (float m : {1.f, 0.2f, 0.05f, 0.01f}) {
        o.maxError = m;
        Result r = RenderJensenBuhler(f.scene, Common(), o, f.set);
        double e = Rmse(r.radiance, f.ref) / mean;
        EXPECT_LE(e, prev * 1.05 + 1e-7) << m;
        EXPECT_GE(r.stats.counts.gatherNodes, prevNodes) << m;
        prev = e;
        prevNodes = r.stats.counts.gatherNodes;
        if (m == 0.05f) {
            EXPECT_LT(e, 0.05);  // pbrt-v2's default is a usable setting
        }
    }
    EXPECT_LT(prev, 0.01);
}

TEST(JensenBuhler, LightSliceDeterministicAcrossThreads) {
    const Fixture &f = Default();
    JensenBuhlerOptions o;
    o.lightClusters = 40;
    o.slices = 128;
    Result a = RenderJensenBuhler(f.scene, Common(1), o, f.set);
    Result b = RenderJensenBuhler(f.scene, Common(2), o, f.set);
    for (size_t i = 0; i < a.radiance.size(); ++i) ASSERT_EQ(a.radiance[i], b.radiance[i]) << i;
    EXPECT_EQ(a.stats.counts.shadowRays, b.stats.counts.shadowRays);
    // The samples handed over (reordered in place, no private copy): the same result.
    SurfaceSampleSet own = f.set;
    Result m = RenderJensenBuhler(f.scene, Common(2), o, std::move(own));
    for (size_t i = 0; i < a.radiance.size(); ++i) ASSERT_EQ(a.radiance[i], m.radiance[i]) << i;
    EXPECT_LT(Rmse(a.radiance, f.ref) / Mean(f.ref), 0.1);
    EXPECT_GT(a.stats.seconds.irradiance, 0);
    EXPECT_GT(a.stats.seconds.rendering, 0);
    EXPECT_GT(a.stats.counts.gatherNodes, 0);
}

TEST(JensenBuhler, Validation) {
    std::string why;
    EXPECT_TRUE(JensenBuhlerOptions{}.IsValid(&why));
    JensenBuhlerOptions o;
    o.maxError = -1;
    EXPECT_FALSE(o.IsValid(&why));
    o = {};
    o.lightClusters = 0;
    EXPECT_FALSE(o.IsValid(&why));
    o = {};
    o.slices = 0;  // sized by the work
    EXPECT_TRUE(o.IsValid(&why));
    o.slices = -1;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_THROW(RenderJensenBuhler(Default().scene, Common(), o, Default().set),
                 std::invalid_argument);
}

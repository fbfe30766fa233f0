// dms::Render (dms/dms.h): the front door dispatches on the options' type and gives exactly what
// the per-method entry points give.
#include <gtest/gtest.h>

#include <dms/dms.h>
#include <dms/sampling/surface_samples.h>

#include "dms_test_scene.h"

namespace {

using namespace dms;
using namespace dms_test;

void ExpectIdentical(const Result &a, const Result &b) {
    ASSERT_EQ(a.radiance.size(), b.radiance.size());
    for (size_t i = 0; i < a.radiance.size(); ++i) {
        EXPECT_EQ(a.radiance[i].r, b.radiance[i].r) << i;
        EXPECT_EQ(a.radiance[i].g, b.radiance[i].g) << i;
        EXPECT_EQ(a.radiance[i].b, b.radiance[i].b) << i;
    }
    EXPECT_EQ(a.stats.counts.surfaceSamples, b.stats.counts.surfaceSamples);
}

TestScene SmallScene() {
    return MakeSphereScene(2, 0.08f, 24, 8, 0.3f, 96, Normalize(Vec3f(0.3f, 0, 1)), 0.2f, true);
}

CommonOptions SmallCommon() {
    CommonOptions c;
    c.surfaceSamplesPerObject = 1500;
    c.nthreads = 2;
    return c;
}

TEST(FrontDoor, EachMethodMatchesItsOwnEntryPoint) {
    TestScene ts = SmallScene();
    SceneInput in = ts.Input();
    CommonOptions common = SmallCommon();
    DualMatrixOptions dm;
    dm.surfaceClusters = 64;
    dm.cameraClusters = 16;
    ExpectIdentical(Render(in, common, dm), RenderDualMatrix(in, common, dm));
    ExpectIdentical(Render(in, common, JensenBuhlerOptions{}),
                    RenderJensenBuhler(in, common, JensenBuhlerOptions{}));
    ExpectIdentical(Render(in, common, ArbreeOptions{}), RenderArbree(in, common, ArbreeOptions{}));
    ExpectIdentical(Render(in, common, ReferenceOptions{}), RenderReference(in, common));
}

TEST(FrontDoor, PrebuiltSamplesAndMethodSelection) {
    TestScene ts = SmallScene();
    SceneInput in = ts.Input();
    CommonOptions common = SmallCommon();
    const SurfaceSampleSet samples = GenerateSurfaceSamples(in, common);
    for (Method m : {Method::DualMatrix, Method::JensenBuhler, Method::Arbree, Method::Reference}) {
        const MethodOptions o = DefaultOptions(m);
        EXPECT_EQ(MethodOf(o), m) << MethodName(m);
        const Result viaSamples = Render(in, common, o, samples);
        const Result direct = Render(in, common, o);
        // Same samples (same seed and options), same result.
        ExpectIdentical(viaSamples, direct);
        EXPECT_GT(Mean(direct.radiance), 0) << MethodName(m);
    }
    // The methods agree with the exact reference to their approximations.
    const Result ref = Render(in, common, ReferenceOptions{}, samples);
    const Result dms = Render(in, common, DualMatrixOptions{}, samples);
    EXPECT_LT(Rmse(dms.radiance, ref.radiance) / Mean(ref.radiance), 0.05);
}

TEST(FrontDoor, InvalidOptionsThrowAsTheMethodsDo) {
    TestScene ts = SmallScene();
    SceneInput in = ts.Input();
    DualMatrixOptions bad;
    bad.epsilon = -1;
    EXPECT_THROW(Render(in, SmallCommon(), bad), std::invalid_argument);
    SceneInput noVisibility = in;
    noVisibility.visibility = nullptr;
    EXPECT_THROW(Render(noVisibility, SmallCommon(), ReferenceOptions{}), std::invalid_argument);
}

}  // namespace

// Issue 8, "no NaN or Inf ever reaches an output": a light sample with a non-finite intensity
// (the kind of value a broken emitter or a 0/0 in a host produces) is fed to every method of
// libdms. Each method must return finite radiance for every camera sample and report the
// replaced values in Stats::counts.nonfinite; the same scene without the bad light must report 0.
#include <dms/arbree.h>
#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/multiple_scattering.h>
#include <dms/reference.h>
#include <dms/sampling/surface_samples.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "dms_test_scene.h"

namespace {

using namespace dms;
using namespace dms_test;

CommonOptions Common() {
    CommonOptions c;
    c.surfaceSamplesPerObject = 600;
    c.nthreads = 2;
    c.seed = 3;
    return c;
}

using RenderFn = std::function<Result(const SceneInput &, const CommonOptions &)>;

struct MethodCase {
    const char *name;
    RenderFn render;
};

std::vector<MethodCase> Methods() {
    return {
        {"reference", [](const SceneInput &s, const CommonOptions &c) { return RenderReference(s, c); }},
        {"dms", [](const SceneInput &s, const CommonOptions &c) {
             return RenderDualMatrix(s, c, DualMatrixOptions{});
         }},
        {"dms_exact_lights", [](const SceneInput &s, const CommonOptions &c) {
             DualMatrixOptions o;
             o.exactLights = true;
             return RenderDualMatrix(s, c, o);
         }},
        {"jb", [](const SceneInput &s, const CommonOptions &c) {
             return RenderJensenBuhler(s, c, JensenBuhlerOptions{});
         }},
        {"arbree", [](const SceneInput &s, const CommonOptions &c) {
             return RenderArbree(s, c, ArbreeOptions{});
         }},
    };
}

TestScene SmallScene() {
    // Unit icosphere (320 triangles), 24 directional + 8 omni lights from +z, 200 camera
    // samples on the lit side.
    return MakeSphereScene(2, 0.1f, 24, 8, 0.3f, 200, Vec3f(0, 0, 1), 0.2f, false, 5);
}

int64_t CountNonFinite(const std::vector<RGB> &v) {
    int64_t n = 0;
    for (const RGB &c : v)
        if (!std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b)) ++n;
    return n;
}

TEST(NonFinite, CleanSceneReportsZero) {
    TestScene ts = SmallScene();
    SceneInput scene = ts.Input();
    for (const MethodCase &m : Methods()) {
        Result r = m.render(scene, Common());
        ASSERT_EQ(r.radiance.size(), ts.cameraSamples.size()) << m.name;
        EXPECT_EQ(CountNonFinite(r.radiance), 0) << m.name;
        EXPECT_EQ(r.stats.counts.nonfinite, 0) << m.name;
        double sum = 0;
        for (const RGB &c : r.radiance) sum += double(c.r) + c.g + c.b;
        EXPECT_GT(sum, 0) << m.name << ": the scene must be lit for the bad-light tests to mean anything";
    }
}

/// Renders the small scene with its first directional (or omni) light set to `badIntensity`
/// and again with that light black (intensity 0).
struct BadLightRuns {
    size_t cameraSamples = 0;
    std::vector<std::pair<Result, Result>> bad_black;  // per method of Methods()
};

BadLightRuns RunWithBadLight(RGB badIntensity, bool badIsOmni) {
    TestScene bad = SmallScene(), black = SmallScene();
    for (size_t i = 0; i < bad.lights.size(); ++i)
        if ((bad.lights[i].type == VplType::Omni) == badIsOmni) {
            bad.lights[i].intensity = badIntensity;
            black.lights[i].intensity = RGB(0.f);
            break;
        }
    BadLightRuns out;
    out.cameraSamples = bad.cameraSamples.size();
    for (const MethodCase &m : Methods())
        out.bad_black.emplace_back(m.render(bad.Input(), Common()), m.render(black.Input(), Common()));
    return out;
}

// Every method returns finite radiance. The reference counts (and zeroes) the camera samples
// whose sum went non-finite; DMS, JB and Arbree drop the bad light's per-sample entries inside light
// evaluation (lights area: light_evaluation.cpp UnoccludedEntry; Arbree before building its light
// tree), so for them the result must be
// bit-identical to the same scene with that light black.
void ExpectGuarded(const char *what, RGB badIntensity, bool badIsOmni) {
    BadLightRuns runs = RunWithBadLight(badIntensity, badIsOmni);
    std::vector<MethodCase> methods = Methods();
    for (size_t k = 0; k < methods.size(); ++k) {
        SCOPED_TRACE(std::string(methods[k].name) + " / " + what);
        const Result &r = runs.bad_black[k].first, &black = runs.bad_black[k].second;
        ASSERT_EQ(r.radiance.size(), runs.cameraSamples);
        EXPECT_EQ(CountNonFinite(r.radiance), 0) << "a NaN/Inf reached the method's output";
        EXPECT_LE(r.stats.counts.nonfinite, int64_t(runs.cameraSamples));
        if (std::string(methods[k].name) == "reference") {
            EXPECT_GT(r.stats.counts.nonfinite, 0) << "the replaced values must be counted";
        } else {
            ASSERT_EQ(black.radiance.size(), r.radiance.size());
            for (size_t i = 0; i < r.radiance.size(); ++i)
                ASSERT_EQ(r.radiance[i], black.radiance[i]) << "camera sample " << i;
        }
    }
}

TEST(NonFinite, InfiniteDirectionalLightIsGuardedAndCounted) {
    const float inf = std::numeric_limits<float>::infinity();
    ExpectGuarded("inf directional", RGB(inf, 1.f, 1.f), false);
}

TEST(NonFinite, NaNOmniLightIsGuardedAndCounted) {
    ExpectGuarded("nan omni", RGB(1.f, std::nanf(""), 1.f), true);
}

TEST(NonFinite, NaNEverywhereIsGuardedAndCounted) {
    ExpectGuarded("nan directional", RGB(std::nanf("")), false);
}

// Issue 8 asks for "guard, count, warn": DMS and JB guard (above) but do not count the dropped
// light entries in Stats::counts.nonfinite yet. Enable when the light evaluation reports them.
TEST(NonFinite, DualMatrixAndJbCountDroppedNonFiniteLights) {
    BadLightRuns runs = RunWithBadLight(RGB(std::nanf("")), false);
    std::vector<MethodCase> methods = Methods();
    for (size_t k = 0; k < methods.size(); ++k)
        EXPECT_GT(runs.bad_black[k].first.stats.counts.nonfinite, 0) << methods[k].name;
}

}  // namespace

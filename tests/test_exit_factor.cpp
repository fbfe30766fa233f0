// The exit factor of Eq. (3) at camera samples whose shading normal faces slightly away from the
// camera (Dot(n, wo) < 0: the silhouettes of a tessellated body with interpolated normals, where a
// camera still sees the surface). Every method takes ExitFactor(profile, Dot(n, wo)), which uses
// |cos|: the radiance there is small but not 0, and equals the radiance at the mirrored direction.
// Until the reference and Arbree clamped the cosine to [0, 1] (factor 0) while pass 2 of dms and
// jb did not, the default scene at 320x240 had two camera samples where the reference was 0 and
// dms and jb were not: both methods' "largest error" was 10.6% of the image mean.
#include <dms/arbree.h>
#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/reference.h>
#include <dms/sampling/surface_samples.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dms_test_scene.h"
#include "metrics.h"

using namespace dms;
using namespace dms_test;

namespace {

/// The small sphere scene with every camera sample doubled: wo tilted just below (cos -0.007, the
/// bad camera sample of the default scene had -0.0069) and just above (+0.007) the tangent plane,
/// in the same tangent direction. Samples 2i (below) and 2i + 1 (above).
SceneInput GrazingScene(TestScene *ts) {
    *ts = MakeSphereScene(3, 0.1f, 4, 4, 0.3f, 40, Normalize(Vec3f(0.3f, 0, 1)), 0.1f, true, 3);
    std::vector<CameraSample> cams;
    for (const CameraSample &c : ts->cameraSamples) {
        const Vec3f a = std::abs(c.n.x) < 0.9f ? Vec3f(1, 0, 0) : Vec3f(0, 1, 0);
        const Vec3f t = Normalize(Cross(c.n, a));
        for (float s : {-1.f, 1.f}) {
            CameraSample g = c;
            g.wo = Normalize(t * std::sqrt(1 - 0.007f * 0.007f) + c.n * (s * 0.007f));
            cams.push_back(g);
        }
    }
    ts->cameraSamples = cams;
    return ts->Input();
}

CommonOptions Common() {
    CommonOptions c;
    c.surfaceSamplesPerObject = 400;
    c.nthreads = 2;
    c.seed = 5;
    return c;
}

/// Below and above the tangent plane agree (the factor sees |cos|; the two cosines differ by
/// float rounding only), and neither is 0 where the sum is lit.
void ExpectSymmetric(const std::vector<RGB> &L, const char *method) {
    int lit = 0;
    for (size_t i = 0; i + 1 < L.size(); i += 2) {
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(L[i][k], L[i + 1][k], 1e-3f * L[i + 1][k] + 1e-30f)
                << method << ": camera sample " << i << " channel " << k;
        }
        if (L[i + 1].g > 0) {
            ++lit;
            EXPECT_GT(L[i].g, 0.f) << method << ": camera sample " << i << " below the tangent plane is black";
        }
    }
    EXPECT_GT(lit, int(L.size() / 4)) << method;
}

}  // namespace

// The reference against the independent brute force (tests' BruteForce: ExitFactor of Dot(n, wo))
// at the bad camera sample's configuration, and symmetric.
TEST(ExitFactor, ReferenceMatchesBruteForceBelowTheTangentPlane) {
    TestScene ts;
    const SceneInput scene = GrazingScene(&ts);
    const SurfaceSampleSet set = GenerateSurfaceSamples(scene, Common());
    const std::vector<RGB> ref = RenderReference(scene, Common(), set).radiance;
    EXPECT_LT(MaxRelDiff(ref, BruteForce(scene, Common(), set)), 1e-4);
    ExpectSymmetric(ref, "reference");
}

// Arbree (exact cut and default), jb and dms take the same factor as the reference.
TEST(ExitFactor, EveryMethodTakesTheSameFactorBelowTheTangentPlane) {
    TestScene ts;
    const SceneInput scene = GrazingScene(&ts);
    const SurfaceSampleSet set = GenerateSurfaceSamples(scene, Common());
    const std::vector<RGB> ref = RenderReference(scene, Common(), set).radiance;
    ArbreeOptions exact;
    exact.relativeError = 0;
    exact.maxCut = 10'000'000;
    const std::vector<RGB> arbree = RenderArbree(scene, Common(), exact, set).radiance;
    EXPECT_LT(MaxRelDiff(arbree, ref), 1e-4);
    ExpectSymmetric(arbree, "arbree (exact cut)");
    ExpectSymmetric(RenderArbree(scene, Common(), ArbreeOptions{}, set).radiance, "arbree");
    const std::vector<RGB> jb = RenderJensenBuhler(scene, Common(), JensenBuhlerOptions{}, set).radiance;
    ExpectSymmetric(jb, "jb");
    const std::vector<RGB> dms = RenderDualMatrix(scene, Common(), DualMatrixOptions{}, set).radiance;
    ExpectSymmetric(dms, "dms");
    // Not a convention apart: the largest error below the tangent plane is that of the method.
    EXPECT_LT(RelativeRmse(jb, ref), 0.1);
    EXPECT_LT(RelativeRmse(dms, ref), 0.1);
}

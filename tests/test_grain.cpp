// Reconstruction grain and several objects / several media (issue 13), through the library.
//
// Slab: a 30 x 30 x 10 mm slab (sigma_a 0.05 /mm, sigma_s' 1 /mm, eta 1.3) lit from straight
// above by a directional light, so every sample of the top face has the same irradiance and the
// exact multiple-scattering radiance is the same at every point of the centre: its spread over a
// grid of camera points in the central 8 x 8 mm is pure reconstruction grain. Targets: std/mean
// <= 0.5% at the default spacing (0.5 mean free paths), and the mean moves < 1% when the spacing
// halves. The former reconstruction (Monte Carlo areas, point kernel) must fail the first, so
// the measurement is known to see grain.
//
// Two objects: two boxes of different media 0.05 mm apart. Each object's radiance must equal
// the radiance of a scene holding that object alone (same samples and lights): no light crosses
// between objects and each keeps its own profile; every method agrees with the reference there.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <dms/arbree.h>
#include <dms/dual_matrix.h>
#include <dms/jensen_buhler.h>
#include <dms/reference.h>

#include "samples_test_meshes.h"

namespace {

using namespace dms;

class AllVisible final : public Visibility {
  public:
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occ) const override {
        for (size_t i = 0; i < rays.size(); ++i) occ[i] = 0;
    }
};

/// Axis-aligned box [lo, hi] of 12 triangles, counter-clockwise seen from outside.
test::OwnedMesh Box(Vec3f lo, Vec3f hi) {
    test::OwnedMesh m;
    m.positions = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                   {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    m.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    return m;
}

DiffusionProfile Medium(float sigmaA, float sigmaSp, float eta) {
    MediumCoefficients c;
    c.sigma_a = RGB(sigmaA);
    c.sigma_s_prime = RGB(sigmaSp);
    c.eta = eta;
    return DiffusionProfile::Create(ProfileModel::BetterDipole, c);
}

struct GrainStats {
    double mean = 0, relStd = 0;
};

GrainStats SlabGrain(float radiusPerMfp, SampleAreas areas, bool footprint) {
    const test::OwnedMesh slab = Box({-15, -15, -10}, {15, 15, 0});
    std::vector<TranslucentObject> objects{{slab.View(), 0}};
    std::vector<DiffusionProfile> media{Medium(0.05f, 1.f, 1.3f)};
    std::vector<Vpl> lights{{VplType::Directional, {0, 0, 1}, {}, RGB(1.f)}};
    std::vector<CameraSample> cams;
    const int n = 24;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            // An irrational offset so that the grid does not line up with anything.
            const float x = -4 + 8 * (i + 0.5f) / n + 0.0123f, y = -4 + 8 * (j + 0.5f) / n + 0.0071f;
            cams.push_back({{x, y, 0}, {0, 0, 1}, {0, 0, 1}, 0});
        }
    AllVisible vis;
    SceneInput scene{objects, media, lights, cams, &vis};
    CommonOptions o;
    o.radiusPerMfp = radiusPerMfp;
    o.sampleAreas = areas;
    o.footprintKernel = footprint;
    o.seed = 7;
    const Result r = RenderReference(scene, o);
    double s = 0, s2 = 0;
    for (const RGB &v : r.radiance) {
        s += v.g;
        s2 += double(v.g) * v.g;
    }
    GrainStats g;
    g.mean = s / double(r.radiance.size());
    g.relStd = std::sqrt(std::max(0.0, s2 / double(r.radiance.size()) - g.mean * g.mean)) / g.mean;
    return g;
}

TEST(Grain, SlabIsSmoothAtTheDefaultSpacingAndStableUnderRefinement) {
    const GrainStats coarse = SlabGrain(0.5f, SampleAreas::Voronoi, true);
    const GrainStats fine = SlabGrain(0.25f, SampleAreas::Voronoi, true);
    std::printf("slab grain: spacing 0.5 mfp: mean %.5f std/mean %.3f%%; 0.25 mfp: mean %.5f "
                "std/mean %.3f%%\n", coarse.mean, 100 * coarse.relStd, fine.mean, 100 * fine.relStd);
    EXPECT_LE(coarse.relStd, 0.005);
    EXPECT_LE(fine.relStd, 0.005);
    EXPECT_LT(std::abs(coarse.mean - fine.mean) / fine.mean, 0.01);
}

TEST(Grain, FormerReconstructionIsGrainy) {
    const GrainStats old = SlabGrain(0.5f, SampleAreas::MonteCarlo, false);
    std::printf("slab grain, Monte Carlo areas and point kernel: mean %.5f std/mean %.3f%%\n", old.mean,
                100 * old.relStd);
    EXPECT_GT(old.relStd, 0.01);
}

struct TwoBoxes {
    test::OwnedMesh a = Box({-5, -5, -4}, {0, 5, 0});
    test::OwnedMesh b = Box({0.05f, -5, -4}, {5.05f, 5, 0});
    test::OwnedMesh none;  // an object without triangles: keeps object indices (and seeds)
    std::vector<DiffusionProfile> media{Medium(0.05f, 1.f, 1.3f), Medium(0.01f, 3.f, 1.5f)};
    std::vector<Vpl> lights{{VplType::Directional, Normalize(Vec3f(0.3f, 0.2f, 1)), {}, RGB(1.f)},
                            {VplType::Omni, {-2, 1, 6}, {}, RGB(30.f)},
                            {VplType::Omni, {7, -1, 4}, {}, RGB(20.f)}};
    std::vector<CameraSample> cams;
    AllVisible vis;
    TwoBoxes() {
        // Camera points on both top faces, dense near the gap.
        for (int i = 0; i < 40; ++i)
            for (int j = 0; j < 5; ++j) {
                const float y = -2 + j;
                const float x = -3 + 6.05f * (i + 0.5f) / 40;
                if (x > -0.001f && x < 0.051f) continue;
                cams.push_back({{x, y, 0}, {0, 0, 1}, Normalize(Vec3f(0.2f, 0, 1)), x < 0 ? 0u : 1u});
            }
    }
    SceneInput Scene(const std::vector<TranslucentObject> &objects) {
        return SceneInput{objects, media, lights, cams, &vis};
    }
};

TEST(MultipleObjects, NoLightCrossesBetweenObjectsAndEachKeepsItsProfile) {
    TwoBoxes t;
    const std::vector<TranslucentObject> both{{t.a.View(), 0}, {t.b.View(), 1}};
    const std::vector<TranslucentObject> onlyA{{t.a.View(), 0}, {t.none.View(), 1}};
    const std::vector<TranslucentObject> onlyB{{t.none.View(), 0}, {t.b.View(), 1}};
    CommonOptions o;
    o.seed = 2;
    const Result rBoth = RenderReference(t.Scene(both), o);
    const Result rA = RenderReference(t.Scene(onlyA), o);
    const Result rB = RenderReference(t.Scene(onlyB), o);
    // With the other object's medium the result would differ: check that it does.
    const std::vector<TranslucentObject> swapped{{t.a.View(), 1}, {t.b.View(), 0}};
    const Result rSwapped = RenderReference(t.Scene(swapped), o);
    double maxRel = 0, minSwapDiff = 1e30;
    for (size_t i = 0; i < t.cams.size(); ++i) {
        const RGB alone = t.cams[i].object == 0 ? rA.radiance[i] : rB.radiance[i];
        ASSERT_GT(alone.g, 0);
        maxRel = std::max(maxRel, double(std::abs(rBoth.radiance[i].g - alone.g) / alone.g));
        minSwapDiff = std::min(minSwapDiff, double(std::abs(rSwapped.radiance[i].g - alone.g) / alone.g));
    }
    EXPECT_LT(maxRel, 1e-6);
    EXPECT_GT(minSwapDiff, 0.05);
}

TEST(MultipleObjects, EveryMethodAgreesWithTheReference) {
    TwoBoxes t;
    const std::vector<TranslucentObject> both{{t.a.View(), 0}, {t.b.View(), 1}};
    const SceneInput scene = t.Scene(both);
    CommonOptions o;
    o.seed = 4;
    const SurfaceSampleSet samples = GenerateSurfaceSamples(scene, o);
    const Result ref = RenderReference(scene, o, samples);
    DualMatrixOptions d;
    d.epsilon = 0;
    d.delta = 0;
    d.exactLights = true;
    JensenBuhlerOptions jb;
    jb.maxError = 0;
    jb.exactLights = true;
    ArbreeOptions ab;
    ab.relativeError = 0;
    ab.maxCut = 1 << 30;
    const Result rd = RenderDualMatrix(scene, o, d, samples);
    const Result rj = RenderJensenBuhler(scene, o, jb, samples);
    const Result ra = RenderArbree(scene, o, ab, samples);
    // Default settings: within a few percent of the reference.
    const Result rdDefault = RenderDualMatrix(scene, o, DualMatrixOptions{}, samples);
    double e[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < t.cams.size(); ++i) {
        const double r = ref.radiance[i].g;
        ASSERT_GT(r, 0);
        e[0] = std::max(e[0], std::abs(rd.radiance[i].g - r) / r);
        e[1] = std::max(e[1], std::abs(rj.radiance[i].g - r) / r);
        e[2] = std::max(e[2], std::abs(ra.radiance[i].g - r) / r);
        e[3] = std::max(e[3], std::abs(rdDefault.radiance[i].g - r) / r);
    }
    EXPECT_LT(e[0], 1e-4);
    EXPECT_LT(e[1], 1e-4);
    EXPECT_LT(e[2], 1e-4);
    EXPECT_LT(e[3], 0.05);
}

}  // namespace

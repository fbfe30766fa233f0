#include <gtest/gtest.h>

#include <cmath>

#include <dms/geometry.h>
#include <dms/light_samples.h>

using namespace dms;

TEST(Bounds, DistanceToPointAndBox) {
    Bounds3f b({0, 0, 0}, {1, 1, 1});
    EXPECT_FLOAT_EQ(DistanceSquared(Vec3f(0.5f, 0.5f, 0.5f), b), 0.f);
    EXPECT_FLOAT_EQ(DistanceSquared(Vec3f(2, 0.5f, 0.5f), b), 1.f);
    EXPECT_FLOAT_EQ(DistanceSquared(Vec3f(2, 2, 0.5f), b), 2.f);
    Bounds3f c({3, 0, 0}, {4, 1, 1});
    EXPECT_FLOAT_EQ(DistanceSquared(b, c), 4.f);
    EXPECT_FLOAT_EQ(DistanceSquared(b, Bounds3f({0.5f, 0.5f, 0.5f}, {2, 2, 2})), 0.f);
    EXPECT_TRUE(Bounds3f().IsEmpty());
    EXPECT_EQ(Bounds3f({0, 0, 0}, {1, 3, 2}).MaxDimension(), 1);
}

TEST(Frustum, CullsBoxesOutsideOnePlane) {
    ViewFrustum f;
    for (Plane &p : f.planes) p = Plane{{0, 0, 1}, 10.f};  // z >= -10 (duplicated planes)
    f.planes[0] = Plane{{1, 0, 0}, 0.f};                  // x >= 0
    EXPECT_FALSE(f.Culls(Bounds3f({-1, 0, 0}, {1, 1, 1})));
    EXPECT_TRUE(f.Culls(Bounds3f({-3, 0, 0}, {-1, 1, 1})));
}

TEST(VplIrradiance, OrientedPointLightInverseSquareAndCosines) {
    // Oriented light 2 units above the origin, facing down; receiver tilted by 60 degrees.
    Vpl l{VplType::Oriented, {0, 0, 2}, {0, 0, -1}, RGB(8.f)};
    Vec3f n = Normalize(Vec3f(std::sin(1.0471976f), 0, std::cos(1.0471976f)));
    ShadowRay ray;
    RGB e = VplIrradiance(l, {0, 0, 0}, n, 0.f, 1e-3f, &ray);
    EXPECT_NEAR(e.r, 8.f * 0.5f / 4.f, 1e-5f);  // I cos / d^2
    EXPECT_NEAR(ray.tMax, 2.f, 2e-3f);
    EXPECT_FLOAT_EQ(ray.tMin, 1e-3f);
    // Clamped: distance clamp larger than the distance.
    e = VplIrradiance(l, {0, 0, 0}, {0, 0, 1}, 16.f, 1e-3f, &ray);
    EXPECT_NEAR(e.r, 8.f / 16.f, 1e-6f);
    // Behind the receiver: no contribution, nothing to trace.
    e = VplIrradiance(l, {0, 0, 0}, {0, 0, -1}, 0.f, 1e-3f, &ray);
    EXPECT_TRUE(IsBlack(e));
}

TEST(VplIrradiance, DirectionalLightIsCosineWeighted) {
    Vpl l{VplType::Directional, Normalize(Vec3f(1, 0, 1)), {}, RGB(3.f)};
    ShadowRay ray;
    RGB e = VplIrradiance(l, {0, 0, 0}, {0, 0, 1}, 0.f, 1e-3f, &ray);
    EXPECT_NEAR(e.g, 3.f / std::sqrt(2.f), 1e-5f);
    EXPECT_TRUE(std::isinf(ray.tMax));
}

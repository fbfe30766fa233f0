// pbrt-v4 transforms: hand-computed matrices, inverses, normals, LookAt + Perspective.
#include <gtest/gtest.h>

#include <cmath>

#include <dms_pbrt/transform.h>

using namespace dms;
using namespace dms::pbrt;

namespace {

void ExpectMatrix(const double (&a)[4][4], const double (&b)[4][4], double eps = 1e-9) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(a[i][j], b[i][j], eps) << i << "," << j;
}

void ExpectVec(Vec3f a, Vec3f b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
    EXPECT_NEAR(a.z, b.z, eps);
}

void ExpectInverse(const Transform &t) {
    Transform p = t * t.Inverse();
    const double id[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    ExpectMatrix(p.Matrix(), id, 1e-6);
}

}  // namespace

TEST(Transform, TranslateScale) {
    Transform t = Transform::Translate(Vec3f(1, -2, 3));
    const double m[4][4] = {{1, 0, 0, 1}, {0, 1, 0, -2}, {0, 0, 1, 3}, {0, 0, 0, 1}};
    ExpectMatrix(t.Matrix(), m);
    ExpectVec(t.ApplyPoint(Vec3f(1, 1, 1)), Vec3f(2, -1, 4));
    ExpectVec(t.ApplyVector(Vec3f(1, 1, 1)), Vec3f(1, 1, 1));  // vectors ignore translation
    ExpectInverse(t);
    Transform s = Transform::Scale(2, 4, -1);
    const double ms[4][4] = {{2, 0, 0, 0}, {0, 4, 0, 0}, {0, 0, -1, 0}, {0, 0, 0, 1}};
    ExpectMatrix(s.Matrix(), ms);
    EXPECT_TRUE(s.SwapsHandedness());
    EXPECT_FALSE(t.SwapsHandedness());
    ExpectInverse(s);
    EXPECT_THROW(Transform::Scale(0, 1, 1), std::invalid_argument);
}

TEST(Transform, RotateAboutAxes) {
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);  // 30 degrees
    const double rx[4][4] = {{1, 0, 0, 0}, {0, c, -s, 0}, {0, s, c, 0}, {0, 0, 0, 1}};
    const double ry[4][4] = {{c, 0, s, 0}, {0, 1, 0, 0}, {-s, 0, c, 0}, {0, 0, 0, 1}};
    const double rz[4][4] = {{c, -s, 0, 0}, {s, c, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    ExpectMatrix(Transform::Rotate(30, Vec3f(1, 0, 0)).Matrix(), rx, 1e-7);
    ExpectMatrix(Transform::Rotate(30, Vec3f(0, 5, 0)).Matrix(), ry, 1e-7);
    ExpectMatrix(Transform::Rotate(30, Vec3f(0, 0, 1)).Matrix(), rz, 1e-7);
    ExpectInverse(Transform::Rotate(73, Vec3f(1, 2, 3)));
    EXPECT_THROW(Transform::Rotate(30, Vec3f(0, 0, 0)), std::invalid_argument);
}

TEST(Transform, CompositionOrderAndNormals) {
    // (T * R) p = T (R p): rotate first, then translate.
    Transform tr = Transform::Translate(Vec3f(1, 0, 0)) * Transform::Rotate(90, Vec3f(0, 0, 1));
    ExpectVec(tr.ApplyPoint(Vec3f(1, 0, 0)), Vec3f(1, 1, 0));
    // Normals transform by the inverse transpose: a plane z = x scaled by 2 in x.
    Transform s = Transform::Scale(2, 1, 1);
    Vec3f n = s.ApplyNormal(Vec3f(1, 0, -1));  // normal of z = x
    Vec3f tangent = s.ApplyVector(Vec3f(1, 0, 1));  // tangent of z = x
    EXPECT_NEAR(Dot(n, tangent), 0, 1e-6);
    Bounds3f b = Transform::Rotate(90, Vec3f(0, 0, 1)).ApplyBounds(Bounds3f(Vec3f(0, 0, 0), Vec3f(2, 1, 1)));
    ExpectVec(b.pMin, Vec3f(-1, 0, 0));
    ExpectVec(b.pMax, Vec3f(0, 2, 1));
}

TEST(Transform, LookAtHandComputed) {
    // Eye (1,2,3) looking along +x with up +z: camera z = +x, camera x = up x dir = z x x = +y,
    // camera y = dir x right = x x y = +z.
    Transform c = Transform::LookAt(Vec3f(1, 2, 3), Vec3f(5, 2, 3), Vec3f(0, 0, 1));
    const double m[4][4] = {{0, 1, 0, -2}, {0, 0, 1, -3}, {1, 0, 0, -1}, {0, 0, 0, 1}};
    ExpectMatrix(c.Matrix(), m, 1e-7);
    ExpectVec(c.ApplyPoint(Vec3f(1, 2, 3)), Vec3f(0, 0, 0));
    ExpectInverse(c);
    EXPECT_THROW(Transform::LookAt(Vec3f(1, 1, 1), Vec3f(1, 1, 1), Vec3f(0, 1, 0)), std::invalid_argument);
    EXPECT_THROW(Transform::LookAt(Vec3f(0, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 2, 0)), std::invalid_argument);
}

TEST(Transform, PerspectiveConsistentWithLookAt) {
    const float fov = 40;
    Transform p = Transform::Perspective(fov, 1e-2f, 1000.f);
    // z maps to [0, 1] between near and far; x, y divided by z and scaled by 1 / tan(fov / 2).
    EXPECT_NEAR(p.ApplyPoint(Vec3f(0, 0, 1e-2f)).z, 0, 1e-5);
    EXPECT_NEAR(p.ApplyPoint(Vec3f(0, 0, 1000)).z, 1, 1e-5);
    const double t = std::tan(fov / 2 * M_PI / 180);
    Vec3f q = p.ApplyPoint(Vec3f(float(3 * t), float(-3 * t), 3));
    EXPECT_NEAR(q.x, 1, 1e-5);
    EXPECT_NEAR(q.y, -1, 1e-5);
    // Through LookAt: a world point on the view axis lands in the centre, one on the edge of the
    // field of view at the edge of the screen.
    Transform cam = Transform::LookAt(Vec3f(0, 0, 0), Vec3f(0, 0, -10), Vec3f(0, 1, 0));
    Transform proj = p * cam;
    Vec3f centre = proj.ApplyPoint(Vec3f(0, 0, -7));
    EXPECT_NEAR(centre.x, 0, 1e-6);
    EXPECT_NEAR(centre.y, 0, 1e-6);
    Vec3f top = proj.ApplyPoint(Vec3f(0, float(7 * t), -7));
    EXPECT_NEAR(top.y, 1, 1e-5);
}

TEST(Transform, SingularMatrixRejected) {
    const double m[4][4] = {{1, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    EXPECT_THROW(Transform t(m), std::invalid_argument);
    EXPECT_TRUE(Transform().IsIdentity());
}

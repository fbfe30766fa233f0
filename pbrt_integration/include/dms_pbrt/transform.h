// dms_pbrt/transform.h: 4x4 affine/projective transforms with pbrt-v4's conventions
// (row-major m[row][col], column vectors: p' = M p; Translate/Scale/Rotate/LookAt as pbrt-v4).
#pragma once

#include <dms/geometry.h>

namespace dms::pbrt {

class Transform {
  public:
    Transform();  ///< identity
    explicit Transform(const double m[4][4]);  ///< computes the inverse; throws if singular
    Transform(const double m[4][4], const double mInv[4][4]);

    static Transform Translate(Vec3f delta);
    static Transform Scale(float x, float y, float z);
    /// Rotation by `degrees` about `axis` (need not be normalised), as pbrt's Rotate.
    static Transform Rotate(float degrees, Vec3f axis);
    /// pbrt-v4 LookAt: returns camera-from-world (the CTM is multiplied by it).
    static Transform LookAt(Vec3f eye, Vec3f look, Vec3f up);
    /// pbrt-v4 perspective projection (fov in degrees, for the shorter image axis).
    static Transform Perspective(float fovDegrees, float zNear, float zFar);

    Transform operator*(const Transform &t) const;
    Transform Inverse() const { return Transform(mInv_, m_); }
    bool IsIdentity() const;
    /// True if the transform flips handedness (negative determinant of the 3x3 part).
    bool SwapsHandedness() const;

    Vec3f ApplyPoint(Vec3f p) const;    ///< with the homogeneous divide
    Vec3f ApplyVector(Vec3f v) const;
    Vec3f ApplyNormal(Vec3f n) const;   ///< by the inverse transpose (not normalised)
    Bounds3f ApplyBounds(const Bounds3f &b) const;

    const double (&Matrix() const)[4][4] { return m_; }
    const double (&InverseMatrix() const)[4][4] { return mInv_; }

  private:
    double m_[4][4];
    double mInv_[4][4];
};

}  // namespace dms::pbrt

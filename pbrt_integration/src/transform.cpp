#include <dms_pbrt/transform.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace dms::pbrt {
namespace {

void SetIdentity(double m[4][4]) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) m[i][j] = i == j ? 1.0 : 0.0;
}

void Multiply(const double a[4][4], const double b[4][4], double out[4][4]) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[i][k] * b[k][j];
            out[i][j] = s;
        }
}

// Gauss-Jordan with partial pivoting; false if singular.
bool Invert(const double m[4][4], double inv[4][4]) {
    double a[4][8];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            a[i][j] = m[i][j];
            a[i][j + 4] = i == j ? 1.0 : 0.0;
        }
    for (int c = 0; c < 4; ++c) {
        int piv = c;
        for (int r = c + 1; r < 4; ++r)
            if (std::abs(a[r][c]) > std::abs(a[piv][c])) piv = r;
        if (!(std::abs(a[piv][c]) > 1e-300)) return false;
        if (piv != c)
            for (int j = 0; j < 8; ++j) std::swap(a[c][j], a[piv][j]);
        double d = a[c][c];
        for (int j = 0; j < 8; ++j) a[c][j] /= d;
        for (int r = 0; r < 4; ++r) {
            if (r == c) continue;
            double f = a[r][c];
            if (f != 0)
                for (int j = 0; j < 8; ++j) a[r][j] -= f * a[c][j];
        }
    }
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) inv[i][j] = a[i][j + 4];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (!std::isfinite(inv[i][j])) return false;
    return true;
}

void Copy(const double src[4][4], double dst[4][4]) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) dst[i][j] = src[i][j];
}

}  // namespace

Transform::Transform() {
    SetIdentity(m_);
    SetIdentity(mInv_);
}

Transform::Transform(const double m[4][4]) {
    Copy(m, m_);
    if (!Invert(m_, mInv_)) throw std::invalid_argument("singular transformation matrix");
}

Transform::Transform(const double m[4][4], const double mInv[4][4]) {
    Copy(m, m_);
    Copy(mInv, mInv_);
}

Transform Transform::Translate(Vec3f d) {
    double m[4][4] = {{1, 0, 0, d.x}, {0, 1, 0, d.y}, {0, 0, 1, d.z}, {0, 0, 0, 1}};
    double mi[4][4] = {{1, 0, 0, -d.x}, {0, 1, 0, -d.y}, {0, 0, 1, -d.z}, {0, 0, 0, 1}};
    return Transform(m, mi);
}

Transform Transform::Scale(float x, float y, float z) {
    double m[4][4] = {{x, 0, 0, 0}, {0, y, 0, 0}, {0, 0, z, 0}, {0, 0, 0, 1}};
    return Transform(m);  // throws for a zero scale
}

Transform Transform::Rotate(float degrees, Vec3f axisIn) {
    double len = std::sqrt(double(axisIn.x) * axisIn.x + double(axisIn.y) * axisIn.y +
                           double(axisIn.z) * axisIn.z);
    if (!(len > 0)) throw std::invalid_argument("Rotate: zero-length axis");
    double ax = axisIn.x / len, ay = axisIn.y / len, az = axisIn.z / len;
    double theta = degrees * std::numbers::pi / 180.0;
    double s = std::sin(theta), c = std::cos(theta);
    double m[4][4];
    m[0][0] = ax * ax + (1 - ax * ax) * c;
    m[0][1] = ax * ay * (1 - c) - az * s;
    m[0][2] = ax * az * (1 - c) + ay * s;
    m[0][3] = 0;
    m[1][0] = ax * ay * (1 - c) + az * s;
    m[1][1] = ay * ay + (1 - ay * ay) * c;
    m[1][2] = ay * az * (1 - c) - ax * s;
    m[1][3] = 0;
    m[2][0] = ax * az * (1 - c) - ay * s;
    m[2][1] = ay * az * (1 - c) + ax * s;
    m[2][2] = az * az + (1 - az * az) * c;
    m[2][3] = 0;
    m[3][0] = m[3][1] = m[3][2] = 0;
    m[3][3] = 1;
    double mt[4][4];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) mt[i][j] = m[j][i];  // rotation: inverse = transpose
    return Transform(m, mt);
}

Transform Transform::LookAt(Vec3f eye, Vec3f look, Vec3f up) {
    // World-from-camera has columns (right, newUp, dir, eye); camera space is left-handed with
    // +z along the viewing direction, as in pbrt.
    Vec3f dirV = look - eye;
    if (!(LengthSquared(dirV) > 0)) throw std::invalid_argument("LookAt: eye and look coincide");
    Vec3f dir = Normalize(dirV);
    Vec3f upN = LengthSquared(up) > 0 ? Normalize(up) : up;
    Vec3f rightV = Cross(upN, dir);
    if (!(LengthSquared(rightV) > 1e-12f))
        throw std::invalid_argument("LookAt: \"up\" vector is parallel to the viewing direction");
    Vec3f right = Normalize(rightV);
    Vec3f newUp = Cross(dir, right);
    double w[4][4] = {{right.x, newUp.x, dir.x, eye.x},
                      {right.y, newUp.y, dir.y, eye.y},
                      {right.z, newUp.z, dir.z, eye.z},
                      {0, 0, 0, 1}};
    Transform worldFromCamera(w);
    return worldFromCamera.Inverse();
}

Transform Transform::Perspective(float fovDegrees, float n, float f) {
    double persp[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, f / (f - n), -f * n / (f - n)},
                          {0, 0, 1, 0}};
    double invTan = 1.0 / std::tan(fovDegrees * std::numbers::pi / 360.0);
    Transform p(persp);
    Transform s = Scale(float(invTan), float(invTan), 1);
    return s * p;
}

Transform Transform::operator*(const Transform &t) const {
    double m[4][4], mi[4][4];
    Multiply(m_, t.m_, m);
    Multiply(t.mInv_, mInv_, mi);
    return Transform(m, mi);
}

bool Transform::IsIdentity() const {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (m_[i][j] != (i == j ? 1.0 : 0.0)) return false;
    return true;
}

bool Transform::SwapsHandedness() const {
    double det = m_[0][0] * (m_[1][1] * m_[2][2] - m_[1][2] * m_[2][1]) -
                 m_[0][1] * (m_[1][0] * m_[2][2] - m_[1][2] * m_[2][0]) +
                 m_[0][2] * (m_[1][0] * m_[2][1] - m_[1][1] * m_[2][0]);
    return det < 0;
}

Vec3f Transform::ApplyPoint(Vec3f p) const {
    double x = p.x, y = p.y, z = p.z;
    double xp = m_[0][0] * x + m_[0][1] * y + m_[0][2] * z + m_[0][3];
    double yp = m_[1][0] * x + m_[1][1] * y + m_[1][2] * z + m_[1][3];
    double zp = m_[2][0] * x + m_[2][1] * y + m_[2][2] * z + m_[2][3];
    double wp = m_[3][0] * x + m_[3][1] * y + m_[3][2] * z + m_[3][3];
    if (wp == 1) return Vec3f(float(xp), float(yp), float(zp));
    return Vec3f(float(xp / wp), float(yp / wp), float(zp / wp));
}

Vec3f Transform::ApplyVector(Vec3f v) const {
    double x = v.x, y = v.y, z = v.z;
    return Vec3f(float(m_[0][0] * x + m_[0][1] * y + m_[0][2] * z),
                 float(m_[1][0] * x + m_[1][1] * y + m_[1][2] * z),
                 float(m_[2][0] * x + m_[2][1] * y + m_[2][2] * z));
}

Vec3f Transform::ApplyNormal(Vec3f n) const {
    double x = n.x, y = n.y, z = n.z;
    return Vec3f(float(mInv_[0][0] * x + mInv_[1][0] * y + mInv_[2][0] * z),
                 float(mInv_[0][1] * x + mInv_[1][1] * y + mInv_[2][1] * z),
                 float(mInv_[0][2] * x + mInv_[1][2] * y + mInv_[2][2] * z));
}

Bounds3f Transform::ApplyBounds(const Bounds3f &b) const {
    Bounds3f r;
    for (int i = 0; i < 8; ++i)
        r.Extend(ApplyPoint(Vec3f((i & 1) ? b.pMax.x : b.pMin.x, (i & 2) ? b.pMax.y : b.pMin.y,
                                  (i & 4) ? b.pMax.z : b.pMin.z)));
    return r;
}

}  // namespace dms::pbrt

// dms_pbrt/sampling.h: piecewise-constant distributions and the standard warps of [0,1)^n onto
// disks, spheres, cones and triangles (pbrt-v4's util/sampling.h, rewritten).
//
// Every function takes its random numbers u in [0,1) as arguments (no hidden RNG): the same u
// give the same result. Directions are in a local frame with +z as the "up" axis (normal);
// pdfs are per unit solid angle (sr^-1) for directions and per unit area for points.
#pragma once

#include <dms/geometry.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dms::pbrt {

/// Largest float below 1: clamp target for u values and sampled coordinates.
inline constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;

/// Piecewise-constant density on [min, max) proportional to n non-negative values f[i], each on
/// a bin of width (max - min) / n.
class PiecewiseConstant1D {
  public:
    PiecewiseConstant1D() = default;
    /// Throws std::invalid_argument if f is empty, has a negative or non-finite entry, or
    /// !(min < max). If every f[i] is 0 the distribution is uniform (Integral() stays 0).
    explicit PiecewiseConstant1D(std::span<const float> f, float min = 0, float max = 1);

    /// Maps u in [0,1) to x in [min, max) with density Pdf(x); bins with f[i] == 0 are never
    /// returned. Optional outputs: *pdf (density wrt x) and *offset (bin index).
    float Sample(float u, float *pdf = nullptr, int *offset = nullptr) const;
    /// Density wrt x of Sample at x (0 outside [min, max)).
    float Pdf(float x) const;
    /// The u that Sample maps to x (inverse CDF); nullopt outside [min, max].
    std::optional<float> Invert(float x) const;

    /// Integral of f over [min, max] (sum f[i] * binWidth).
    float Integral() const { return funcInt_; }
    size_t size() const { return func_.size(); }
    float Min() const { return min_; }
    float Max() const { return max_; }
    /// Probability of bin i (f[i] * binWidth / Integral(); 1/n each when all-zero).
    float BinProbability(int i) const { return cdf_[size_t(i) + 1] - cdf_[size_t(i)]; }

  private:
    std::vector<float> func_;  ///< f, or all ones when f is identically zero
    std::vector<float> cdf_;   ///< n + 1 entries, cdf_[0] = 0, cdf_[n] = 1
    float min_ = 0, max_ = 1;
    float funcInt_ = 0;        ///< integral of the caller's f
    float sampleInt_ = 0;      ///< integral of func_ (pdf normaliser)
};

/// Piecewise-constant density on [0,1)^2 proportional to nu x nv non-negative values, stored
/// row-major f[v * nu + u] (an image: u = x to the right, v = y down). Samples the marginal in
/// v, then the conditional in u.
class PiecewiseConstant2D {
  public:
    PiecewiseConstant2D() = default;
    /// Throws std::invalid_argument if f.size() != nu * nv, nu or nv < 1, or an entry is
    /// negative or non-finite. An all-zero f gives the uniform distribution.
    PiecewiseConstant2D(std::span<const float> f, int nu, int nv);

    /// Maps (u0, u1) in [0,1)^2 to a point p in [0,1)^2 (u0 -> p[0] within the row chosen by u1);
    /// *pdf (optional) is the density wrt area; *offset (optional) the cell (iu, iv).
    std::array<float, 2> Sample(float u0, float u1, float *pdf = nullptr,
                                std::array<int, 2> *offset = nullptr) const;
    /// Density wrt area at p (0 outside [0,1)^2).
    float Pdf(std::array<float, 2> p) const;
    /// The (u0, u1) that Sample maps to p; nullopt outside [0,1]^2.
    std::optional<std::array<float, 2>> Invert(std::array<float, 2> p) const;
    /// Integral of f over [0,1]^2 (mean of f).
    float Integral() const { return marginal_.Integral(); }
    int Nu() const { return nu_; }
    int Nv() const { return nv_; }

  private:
    std::vector<PiecewiseConstant1D> conditional_;  ///< one per row v
    PiecewiseConstant1D marginal_;                   ///< over v, of the row integrals
    int nu_ = 0, nv_ = 0;
};

/// Chooses index i with probability w[i] / sum(w) (w non-negative; all-zero or empty -> -1).
/// *pmf (optional): that probability; *uRemapped (optional): u rescaled to [0,1) within the
/// chosen interval, reusable as a fresh uniform number.
int SampleDiscrete(std::span<const float> w, float u, float *pmf = nullptr,
                   float *uRemapped = nullptr);

// ---- disks (points in the unit disk; pdf wrt area = 1/pi) ----
/// Shirley-Chiu concentric map: low distortion, keeps stratification.
/// Orthonormal basis (s, t) completing the unit normal `n` as z (Duff et al. 2017).
inline void CoordinateFrame(Vec3f n, Vec3f *s, Vec3f *t) {
    float sign = std::copysign(1.f, n.z);
    float a = -1 / (sign + n.z), b = n.x * n.y * a;
    *s = Vec3f(1 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    *t = Vec3f(b, sign + n.y * n.y * a, -n.y);
}
/// `local` given in the frame of CoordinateFrame(n), in world coordinates.
inline Vec3f FrameToWorld(Vec3f local, Vec3f n) {
    Vec3f s, t;
    CoordinateFrame(n, &s, &t);
    return s * local.x + t * local.y + n * local.z;
}

std::array<float, 2> SampleUniformDiskConcentric(float u0, float u1);
/// Polar map r = sqrt(u0), phi = 2 pi u1.
std::array<float, 2> SampleUniformDiskPolar(float u0, float u1);
/// Inverse of SampleUniformDiskConcentric (p in the unit disk).
std::array<float, 2> InvertUniformDiskConcentric(std::array<float, 2> p);
inline constexpr float UniformDiskPdf() { return 0.318309886183790672f; }

// ---- spheres, hemispheres and cones (unit vectors; pdf per steradian) ----
/// z = 1 - 2 u0, phi = 2 pi u1.
Vec3f SampleUniformSphere(float u0, float u1);
inline constexpr float UniformSpherePdf() { return 0.0795774715459476679f; }  ///< 1 / (4 pi)
std::array<float, 2> InvertUniformSphere(Vec3f w);
/// z = u0 (z >= 0), phi = 2 pi u1.
Vec3f SampleUniformHemisphere(float u0, float u1);
inline constexpr float UniformHemispherePdf() { return 0.159154943091895336f; }  ///< 1/(2 pi)
/// Malley's method on the concentric disk: density cos(theta) / pi about +z.
Vec3f SampleCosineHemisphere(float u0, float u1);
/// cos(theta) / pi for cosTheta > 0, else 0.
inline float CosineHemispherePdf(float cosTheta) {
    return cosTheta > 0 ? cosTheta * 0.318309886183790672f : 0.f;
}
std::array<float, 2> InvertCosineHemisphere(Vec3f w);
/// Uniform over the cone of directions within acos(cosThetaMax) of +z (cosThetaMax in [-1,1)).
Vec3f SampleUniformCone(float u0, float u1, float cosThetaMax);
/// 1 / (2 pi (1 - cosThetaMax)).
float UniformConePdf(float cosThetaMax);

// ---- triangles ----
/// Uniform barycentrics (b0, b1, b2), b0 + b1 + b2 = 1, for a point b0 p0 + b1 p1 + b2 p2; the
/// pdf wrt area is 1 / triangleArea. Uses the low-distortion square-to-triangle map.
std::array<float, 3> SampleUniformTriangle(float u0, float u1);

// ---- stratification and low-discrepancy helpers ----
/// (index + jitter) / count: the jittered sample of stratum `index` of `count` on [0,1)
/// (jitter in [0,1); jitter = 0.5 gives stratum centres). Clamped below 1.
float Stratified1D(int index, int count, float jitter);
/// Stratum `index` of an nx x ny grid (x fastest), jittered by (ju, jv) in [0,1)^2.
std::array<float, 2> Stratified2D(int index, int nx, int ny, float ju, float jv);
/// Base-2 radical inverse (van der Corput) of i, in [0,1).
float RadicalInverse2(uint32_t i);
/// Point i of the n-point Hammersley set, ((i + 0.5) / n, RadicalInverse2(i)).
std::array<float, 2> Hammersley2D(uint32_t i, uint32_t n);

}  // namespace dms::pbrt

// Dipole diffusion profiles: construction, R_d evaluation (float fast path + accurate double
// path), closed-form totals, bounds and truncation radius (Jensen et al. 2001; d'Eon 2012).
#include <dms/diffusion/profile.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "diffusion/profile_fitted.h"
#include "diffusion/profile_footprint.h"

namespace dms {
namespace {

constexpr double kInvFourPi = 0.25 / std::numbers::pi;
/// Above this optical exponent sigma_tr * d_r the float path loses accuracy (exp's argument error
/// ~1e-7 x) and approaches float exp's denormal range (e^-87.3); those channels are evaluated in
/// double. R_d there is below e^-40 ~ 4e-18 of its peak, far outside any gather radius.
constexpr float kFloatMaxExponent = 40.f;
/// The float path is used only for r <= kFloatMaxRadiusInZr * z_r (keeps d^2 in float range).
constexpr float kFloatMaxRadiusInZr = 1e6f;
/// Float results below this are recomputed in double (intermediates near FLT_MIN lose digits).
constexpr float kFloatMinAccurate = 1e-30f;
/// Relative slack added to the bound of monotone profiles (float rounding of R_d).
constexpr float kBoundSlack = 2e-5f;

std::string ChannelError(const char *what, int c, double v, const char *req) {
    std::ostringstream s;
    s.precision(17);
    s << what << "[" << c << "] = " << v << " " << req;
    return s.str();
}

/// The smallest float >= v (v >= 0 finite).
float RoundUpToFloat(double v) {
    float f = float(v);
    if (double(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return f;
}

/// (1 - e^{-x})/x, accurate for small x, 1 at x = 0.
double OneMinusExpOverX(double x) { return x == 0 ? 1.0 : -std::expm1(-x) / x; }

struct DipoleConstants {
    detail::DipoleChannelD k;
    double total = 0;
};

/// Material constants of one channel, in double (Jensen et al. 2001; d'Eon 2012).
DipoleConstants MakeDipoleChannel(ProfileModel model, double sigma_a, double sigma_sp,
                                  const FresnelMoments &m, double fdr) {
    const double sigma_tp = sigma_a + sigma_sp;
    const double alphap = sigma_sp / sigma_tp;
    DipoleConstants out;
    detail::DipoleChannelD &k = out.k;
    k.zr = 1 / sigma_tp;
    double twoZb = 0;  // z_v - z_r = 4 A D
    if (model == ProfileModel::Dipole) {
        const double D = 1 / (3 * sigma_tp);
        const double A = (1 + fdr) / (1 - fdr);
        k.sigma_tr = std::sqrt(3 * sigma_a * sigma_tp);
        twoZb = 4 * A * D;
        k.kPhi = 0;
        k.kE = alphap * kInvFourPi;
    } else {
        const double D = (2 * sigma_a + sigma_sp) / (3 * sigma_tp * sigma_tp);
        const double A = (1 + m.threeC2) / (1 - m.twoC1);
        const double cPhi = (1 - m.twoC1) / 4, cE = (1 - m.threeC2) / 2;
        k.sigma_tr = std::sqrt(sigma_a / D);
        twoZb = 4 * A * D;
        k.kPhi = alphap * alphap * cPhi / D * kInvFourPi;
        k.kE = alphap * alphap * cE * kInvFourPi;
    }
    k.zv = k.zr + twoZb;
    k.zr2 = k.zr * k.zr;
    k.dz2 = twoZb * (k.zv + k.zr);  // z_v^2 - z_r^2 without cancellation
    // Totals: int 2 pi r R_d = 2 pi [kPhi e^{-s zr} (zv-zr) g(s (zv-zr)) + kE (e^{-s zr} + e^{-s
    // zv})] with g(x) = (1-e^{-x})/x; this is (alpha'/2)(e^{-s zr} + e^{-s zv}) for the dipole
    // and Hery's (alpha'^2/2)[C_phi/(D s)(...) + C_E(...)] for the better dipole.
    const double er = std::exp(-k.sigma_tr * k.zr), ev = std::exp(-k.sigma_tr * k.zv);
    out.total = 2 * std::numbers::pi *
                (k.kPhi * er * twoZb * OneMinusExpOverX(k.sigma_tr * twoZb) + k.kE * (er + ev));
    // Both totals are exactly 1 at alpha' = 1 and increase with alpha';
    // clamp the last-ulp rounding above 1.
    out.total = std::min(out.total, 1.0);
    return out;
}

detail::DipoleChannelF ToFloat(const detail::DipoleChannelD &k) {
    detail::DipoleChannelF f;
    f.zr = float(k.zr);
    f.zv = float(k.zv);
    f.zr2 = float(k.zr2);
    f.dz2 = float(k.dz2);
    f.sigma_tr = float(k.sigma_tr);
    f.kPhi = float(k.kPhi);
    f.kE = float(k.kE);
    f.floatSafe = k.zr >= 1e-6 && k.zr <= 1e6 && k.zv <= 1e8 && std::isfinite(f.kPhi) &&
                  std::isfinite(f.kE) && std::isfinite(f.dz2);
    return f;
}

/// The dipole kernel, cancellation-free: with d_v - d_r = dz2/(d_v + d_r),
/// e^{-s d_v}/d_v = (e^{-s d_r}/d_r)(1 + em) and the fluence difference
/// e^{-s d_r}/d_r - e^{-s d_v}/d_v = (e^{-s d_r}/d_r)(-em), em = expm1(ln(d_r/d_v) - s(d_v-d_r)).
template <typename T, typename K>
T DipoleKernel(const K &k, T r) {
    const T dr2 = r * r + T(k.zr2);
    const T dv2 = dr2 + T(k.dz2);
    const T dr = std::sqrt(dr2), dv = std::sqrt(dv2);
    const T s = T(k.sigma_tr);
    const T xr = s * dr;
    const T er = std::exp(-xr) / dr;
    if (er == T(0)) return T(0);
    const T a = T(-0.5) * std::log1p(T(k.dz2) / dr2) - s * (T(k.dz2) / (dv + dr));
    const T em = std::expm1(a);
    const T ev = er * (T(1) + em);
    const T fluence = er * -em;
    const T flux = T(k.zr) * (T(1) + xr) * (er / dr2) + T(k.zv) * (T(1) + s * dv) * (ev / dv2);
    const T v = T(k.kPhi) * fluence + T(k.kE) * flux;
    return v > T(0) ? v : T(0);
}

/// The float kernel: same value as DipoleKernel, cheaper. The log1p/expm1 of the cancellation-
/// free form are replaced by short series where their arguments are small (|q| <= 0.25 and
/// |a| <= 0.25, truncation < 3e-9 relative); for q > 0.25 (r < ~2 |z_v|) the difference
/// e_r - e_v is computed directly, where it is well conditioned (e_v/e_r <= 0.9). The classical
/// dipole (kPhi = 0) needs no difference at all.
float DipoleKernelFloat(const detail::DipoleChannelF &k, float dr2, float dr) {
    const float dv2 = dr2 + k.dz2;
    const float dv = std::sqrt(dv2);
    const float s = k.sigma_tr;
    const float xr = s * dr;
    const float er = std::exp(-xr) / dr;
    const float q = k.dz2 / dr2;
    float ev, fluence = 0;
    if (k.kPhi == 0 || q > 0.25f) {
        ev = std::exp(-s * dv) / dv;
        fluence = er - ev;
    } else {
        // ln(d_r/d_v) = -0.5 log1p(q) = -atanh(y), y = q/(2+q) <= 1/9
        const float y = q / (2 + q), y2 = y * y;
        const float lnRatio = -y * (1 + y2 * (1.f / 3 + y2 * (1.f / 5 + y2 * (1.f / 7 + y2 / 9))));
        const float a = lnRatio - s * (k.dz2 / (dv + dr));
        float em;
        if (a >= -0.25f) {
            em = a * (1 + a * (1.f / 2 + a * (1.f / 6 + a * (1.f / 24 +
                 a * (1.f / 120 + a * (1.f / 720 + a * (1.f / 5040)))))));
        } else {
            em = std::exp(a) - 1;
        }
        ev = er * (1 + em);
        fluence = er * -em;
    }
    const float flux = k.zr * (1 + xr) * (er / dr2) + k.zv * (1 + s * dv) * (ev / dv2);
    const float v = k.kPhi * fluence + k.kE * flux;
    return v > 0 ? v : 0;
}

/// The oriented dipole (profile.h, Kernel): real source at x_i - z_r n_i, virtual source at
/// x_i + z_v n_i, fluence at x_o, flux along n_o. d = x_o - x_i. Same form in float and double;
/// the fluence difference is taken directly (the planar kernel's cancellation-free form needs
/// both sources at one lateral distance).
template <typename T, typename K>
T OrientedDipoleKernel(const K &k, const T d[3], const T ni[3], const T no[3]) {
    const T zr = T(k.zr), zv = T(k.zv), s = T(k.sigma_tr);
    T r[3], v[3];
    for (int a = 0; a < 3; ++a) {
        r[a] = d[a] + zr * ni[a];  // x_o - x_r
        v[a] = d[a] - zv * ni[a];  // x_o - x_v
    }
    const T dr = std::max(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), zr);
    const T dv = std::max(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), zv);
    const T cr = r[0] * no[0] + r[1] * no[1] + r[2] * no[2];
    const T cv = v[0] * no[0] + v[1] * no[1] + v[2] * no[2];
    const T er = std::exp(-s * dr) / dr, ev = std::exp(-s * dv) / dv;
    const T fluence = er - ev;
    const T flux = cr * (T(1) + s * dr) * (er / (dr * dr)) - cv * (T(1) + s * dv) * (ev / (dv * dv));
    const T val = T(k.kPhi) * fluence + T(k.kE) * flux;
    return val > T(0) ? val : T(0);
}

/// The quadratic forms of a covariance S that the second-order terms need (KernelSpread):
/// a = d^T S d, b = n_i^T S d, c = n_i^T S n_i, e = n_o^T S d, f = n_o^T S n_i, t = tr S.
template <typename T>
struct SpreadForms {
    T a = 0, b = 0, c = 0, e = 0, f = 0, t = 0;
};

/// 1/2 tr(H S) of the unclamped oriented dipole (profile.h, KernelSpread), H its Hessian with
/// respect to d. With r = d + z_r n_i: r^T S r = a + z_r (2b + z_r c), r^T S n_o = e + z_r f;
/// with v = d - z_v n_i: v^T S v = a - z_v (2b - z_v c), v^T S n_o = e - z_v f. A source whose
/// distance is clamped (|r| <= z_r) is constant there: no term.
template <typename T, typename K>
T OrientedDipoleSecond(const K &k, const T d[3], const T ni[3], const T no[3], const SpreadForms<T> &m) {
    const T zr = T(k.zr), zv = T(k.zv), s = T(k.sigma_tr);
    T r[3], v[3];
    for (int a = 0; a < 3; ++a) {
        r[a] = d[a] + zr * ni[a];
        v[a] = d[a] - zv * ni[a];
    }
    const T lr = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    const T lv = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const T cr = r[0] * no[0] + r[1] * no[1] + r[2] * no[2];
    const T cv = v[0] * no[0] + v[1] * no[1] + v[2] * no[2];
    // f(x) = e^{-sx}/x, g(x) = (1 + sx) e^{-sx}/x^3; with e = e^{-s rho}/rho, x = s rho:
    // f'/rho = -e (1 + x)/rho^2, f'' = e (x^2 + 2x + 2)/rho^2, g' = -e (x^2 + 3x + 3)/rho^3,
    // g'' = e (x^3 + 5x^2 + 12x + 12)/rho^4.
    auto term = [&](T rho, T c, T sS, T sN) {
        const T x = s * rho, inv = T(1) / rho, inv2 = inv * inv;
        const T e = std::exp(-x) * inv;
        const T f1r = -e * (T(1) + x) * inv2;
        const T f2 = e * (x * x + T(2) * x + T(2)) * inv2;
        const T g1r = -e * (x * x + T(3) * x + T(3)) * inv2 * inv2;  // g'/rho
        const T g2 = e * (((x + T(5)) * x + T(12)) * x + T(12)) * inv2 * inv2;
        const T q = sS * inv2, rest = m.t - q;
        const T hf = f2 * q + f1r * rest;
        const T hg = T(2) * g1r * sN + c * (g2 * q + g1r * rest);
        return T(k.kPhi) * hf + T(k.kE) * hg;
    };
    T out = 0;
    if (lr > zr) out += term(lr, cr, m.a + zr * (T(2) * m.b + zr * m.c), m.e + zr * m.f);
    if (lv > zv) out -= term(lv, cv, m.a - zv * (T(2) * m.b - zv * m.c), m.e - zv * m.f);
    return T(0.5) * out;
}

/// 1/2 tr(H S) of the planar dipole R_d(|d|): R_d = Psi_r(D_r) + Psi_v(D_v), D = sqrt(rho^2 +
/// z^2), Psi_r = kPhi f + kE z_r g, Psi_v = -kPhi f + kE z_v g; R_d'/rho = sum Psi'(D)/D,
/// R_d'' = sum Psi''(D) rho^2/D^2 + Psi'(D) z^2/D^3; 1/2 (R_d'' q + (R_d'/rho)(t - q)),
/// q = u^T S u (u = d/rho).
template <typename T, typename K>
T PlanarDipoleSecond(const K &k, T rho, T q, T t) {
    const T s = T(k.sigma_tr);
    T r1 = 0, r2 = 0;
    auto src = [&](T z, T wf, T wg) {
        const T D = std::sqrt(rho * rho + z * z);
        const T x = s * D, inv = T(1) / D, inv2 = inv * inv;
        const T e = std::exp(-x) * inv;
        const T f1 = -e * (T(1) + x) * inv;
        const T f2 = e * (x * x + T(2) * x + T(2)) * inv2;
        const T g1 = -e * (x * x + T(3) * x + T(3)) * inv2 * inv;
        const T g2 = e * (((x + T(5)) * x + T(12)) * x + T(12)) * inv2 * inv2;
        const T p1 = wf * f1 + wg * g1, p2 = wf * f2 + wg * g2;
        r1 += p1 * inv;
        r2 += p2 * rho * rho * inv2 + p1 * z * z * inv2 * inv;
    };
    src(T(k.zr), T(k.kPhi), T(k.kE) * T(k.zr));
    src(T(k.zv), -T(k.kPhi), T(k.kE) * T(k.zv));
    return T(0.5) * (r2 * q + r1 * (t - q));
}

#if defined(__SSE2__)
/// e^{-x} in four float lanes for x in [0, 87] (x > 87 or NaN: e^-87; x < 0: 1; callers use
/// lanes with x <= ~60 only): Cody-Waite reduction x = n ln 2 + r, |r| <= ln 2 / 2, and Cephes'
/// degree-7 polynomial for e^r, within 1 ulp of the exact value (checked over [0, 87]).
inline __m128 ExpNegPs(__m128 x) {
    const __m128 zero = _mm_setzero_ps();
    x = _mm_max_ps(_mm_min_ps(x, _mm_set1_ps(87.f)), zero);  // NaN -> 87 (minps returns its 2nd operand)
    const __m128 t = _mm_sub_ps(zero, x);
    const __m128 magic = _mm_set1_ps(12582912.f);  // 1.5 * 2^23: round to nearest
    const __m128 n = _mm_sub_ps(_mm_add_ps(_mm_mul_ps(t, _mm_set1_ps(1.44269504088896341f)), magic), magic);
    const __m128 r = _mm_add_ps(_mm_sub_ps(t, _mm_mul_ps(n, _mm_set1_ps(0.693359375f))),
                                _mm_mul_ps(n, _mm_set1_ps(2.12194440e-4f)));
    __m128 p = _mm_set1_ps(1.9875691500e-4f);
    p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.3981999507e-3f));
    p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(8.3334519073e-3f));
    p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(4.1665795894e-2f));
    p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.6666665459e-1f));
    p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(5.0000001201e-1f));
    p = _mm_add_ps(_mm_add_ps(_mm_mul_ps(p, _mm_mul_ps(r, r)), r), _mm_set1_ps(1.f));
    // 2^n, n in [-126, 0]
    const __m128i e = _mm_slli_epi32(_mm_add_epi32(_mm_cvttps_epi32(n), _mm_set1_epi32(127)), 23);
    return _mm_mul_ps(p, _mm_castsi128_ps(e));
}

/// OrientedDipoleKernel<float> of the three channels at once, SSE lanes 0-2 (lane 3 repeats
/// lane 2): the same operations in the same order, but for the exponentials (ExpNegPs).
inline void OrientedDipoleKernel3(const std::array<detail::DipoleChannelF, 3> &k, Vec3f d, Vec3f ni, Vec3f no,
                                  float out[4]) {
    auto lanes = [&](float detail::DipoleChannelF::*m) { return _mm_setr_ps(k[0].*m, k[1].*m, k[2].*m, k[2].*m); };
    const __m128 zr = lanes(&detail::DipoleChannelF::zr), zv = lanes(&detail::DipoleChannelF::zv);
    const __m128 s = lanes(&detail::DipoleChannelF::sigma_tr);
    const __m128 kPhi = lanes(&detail::DipoleChannelF::kPhi), kE = lanes(&detail::DipoleChannelF::kE);
    const __m128 dx = _mm_set1_ps(d.x), dy = _mm_set1_ps(d.y), dz = _mm_set1_ps(d.z);
    const __m128 nx = _mm_set1_ps(ni.x), ny = _mm_set1_ps(ni.y), nz = _mm_set1_ps(ni.z);
    const __m128 ox = _mm_set1_ps(no.x), oy = _mm_set1_ps(no.y), oz = _mm_set1_ps(no.z);
    // x_o - x_r and x_o - x_v
    const __m128 rx = _mm_add_ps(dx, _mm_mul_ps(zr, nx)), ry = _mm_add_ps(dy, _mm_mul_ps(zr, ny)),
                 rz = _mm_add_ps(dz, _mm_mul_ps(zr, nz));
    const __m128 vx = _mm_sub_ps(dx, _mm_mul_ps(zv, nx)), vy = _mm_sub_ps(dy, _mm_mul_ps(zv, ny)),
                 vz = _mm_sub_ps(dz, _mm_mul_ps(zv, nz));
    const __m128 lr = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(rx, rx), _mm_mul_ps(ry, ry)), _mm_mul_ps(rz, rz)));
    const __m128 lv = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(vx, vx), _mm_mul_ps(vy, vy)), _mm_mul_ps(vz, vz)));
    const __m128 dr = _mm_max_ps(lr, zr), dv = _mm_max_ps(lv, zv);
    const __m128 cr = _mm_add_ps(_mm_add_ps(_mm_mul_ps(rx, ox), _mm_mul_ps(ry, oy)), _mm_mul_ps(rz, oz));
    const __m128 cv = _mm_add_ps(_mm_add_ps(_mm_mul_ps(vx, ox), _mm_mul_ps(vy, oy)), _mm_mul_ps(vz, oz));
    const __m128 sdr = _mm_mul_ps(s, dr), sdv = _mm_mul_ps(s, dv);
    const __m128 er = _mm_div_ps(ExpNegPs(sdr), dr), ev = _mm_div_ps(ExpNegPs(sdv), dv);
    const __m128 one = _mm_set1_ps(1.f);
    const __m128 fluence = _mm_sub_ps(er, ev);
    const __m128 flux = _mm_sub_ps(_mm_mul_ps(_mm_mul_ps(cr, _mm_add_ps(one, sdr)), _mm_div_ps(er, _mm_mul_ps(dr, dr))),
                                   _mm_mul_ps(_mm_mul_ps(cv, _mm_add_ps(one, sdv)), _mm_div_ps(ev, _mm_mul_ps(dv, dv))));
    const __m128 val = _mm_add_ps(_mm_mul_ps(kPhi, fluence), _mm_mul_ps(kE, flux));
    _mm_storeu_ps(out, _mm_max_ps(val, _mm_setzero_ps()));  // NaN -> 0, as the scalar clamp
}

/// OrientedDipoleKernel3 without the clamp (raw[c]) and, per lane, OrientedDipoleSecond<float>
/// (corr[c]) from the same distances and exponentials.
inline void OrientedDipoleKernelSpread3(const std::array<detail::DipoleChannelF, 3> &k, Vec3f d, Vec3f ni,
                                        Vec3f no, const SpreadForms<float> &m, float raw[4], float corr[4]) {
    auto lanes = [&](float detail::DipoleChannelF::*f) { return _mm_setr_ps(k[0].*f, k[1].*f, k[2].*f, k[2].*f); };
    const __m128 zr = lanes(&detail::DipoleChannelF::zr), zv = lanes(&detail::DipoleChannelF::zv);
    const __m128 s = lanes(&detail::DipoleChannelF::sigma_tr);
    const __m128 kPhi = lanes(&detail::DipoleChannelF::kPhi), kE = lanes(&detail::DipoleChannelF::kE);
    const __m128 dx = _mm_set1_ps(d.x), dy = _mm_set1_ps(d.y), dz = _mm_set1_ps(d.z);
    const __m128 nx = _mm_set1_ps(ni.x), ny = _mm_set1_ps(ni.y), nz = _mm_set1_ps(ni.z);
    const __m128 ox = _mm_set1_ps(no.x), oy = _mm_set1_ps(no.y), oz = _mm_set1_ps(no.z);
    const __m128 rx = _mm_add_ps(dx, _mm_mul_ps(zr, nx)), ry = _mm_add_ps(dy, _mm_mul_ps(zr, ny)),
                 rz = _mm_add_ps(dz, _mm_mul_ps(zr, nz));
    const __m128 vx = _mm_sub_ps(dx, _mm_mul_ps(zv, nx)), vy = _mm_sub_ps(dy, _mm_mul_ps(zv, ny)),
                 vz = _mm_sub_ps(dz, _mm_mul_ps(zv, nz));
    const __m128 lr = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(rx, rx), _mm_mul_ps(ry, ry)), _mm_mul_ps(rz, rz)));
    const __m128 lv = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(vx, vx), _mm_mul_ps(vy, vy)), _mm_mul_ps(vz, vz)));
    const __m128 dr = _mm_max_ps(lr, zr), dv = _mm_max_ps(lv, zv);
    const __m128 cr = _mm_add_ps(_mm_add_ps(_mm_mul_ps(rx, ox), _mm_mul_ps(ry, oy)), _mm_mul_ps(rz, oz));
    const __m128 cv = _mm_add_ps(_mm_add_ps(_mm_mul_ps(vx, ox), _mm_mul_ps(vy, oy)), _mm_mul_ps(vz, oz));
    const __m128 sdr = _mm_mul_ps(s, dr), sdv = _mm_mul_ps(s, dv);
    const __m128 er = _mm_div_ps(ExpNegPs(sdr), dr), ev = _mm_div_ps(ExpNegPs(sdv), dv);
    const __m128 one = _mm_set1_ps(1.f);
    const __m128 fluence = _mm_sub_ps(er, ev);
    const __m128 flux = _mm_sub_ps(_mm_mul_ps(_mm_mul_ps(cr, _mm_add_ps(one, sdr)), _mm_div_ps(er, _mm_mul_ps(dr, dr))),
                                   _mm_mul_ps(_mm_mul_ps(cv, _mm_add_ps(one, sdv)), _mm_div_ps(ev, _mm_mul_ps(dv, dv))));
    _mm_storeu_ps(raw, _mm_add_ps(_mm_mul_ps(kPhi, fluence), _mm_mul_ps(kE, flux)));
    // The second-order term (OrientedDipoleSecond): per source, with e, x, rho as above.
    const __m128 two = _mm_set1_ps(2.f), three = _mm_set1_ps(3.f), five = _mm_set1_ps(5.f),
                 twelve = _mm_set1_ps(12.f);
    const __m128 ma = _mm_set1_ps(m.a), mb2 = _mm_set1_ps(2 * m.b), mc = _mm_set1_ps(m.c), me = _mm_set1_ps(m.e),
                 mf = _mm_set1_ps(m.f), mt = _mm_set1_ps(m.t);
    auto term = [&](__m128 rho, __m128 x, __m128 e, __m128 c, __m128 sS, __m128 sN) {
        const __m128 inv = _mm_div_ps(one, rho), inv2 = _mm_mul_ps(inv, inv), inv4 = _mm_mul_ps(inv2, inv2);
        const __m128 f1r = _mm_mul_ps(_mm_mul_ps(e, _mm_add_ps(one, x)), inv2);  // -(f'/rho)
        const __m128 x2 = _mm_mul_ps(x, x);
        const __m128 f2 = _mm_mul_ps(_mm_mul_ps(e, _mm_add_ps(_mm_add_ps(x2, _mm_mul_ps(two, x)), two)), inv2);
        const __m128 g1r = _mm_mul_ps(_mm_mul_ps(e, _mm_add_ps(_mm_add_ps(x2, _mm_mul_ps(three, x)), three)), inv4);  // -(g'/rho)
        const __m128 g2 = _mm_mul_ps(
            _mm_mul_ps(e, _mm_add_ps(_mm_mul_ps(_mm_add_ps(_mm_mul_ps(_mm_add_ps(x, five), x), twelve), x), twelve)), inv4);
        const __m128 q = _mm_mul_ps(sS, inv2), rest = _mm_sub_ps(mt, q);
        const __m128 hf = _mm_sub_ps(_mm_mul_ps(f2, q), _mm_mul_ps(f1r, rest));
        const __m128 hg = _mm_sub_ps(_mm_mul_ps(c, _mm_sub_ps(_mm_mul_ps(g2, q), _mm_mul_ps(g1r, rest))),
                                     _mm_mul_ps(_mm_mul_ps(two, g1r), sN));
        return _mm_add_ps(_mm_mul_ps(kPhi, hf), _mm_mul_ps(kE, hg));
    };
    const __m128 sr = _mm_add_ps(ma, _mm_mul_ps(zr, _mm_add_ps(mb2, _mm_mul_ps(zr, mc))));
    const __m128 nr = _mm_add_ps(me, _mm_mul_ps(zr, mf));
    const __m128 sv = _mm_sub_ps(ma, _mm_mul_ps(zv, _mm_sub_ps(mb2, _mm_mul_ps(zv, mc))));
    const __m128 nv = _mm_sub_ps(me, _mm_mul_ps(zv, mf));
    const __m128 tr = _mm_and_ps(_mm_cmpgt_ps(lr, zr), term(dr, sdr, er, cr, sr, nr));
    const __m128 tv = _mm_and_ps(_mm_cmpgt_ps(lv, zv), term(dv, sdv, ev, cv, sv, nv));
    _mm_storeu_ps(corr, _mm_mul_ps(_mm_set1_ps(0.5f), _mm_sub_ps(tr, tv)));
}
#else
inline void OrientedDipoleKernel3(const std::array<detail::DipoleChannelF, 3> &k, Vec3f d, Vec3f ni, Vec3f no,
                                  float out[4]) {
    const float df[3] = {d.x, d.y, d.z}, nif[3] = {ni.x, ni.y, ni.z}, nof[3] = {no.x, no.y, no.z};
    for (int c = 0; c < 3; ++c) out[c] = OrientedDipoleKernel<float>(k[c], df, nif, nof);
    out[3] = out[2];
}
inline void OrientedDipoleKernelSpread3(const std::array<detail::DipoleChannelF, 3> &k, Vec3f d, Vec3f ni,
                                        Vec3f no, const SpreadForms<float> &m, float raw[4], float corr[4]) {
    // The unclamped value: the clamp's input (a value the clamp zeroes counts as 0 here, so the
    // corrected estimate is max(0, corr) there; the SSE path keeps the negative raw value).
    const float df[3] = {d.x, d.y, d.z}, nif[3] = {ni.x, ni.y, ni.z}, nof[3] = {no.x, no.y, no.z};
    for (int c = 0; c < 3; ++c) {
        raw[c] = OrientedDipoleKernel<float>(k[c], df, nif, nof);
        corr[c] = OrientedDipoleSecond<float>(k[c], df, nif, nof, m);
    }
    raw[3] = raw[2];
    corr[3] = corr[2];
}
#endif

void CheckCoefficients(const MediumCoefficientsDouble &c, const char *who) {
    std::string why;
    if (!c.IsValid(&why)) throw std::invalid_argument(std::string(who) + ": " + why);
}

}  // namespace

bool MediumCoefficientsDouble::IsValid(std::string *why) const {
    auto fail = [&](std::string msg) {
        if (why) *why = std::move(msg);
        return false;
    };
    for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(sigma_a[c]) || sigma_a[c] < 0)
            return fail(ChannelError("sigma_a", c, sigma_a[c], "must be finite and >= 0"));
        if (!std::isfinite(sigma_s_prime[c]) || sigma_s_prime[c] < 0)
            return fail(ChannelError("sigma_s_prime", c, sigma_s_prime[c],
                                     "must be finite and >= 0"));
        const double st = sigma_a[c] + sigma_s_prime[c];
        if (!(st >= 1e-30 && st <= 1e30))
            return fail(ChannelError("sigma_t' = sigma_a + sigma_s_prime", c, st,
                                     "must be in [1e-30, 1e30]"));
    }
    if (!std::isfinite(eta) || !(eta > 0)) {
        std::ostringstream s;
        s << "eta = " << eta << " must be finite and > 0";
        return fail(s.str());
    }
    return true;
}

bool MediumCoefficients::IsValid(std::string *why) const {
    MediumCoefficientsDouble d;
    for (int c = 0; c < 3; ++c) {
        d.sigma_a[c] = sigma_a[c];
        d.sigma_s_prime[c] = sigma_s_prime[c];
    }
    d.eta = eta;
    return d.IsValid(why);
}

DiffusionProfile DiffusionProfile::Create(ProfileModel model, const MediumCoefficients &c,
                                          MomentsMode moments) {
    MediumCoefficientsDouble d;
    for (int i = 0; i < 3; ++i) {
        d.sigma_a[i] = c.sigma_a[i];
        d.sigma_s_prime[i] = c.sigma_s_prime[i];
    }
    d.eta = c.eta;
    return Create(model, d, moments);
}

DiffusionProfile DiffusionProfile::Create(ProfileModel model, const MediumCoefficientsDouble &c,
                                          MomentsMode moments) {
    const char *who = "DiffusionProfile::Create";
    if (model != ProfileModel::Dipole && model != ProfileModel::BetterDipole)
        throw std::invalid_argument(std::string(who) +
                                    ": model must be Dipole or BetterDipole (use FromFitted)");
    CheckCoefficients(c, who);
    const FresnelMoments m = ComputeFresnelMoments(c.eta, moments);
    // Classical dipole: F_dr = 2C1 exactly, or Jensen's fit.
    const double fdr = moments == MomentsMode::Exact ? m.twoC1 : JensenFdr(c.eta);
    if (model == ProfileModel::Dipole && !(fdr < 1 && fdr > -1)) {
        std::ostringstream s;
        s << who << ": diffuse Fresnel reflectance F_dr(" << c.eta << ") = " << fdr
          << " is outside (-1, 1) (Jensen's fit is invalid there; use exact moments)";
        throw std::invalid_argument(s.str());
    }
    if (model == ProfileModel::BetterDipole &&
        !(m.twoC1 < 1 && m.threeC2 <= 1 && m.threeC2 > -1 && m.twoC1 > -1)) {
        std::ostringstream s;
        s << who << ": Fresnel moments at eta = " << c.eta << " (2C1 = " << m.twoC1
          << ", 3C2 = " << m.threeC2
          << ") give an invalid boundary condition (the d'Eon-Irving fits diverge above eta ~ "
             "2.5; use exact moments)";
        throw std::invalid_argument(s.str());
    }
    DiffusionProfile p;
    p.model = model;
    p.moments = moments;
    p.eta = float(c.eta);
    for (int i = 0; i < 3; ++i) {
        DipoleConstants k = MakeDipoleChannel(model, c.sigma_a[i], c.sigma_s_prime[i], m, fdr);
        p.dipoleD[i] = k.k;
        p.dipoleF[i] = ToFloat(k.k);
        p.totalD[i] = k.total;
        p.total[i] = float(k.total);
        p.mfp[i] = float(k.k.zr);
        p.dmfp[i] = k.k.sigma_tr > 0 ? float(1 / k.k.sigma_tr)
                                     : std::numeric_limits<float>::infinity();
    }
    double norm = 1 - ComputeFresnelMoments(1 / c.eta, moments).twoC1;
    if (!(norm > 0 && norm <= 1))
        norm = 1 - ComputeFresnelMoments(1 / c.eta, MomentsMode::Exact).twoC1;
    p.exitNorm = float(norm);
    for (int i = 0; i < 3; ++i) {
        p.scattering.sigma_a[i] = float(c.sigma_a[i]);
        p.scattering.sigma_s[i] = float(c.sigma_s_prime[i]);
    }
    p.scattering.g = 0;
    p.hasScattering = p.scattering.IsValid(nullptr);
    return p;
}

bool ScatteringCoefficients::IsValid(std::string *why) const {
    auto fail = [&](const char *m) {
        if (why) *why = m;
        return false;
    };
    if (!IsFinite(sigma_a) || !IsFinite(sigma_s) || !std::isfinite(g))
        return fail("ScatteringCoefficients: values must be finite");
    for (int c = 0; c < 3; ++c) {
        if (!(sigma_a[c] >= 0) || !(sigma_s[c] >= 0))
            return fail("ScatteringCoefficients: sigma_a and sigma_s must be >= 0");
        if (!(sigma_a[c] + sigma_s[c] > 0))
            return fail("ScatteringCoefficients: sigma_t must be > 0 in every channel");
    }
    if (!(g > -1 && g < 1)) return fail("ScatteringCoefficients: g must be in (-1, 1)");
    return true;
}

DiffusionProfile DiffusionProfile::WithScattering(const ScatteringCoefficients &c) const {
    std::string why;
    if (!c.IsValid(&why)) throw std::invalid_argument("DiffusionProfile::WithScattering: " + why);
    DiffusionProfile p = *this;
    p.scattering = c;
    p.hasScattering = true;
    return p;
}

DiffusionProfile DiffusionProfile::WithoutScattering() const {
    DiffusionProfile p = *this;
    p.scattering = ScatteringCoefficients{};
    p.hasScattering = false;
    return p;
}

DiffusionProfile DiffusionProfile::FromFitted(const FittedProfileParams &params) {
    std::string why;
    if (!params.IsValid(&why))
        throw std::invalid_argument("DiffusionProfile::FromFitted: " + why);
    DiffusionProfile p;
    p.model = ProfileModel::Fitted;
    p.moments = MomentsMode::Exact;
    p.eta = params.eta;
    auto data = std::make_shared<detail::FittedData>(detail::MakeFittedData(params));
    for (int i = 0; i < 3; ++i) {
        p.totalD[i] = data->ch[i].total;
        p.total[i] = float(data->ch[i].total);
        p.mfp[i] = params.meanFreePath[i];
        p.dmfp[i] = float(data->ch[i].tailLength);
    }
    p.exitNorm = float(1 - ComputeFresnelMoments(1 / double(params.eta), MomentsMode::Exact).twoC1);
    p.fitted = std::move(data);
    return p;
}

double DiffusionProfile::RdChannelDouble(int c, double r) const {
    r = std::abs(r);
    if (!(r < std::numeric_limits<double>::infinity())) return 0;  // NaN or inf
    if (footprint && r < footprint->switchDistance) return detail::FootprintRdDouble(*footprint, c, r);
    return PointRdChannelDouble(c, r);
}

double DiffusionProfile::PointRdChannelDouble(int c, double r) const {
    if (fitted) return detail::FittedRdDouble(*fitted, c, r);
    const detail::DipoleChannelD &k = dipoleD[c];
    if (k.kPhi == 0 && k.kE == 0) return 0;
    if (!std::isfinite(r * r + k.zr2)) return 0;  // true value < 1e-300
    return DipoleKernel<double>(k, r);
}

float DiffusionProfile::RdChannelFloat(int c, float r) const {
    const detail::DipoleChannelF &k = dipoleF[c];
    if (k.floatSafe && r <= kFloatMaxRadiusInZr * k.zr) {
        const float dr2 = r * r + k.zr2;
        const float dr = std::sqrt(dr2);
        if (k.sigma_tr * dr <= kFloatMaxExponent) {
            const float v = DipoleKernelFloat(k, dr2, dr);
            // Near FLT_MIN the float intermediates lose digits (denormals): redo in double.
            if (v >= kFloatMinAccurate) return v;
        }
    }
    return float(PointRdChannelDouble(c, r));  // fallback: large exponent / extreme scales
}

RGB DiffusionProfile::Rd(float r) const {
    r = std::abs(r);
    if (!(r < std::numeric_limits<float>::infinity())) return RGB(0.f);
    if (footprint && r < footprint->switchF)
        return {detail::FootprintRdFloat(*footprint, 0, r), detail::FootprintRdFloat(*footprint, 1, r),
                detail::FootprintRdFloat(*footprint, 2, r)};
    if (fitted)
        return {detail::FittedRdFloat(*fitted, 0, r), detail::FittedRdFloat(*fitted, 1, r),
                detail::FittedRdFloat(*fitted, 2, r)};
    return {RdChannelFloat(0, r), RdChannelFloat(1, r), RdChannelFloat(2, r)};
}

std::array<double, 3> DiffusionProfile::RdDouble(double r) const {
    return {RdChannelDouble(0, r), RdChannelDouble(1, r), RdChannelDouble(2, r)};
}

double DiffusionProfile::UpperBoundChannel(int c, double d) const {
    d = std::abs(d);
    if (std::isnan(d)) d = 0;
    // Footprint below the switch: the largest table entry at or beyond d's interval, or the
    // point bound at the switch (FootprintData::boundD); the slack covers the rounding of the
    // linear interpolation, which stays between its two entries.
    if (footprint && d < footprint->switchDistance)
        return footprint->boundD[c][detail::FootprintIndex(*footprint, d)] * (1 + 1e-12);
    if (fitted) return detail::FittedUpperBound(*fitted, c, d);
    return PointRdChannelDouble(c, d);  // the dipoles are non-increasing in r
}

RGB DiffusionProfile::RdUpperBound(float d) const {
    d = std::abs(d);
    if (std::isnan(d)) d = 0;
    if (footprint && d < footprint->switchF) {
        // As UpperBoundChannel, in float: FootprintRdFloat interpolates between the entries i and
        // i + 1 of the index it computes here, and stays within (1 + 2^-23) of the larger one.
        const size_t i = detail::FootprintIndex(*footprint, d);
        RGB b;
        for (int c = 0; c < 3; ++c) b[c] = footprint->boundF[c][i] * (1 + kBoundSlack);
        return b;
    }
    RGB b;
    if (fitted) {
        for (int c = 0; c < 3; ++c)
            b[c] = float(detail::FittedUpperBound(*fitted, c, d)) * (1 + kBoundSlack);
    } else {
        b = RGB(RdChannelFloat(0, d), RdChannelFloat(1, d), RdChannelFloat(2, d)) * (1 + kBoundSlack);
    }
    // Below FLT_MIN float rounding (or underflow to 0) could fall under the true value: round the
    // double bound up to the next float instead.
    for (int c = 0; c < 3; ++c)
        if (b[c] < std::numeric_limits<float>::min())
            b[c] = RoundUpToFloat(fitted ? detail::FittedUpperBound(*fitted, c, d)
                                         : PointRdChannelDouble(c, d));
    return b;
}

RGB DiffusionProfile::Kernel(Vec3f d, Vec3f ni, Vec3f no) const {
    if (geometry == KernelGeometry::Planar || fitted) return Rd(Length(d));
    const float nif[3] = {ni.x, ni.y, ni.z}, nof[3] = {no.x, no.y, no.z};
    RGB out;
    const float len = Length(d);
    if (!(len < std::numeric_limits<float>::infinity()) || !std::isfinite(nif[0] + nif[1] + nif[2]) ||
        !std::isfinite(nof[0] + nof[1] + nof[2]))
        return out;
    // The float path of all three channels at once; a channel it does not suit is redone below.
    float lanes[4];
    OrientedDipoleKernel3(dipoleF, d, ni, no, lanes);
    for (int c = 0; c < 3; ++c) {
        const detail::DipoleChannelF &k = dipoleF[c];
        if (k.kPhi == 0 && k.kE == 0) continue;
        // Float where the planar kernel would use float (d_r >= |d| - z_r bounds the exponent).
        if (k.floatSafe && len <= kFloatMaxRadiusInZr * k.zr && k.sigma_tr * (len - k.zr) <= kFloatMaxExponent) {
            const float v = lanes[c];
            if (v >= kFloatMinAccurate || v == 0) {
                out[c] = v;
                continue;
            }
        }
        const double dd[3] = {d.x, d.y, d.z}, nid[3] = {ni.x, ni.y, ni.z}, nod[3] = {no.x, no.y, no.z};
        out[c] = float(OrientedDipoleKernel<double>(dipoleD[c], dd, nid, nod));
    }
    // Within the footprint's switch distance: the footprint-averaged R_d plus the oriented
    // correction of the point kernel (K_oriented - R_d,point), 0 on a plane.
    if (footprint && len < footprint->switchF) {
        const RGB fp = Rd(len);
        for (int c = 0; c < 3; ++c) out[c] = std::max(0.f, fp[c] + out[c] - RdChannelFloat(c, len));
    }
    return out;
}

std::array<double, 3> DiffusionProfile::KernelDouble(const std::array<double, 3> &d,
                                                     const std::array<double, 3> &ni,
                                                     const std::array<double, 3> &no) const {
    if (geometry == KernelGeometry::Planar || fitted)
        return RdDouble(std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    std::array<double, 3> out{};
    for (double x : d)
        if (!std::isfinite(x)) return out;
    for (int c = 0; c < 3; ++c)
        out[c] = OrientedDipoleKernel<double>(dipoleD[c], d.data(), ni.data(), no.data());
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (footprint && len < footprint->switchDistance)
        for (int c = 0; c < 3; ++c)
            out[c] = std::max(0.0, RdChannelDouble(c, len) + out[c] - PointRdChannelDouble(c, len));
    return out;
}

namespace {
/// KernelSpread expands only clusters whose rms radius sqrt(tr S) is at most half the distance:
/// nearer, the series of the kernel's 1/rho factors does not converge (a near cluster's
/// correction would grow as tr S / rho^3), and the first-order value is kept.
constexpr float kSpreadSeparation = 4;

template <typename T, typename V>
SpreadForms<T> FormsOf(const V &d, const V &ni, const V &no, const T cov[6]) {
    // cov = xx, xy, xz, yy, yz, zz
    auto mul = [&](const V &a, T out[3]) {
        out[0] = cov[0] * a[0] + cov[1] * a[1] + cov[2] * a[2];
        out[1] = cov[1] * a[0] + cov[3] * a[1] + cov[4] * a[2];
        out[2] = cov[2] * a[0] + cov[4] * a[1] + cov[5] * a[2];
    };
    auto dot = [](const V &a, const T b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    T sd[3], sn[3];
    mul(d, sd);
    mul(ni, sn);
    SpreadForms<T> m;
    m.a = dot(d, sd);
    m.b = dot(ni, sd);
    m.c = dot(ni, sn);
    m.e = dot(no, sd);
    m.f = dot(no, sn);
    m.t = cov[0] + cov[3] + cov[5];
    return m;
}
}  // namespace

RGB DiffusionProfile::KernelSpread(Vec3f d, Vec3f ni, Vec3f no, const SymMat3f &cov) const {
    const float len = Length(d);
    const float cv[6] = {cov.xx, cov.xy, cov.xz, cov.yy, cov.yz, cov.zz};
    if (fitted || (footprint && len < footprint->switchF) || !(len < std::numeric_limits<float>::infinity()) ||
        !std::isfinite(cv[0] + cv[1] + cv[2] + cv[3] + cv[4] + cv[5]) ||
        (cv[0] == 0 && cv[1] == 0 && cv[2] == 0 && cv[3] == 0 && cv[4] == 0 && cv[5] == 0))
        return Kernel(d, ni, no);
    const float df[3] = {d.x, d.y, d.z}, nif[3] = {ni.x, ni.y, ni.z}, nof[3] = {no.x, no.y, no.z};
    if (!std::isfinite(nif[0] + nif[1] + nif[2]) || !std::isfinite(nof[0] + nof[1] + nof[2])) return RGB();
    const SpreadForms<float> m = FormsOf<float>(df, nif, nof, cv);
    if (!(kSpreadSeparation * m.t <= len * len)) return Kernel(d, ni, no);
    RGB out;
    if (geometry == KernelGeometry::Planar) {
        const RGB v = Rd(len);
        const float q = len > 0 ? m.a / (len * len) : 0.f;
        for (int c = 0; c < 3; ++c) {
            const detail::DipoleChannelF &k = dipoleF[c];
            const bool fl = k.floatSafe && len <= kFloatMaxRadiusInZr * k.zr && k.sigma_tr * len <= kFloatMaxExponent &&
                            v[c] >= kFloatMinAccurate;
            out[c] = fl ? std::max(0.f, v[c] + PlanarDipoleSecond<float>(k, len, q, m.t)) : v[c];
        }
        return out;
    }
    float raw[4], corr[4];
    OrientedDipoleKernelSpread3(dipoleF, d, ni, no, m, raw, corr);
    bool redo = false;
    for (int c = 0; c < 3; ++c) {
        const detail::DipoleChannelF &k = dipoleF[c];
        if (k.kPhi == 0 && k.kE == 0) continue;
        // The float path where Kernel uses it, with the correction; else Kernel's value alone.
        if (k.floatSafe && len <= kFloatMaxRadiusInZr * k.zr && k.sigma_tr * (len - k.zr) <= kFloatMaxExponent) {
            const float v = raw[c] > 0 ? raw[c] : 0.f;
            if ((v >= kFloatMinAccurate || v == 0) && std::isfinite(corr[c])) {
                out[c] = std::max(0.f, raw[c] + corr[c]);
                continue;
            }
        }
        redo = true;
    }
    if (redo) {
        const RGB k = Kernel(d, ni, no);
        for (int c = 0; c < 3; ++c) {
            const detail::DipoleChannelF &ch = dipoleF[c];
            if (ch.kPhi == 0 && ch.kE == 0) continue;
            const float v = raw[c] > 0 ? raw[c] : 0.f;
            if (!(ch.floatSafe && len <= kFloatMaxRadiusInZr * ch.zr && ch.sigma_tr * (len - ch.zr) <= kFloatMaxExponent &&
                  (v >= kFloatMinAccurate || v == 0) && std::isfinite(corr[c])))
                out[c] = k[c];
        }
    }
    return out;
}

std::array<double, 3> DiffusionProfile::KernelSecondOrderDouble(const std::array<double, 3> &d,
                                                                const std::array<double, 3> &ni,
                                                                const std::array<double, 3> &no,
                                                                const std::array<double, 6> &cov) const {
    std::array<double, 3> out{};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (fitted || (footprint && len < footprint->switchDistance) || !std::isfinite(len)) return out;
    const SpreadForms<double> m = FormsOf<double>(d, ni, no, cov.data());
    if (!(double(kSpreadSeparation) * m.t <= len * len)) return out;
    for (int c = 0; c < 3; ++c) {
        const detail::DipoleChannelD &k = dipoleD[c];
        if (k.kPhi == 0 && k.kE == 0) continue;
        out[c] = geometry == KernelGeometry::Planar
                     ? PlanarDipoleSecond<double>(k, len, len > 0 ? m.a / (len * len) : 0.0, m.t)
                     : OrientedDipoleSecond<double>(k, d.data(), ni.data(), no.data(), m);
    }
    return out;
}

double DiffusionProfile::OrientedBoundChannel(int c, double dist) const {
    const detail::DipoleChannelD &k = dipoleD[c];
    if (k.kPhi == 0 && k.kE == 0) return 0;
    const double s = k.sigma_tr;
    const double a = std::max(k.zr, dist - k.zr), b = std::max(k.zv, dist - k.zv);
    const double ea = std::exp(-s * a), eb = std::exp(-s * b);
    return k.kPhi * ea / a + k.kE * ((1 + s * a) * ea / (a * a) + (1 + s * b) * eb / (b * b));
}

RGB DiffusionProfile::KernelUpperBound(float dist) const {
    if (geometry == KernelGeometry::Planar || fitted) return RdUpperBound(dist);
    dist = std::abs(dist);
    if (std::isnan(dist)) dist = 0;
    RGB b;
    for (int c = 0; c < 3; ++c) {
        // Relative slack covers the float evaluation of Kernel (a few ulps of each term).
        b[c] = RoundUpToFloat(OrientedBoundChannel(c, dist) * (1 + double(kBoundSlack)));
    }
    // Within the footprint's switch distance the kernel adds the footprint-averaged R_d (and
    // subtracts the point R_d >= 0): its bound added keeps the sum a bound.
    if (footprint && dist < footprint->switchF) b += RdUpperBound(dist);
    return b;
}

double DiffusionProfile::OrientedRangeBoundChannel(int c, const KernelPairRange &g) const {
    const detail::DipoleChannelD &k = dipoleD[c];
    const double dist = std::abs(double(g.dist));
    const double all = OrientedBoundChannel(c, dist);
    if (k.kPhi == 0 && k.kE == 0) return 0;
    const double zr = k.zr, zv = k.zv, s = k.sigma_tr;
    const double hMin = g.hMin, hMax = g.hMax, pAbs = g.pAbs, qMax = g.qMax;
    if (!(k.kPhi >= 0 && k.kE >= 0) || std::isnan(hMin) || std::isnan(hMax) || !(pAbs >= 0) || std::isnan(qMax))
        return all;
    // u^2 = |d|^2 + 2 z_r h + z_r^2 and w^2 = |d|^2 - 2 z_v h + z_v^2, and the triangle inequality.
    const double a = std::max(dist - zr, std::sqrt(std::max(0.0, dist * dist + 2 * zr * hMin + zr * zr)));
    const double b = std::max(dist - zv, std::sqrt(std::max(0.0, dist * dist - 2 * zv * hMax + zv * zv)));
    // Only outside the clamps' reach (d_r = u, d_v = w).
    if (!(a >= zr && b >= zv)) return all;
    const double m = std::min(a, b);
    const double ea = std::exp(-s * a), eb = std::exp(-s * b), em = std::exp(-s * m);
    const double fa = ea / a, dfa = (1 + s * a) * ea / (a * a);  // f(a), |f'(a)|
    const double ga = (1 + s * a) * ea / (a * a * a), gb = (1 + s * b) * eb / (b * b * b);
    const double gm = (1 + s * m) * em / (m * m * m), dgm = (3 + 3 * s * m + s * m * s * m) * em / (m * m * m * m);
    const double zs = zv + zr, zd = zv - zr;
    constexpr double inf = std::numeric_limits<double>::infinity();
    // Fluence: f(u) - f(w) <= |f'(u)| (w - u) where w > u, w - u = zs (zd - 2h) / (w + u).
    const double fluence = hMin > -inf ? std::min(fa, dfa * zs * std::max(0.0, zd - 2 * hMin) / (a + b)) : fa;
    // (d.n_o)(g(u) - g(w)): |g(u) - g(w)| <= |g'(min(u, w))| |w - u|, <= g(min(u, w)).
    double gDiff = gm;
    if (hMin > -inf && hMax < inf)
        gDiff = std::min(gm, dgm * zs * std::max(std::abs(zd - 2 * hMin), std::abs(zd - 2 * hMax)) / (a + b));
    const double pTerm = pAbs > 0 && gDiff > 0 ? pAbs * gDiff : 0.0;
    const double qTerm = std::clamp(qMax, 0.0, 1.0) * (zr * ga + zv * gb);
    // Kernel's float path rounds each of its terms (each at most `all`) with a relative error
    // below ~(3 + 2 s d_r) 2^-24; (3 + 2 s d_r) e^{-s d_r} / d_r^j is decreasing in d_r >= a.
    const double rounding = 1e-6 * (3 + 2 * s * a) * all;
    return std::min(all, k.kPhi * fluence + k.kE * (pTerm + qTerm) + rounding);
}

RGB DiffusionProfile::KernelUpperBound(const KernelPairRange &range) const {
    float dist = std::abs(range.dist);
    if (std::isnan(dist)) dist = 0;
    if (geometry == KernelGeometry::Planar || fitted) return RdUpperBound(dist);
    KernelPairRange r = range;
    r.dist = dist;
    RGB b;
    for (int c = 0; c < 3; ++c) b[c] = RoundUpToFloat(OrientedRangeBoundChannel(c, r) * (1 + double(kBoundSlack)));
    if (footprint && dist < footprint->switchF) b += RdUpperBound(dist);
    return b;
}

DiffusionProfile DiffusionProfile::WithGeometry(KernelGeometry g) const {
    DiffusionProfile p = *this;
    p.geometry = fitted ? KernelGeometry::Planar : g;
    return p;
}

DiffusionProfile DiffusionProfile::PointProfile() const {
    DiffusionProfile p = *this;
    p.footprint.reset();
    return p;
}

DiffusionProfile DiffusionProfile::WithFootprint(float radius, float switchTolerance) const {
    if (!(radius > 0) || !std::isfinite(radius))
        throw std::invalid_argument("DiffusionProfile::WithFootprint: radius must be positive and finite");
    if (!(switchTolerance > 0 && switchTolerance < 1))
        throw std::invalid_argument("DiffusionProfile::WithFootprint: switchTolerance must be in (0, 1)");
    DiffusionProfile p = PointProfile();
    detail::FootprintData f = detail::MakeFootprintData(
        [&p](int c, double r) { return p.PointRdChannelDouble(c, std::abs(r)); }, p.totalD,
        double(radius), double(switchTolerance));
    // The bounds below the switch: suffix maxima of the tables, at least the point profile's
    // bound at the switch (which bounds the point kernel everywhere beyond it).
    const RGB atSwitchF = p.RdUpperBound(f.switchF);
    for (int c = 0; c < 3; ++c) {
        f.boundD[c].resize(f.tableD[c].size());
        f.boundF[c].resize(f.tableF[c].size());
        double mD = p.UpperBoundChannel(c, f.switchDistance);
        float mF = atSwitchF[c];
        for (size_t i = f.tableD[c].size(); i-- > 0;) {
            mD = std::max(mD, f.tableD[c][i]);
            mF = std::max(mF, f.tableF[c][i]);
            f.boundD[c][i] = mD;
            f.boundF[c][i] = mF;
        }
    }
    p.footprint = std::make_shared<detail::FootprintData>(std::move(f));
    return p;
}

float DiffusionProfile::FootprintRadius() const { return footprint ? footprint->radiusF : 0.f; }
float DiffusionProfile::FootprintSwitchDistance() const { return footprint ? footprint->switchF : 0.f; }
RGB DiffusionProfile::FootprintSwitchError() const {
    if (!footprint) return RGB(0.f);
    return RGB(float(footprint->switchError[0]), float(footprint->switchError[1]),
               float(footprint->switchError[2]));
}

RGB DiffusionProfile::TotalReflectance() const { return total; }

const FittedProfileParams *DiffusionProfile::FittedParams() const {
    return fitted ? &fitted->params : nullptr;
}

std::array<double, 3> DiffusionProfile::TotalReflectanceDouble() const { return totalD; }

float DiffusionProfile::MaxRadius(float relEps) const {
    if (!(relEps > 0 && relEps < 1)) relEps = 1e-4f;
    double result = 0;
    for (int c = 0; c < 3; ++c) {
        const double r0 = UpperBoundChannel(c, 0);
        if (!(r0 > 0)) continue;
        const double target = relEps * r0;
        double hi = std::max(double(mfp[c]), 1e-30);
        while (UpperBoundChannel(c, hi) >= target && hi < 1e300) hi *= 2;
        double lo = hi * 0.5;
        if (UpperBoundChannel(c, lo) < target) lo = 0;  // only when hi was the first guess
        for (int it = 0; it < 200 && hi - lo > 1e-7 * hi; ++it) {
            const double mid = 0.5 * (lo + hi);
            (UpperBoundChannel(c, mid) < target ? hi : lo) = mid;
        }
        result = std::max(result, hi);
    }
    return float(result);
}

float ExitFactor(const DiffusionProfile &p, float cosThetaO, ExitNormalization norm) {
    const double ft = FtDielectric(std::abs(double(cosThetaO)), p.Eta());
    double f = ft * std::numbers::inv_pi;
    if (norm == ExitNormalization::Normalized) f /= p.ExitNormalizationConstant();
    return float(f);
}

float EntryTransmittance(float eta, float cosThetaI) {
    return float(FtDielectric(std::abs(double(cosThetaI)), eta));
}

}  // namespace dms

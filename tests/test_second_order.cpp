// The second-order node estimate of the gathers (DiffusionProfile::KernelSpread,
// GatherSettings::secondOrder): its Hessian term against finite differences of the double kernel,
// the float path against the double one, the bias of a cluster's estimate against an independent
// brute-force sum over its points, and the gather: exact at threshold 0, its mean bias removed
// at a coarse threshold, each accepted node still within its Eq. 4 bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <dms/diffusion/profile.h>
#include <dms/methods/sc_pass.h>
#include <dms/sampling/sample_hierarchy.h>

#include "diffusion/profile_access.h"

using namespace dms;

namespace {

/// `dense` scales the reduced scattering: the dipole's depths z_r, z_v shrink against the
/// diffusion length (marble-like), so the sources move little with the normals.
DiffusionProfile Medium(KernelGeometry g, double dense = 1) {
    MediumCoefficientsDouble m;
    m.sigma_a = {0.05, 0.15, 0.5};
    m.sigma_s_prime = {1.0 * dense, 1.2 * dense, 0.8 * dense};
    m.eta = 1.3;
    return DiffusionProfile::Create(ProfileModel::BetterDipole, m).WithGeometry(g);
}

Vec3f RandomUnit(std::mt19937 &g) {
    std::normal_distribution<float> n;
    for (;;) {
        Vec3f v(n(g), n(g), n(g));
        float l = Length(v);
        if (l > 1e-3f) return v / l;
    }
}

std::array<double, 3> D3(Vec3f v) { return {v.x, v.y, v.z}; }

std::array<double, 3> Add(const std::array<double, 3> &a, const std::array<double, 3> &b, double t) {
    return {a[0] + t * b[0], a[1] + t * b[1], a[2] + t * b[2]};
}

}  // namespace

// 1/2 tr(H S) for S = v v^T is 1/2 d^2/dt^2 K(d + t v): central differences of KernelDouble.
TEST(SecondOrder, HessianTermMatchesFiniteDifferences) {
    std::mt19937 g(3);
    std::uniform_real_distribution<float> u(0, 1);
    for (KernelGeometry geo : {KernelGeometry::Planar, KernelGeometry::Oriented}) {
        SCOPED_TRACE(geo == KernelGeometry::Planar ? "planar" : "oriented");
        const DiffusionProfile p = Medium(geo);
        int checked = 0;
        for (int it = 0; it < 400; ++it) {
            const Vec3f ni = RandomUnit(g), no = RandomUnit(g);
            const Vec3f d = RandomUnit(g) * (0.7f + 6 * u(g));
            const Vec3f v = RandomUnit(g) * 0.3f;
            const auto dd = D3(d), nid = D3(ni), nod = D3(no), vd = D3(v);
            const std::array<double, 6> cov = {vd[0] * vd[0], vd[0] * vd[1], vd[0] * vd[2],
                                               vd[1] * vd[1], vd[1] * vd[2], vd[2] * vd[2]};
            const auto so = p.KernelSecondOrderDouble(dd, nid, nod, cov);
            const double h = 1e-3;
            const auto k0 = p.KernelDouble(dd, nid, nod), kp = p.KernelDouble(Add(dd, vd, h), nid, nod),
                       km = p.KernelDouble(Add(dd, vd, -h), nid, nod);
            // Also 0.2 further out: the kernel (clamped at 0) must be positive and smooth there.
            bool smooth = true;
            for (double t : {-1.0, 1.0}) {
                const auto kt = p.KernelDouble(Add(dd, vd, t), nid, nod);
                for (int c = 0; c < 3; ++c) smooth = smooth && kt[c] > 0;
            }
            for (int c = 0; c < 3; ++c) smooth = smooth && k0[c] > 0 && kp[c] > 0 && km[c] > 0;
            // ... and away from the oriented kernel's distance clamps (|x_o - x_s| >= z_s).
            for (int c = 0; c < 3 && geo == KernelGeometry::Oriented; ++c) {
                const auto &k = detail::ProfileAccess::DipoleChannel(p, c);
                const double lr = Length(d + ni * float(k.zr)), lv = Length(d - ni * float(k.zv));
                smooth = smooth && lr > k.zr + 0.4 && lv > k.zv + 0.4;
            }
            if (!smooth) continue;
            ++checked;
            for (int c = 0; c < 3; ++c) {
                const double fd = 0.5 * (kp[c] - 2 * k0[c] + km[c]) / (h * h);
                EXPECT_NEAR(so[c], fd, 2e-4 * std::abs(fd) + 1e-7 * k0[c]) << "c " << c << " it " << it;
            }
            // The float path: KernelSpread = max(0, Kernel + term) up to float rounding.
            SymMat3f s;
            s.xx = float(cov[0]), s.xy = float(cov[1]), s.xz = float(cov[2]);
            s.yy = float(cov[3]), s.yz = float(cov[4]), s.zz = float(cov[5]);
            const RGB ks = p.KernelSpread(d, ni, no, s);
            for (int c = 0; c < 3; ++c) {
                const double want = std::max(0.0, k0[c] + so[c]);
                EXPECT_NEAR(ks[c], want, 1e-4 * (k0[c] + std::abs(so[c])) + 1e-30) << "c " << c;
            }
        }
        EXPECT_GT(checked, 100);
    }
}

// A cluster of points on a patch (flat, or curved with a dense medium): the second-order
// estimate of sum_j w_j K(x - y_j) from (W, P, Sigma) is much closer to the brute-force sum than
// W K(x - P), which is low. (The expansion is in the positions only: with the oriented kernel a
// curved cluster's normals also move the dipole's sources, by z_r, z_v times the normals' spread,
// which it does not correct; with depths small against the cluster, as in marble, that is small.)
TEST(SecondOrder, ClusterEstimateRemovesTheBias) {
    std::mt19937 g(11);
    std::uniform_real_distribution<float> u(-1, 1);
    for (KernelGeometry geo : {KernelGeometry::Planar, KernelGeometry::Oriented})
    for (float curv : {0.f, 0.3f}) {
        SCOPED_TRACE(geo == KernelGeometry::Planar ? "planar" : "oriented");
        SCOPED_TRACE(curv);
        const DiffusionProfile p = Medium(geo, curv > 0 ? 20 : 1);
        // 200 points on z = -curv/2 (x^2 + y^2), |x|, |y| <= w (flat: 0.8, about a diffusion
        // length of the first channel; curved: 0.3 in the dense medium), weights 0.5..1.5;
        // normals of the patch.
        const float hw = curv > 0 ? 0.3f : 0.8f;
        std::vector<Vec3f> y, n;
        std::vector<double> w;
        for (int j = 0; j < 200; ++j) {
            const float a = hw * u(g), b = hw * u(g);
            y.push_back(Vec3f(a, b, -0.5f * curv * (a * a + b * b)));
            n.push_back(Normalize(Vec3f(curv * a, curv * b, 1)));
            w.push_back(1 + 0.5 * u(g));
        }
        double W = 0, P[3] = {0, 0, 0}, N[3] = {0, 0, 0};
        for (size_t j = 0; j < y.size(); ++j) {
            W += w[j];
            P[0] += w[j] * y[j].x, P[1] += w[j] * y[j].y, P[2] += w[j] * y[j].z;
            N[0] += w[j] * n[j].x, N[1] += w[j] * n[j].y, N[2] += w[j] * n[j].z;
        }
        for (double &x : P) x /= W;
        const Vec3f Pf{float(P[0]), float(P[1]), float(P[2])};
        const Vec3f Nf = Normalize(Vec3f{float(N[0]), float(N[1]), float(N[2])});
        std::array<double, 6> cov{};
        for (size_t j = 0; j < y.size(); ++j) {
            const double o[3] = {y[j].x - P[0], y[j].y - P[1], y[j].z - P[2]};
            const double k = w[j] / W;
            cov[0] += k * o[0] * o[0], cov[1] += k * o[0] * o[1], cov[2] += k * o[0] * o[2];
            cov[3] += k * o[1] * o[1], cov[4] += k * o[1] * o[2], cov[5] += k * o[2] * o[2];
        }
        SymMat3f s;
        s.xx = float(cov[0]), s.xy = float(cov[1]), s.xz = float(cov[2]);
        s.yy = float(cov[3]), s.yz = float(cov[4]), s.zz = float(cov[5]);
        double err1 = 0, err2 = 0;
        int cases = 0;
        // Exit points on the same surface 3..6 units away (where a gather would accept the node).
        for (float dist : {3.f, 4.f, 5.f, 6.f})
            for (int k = 0; k < 8; ++k) {
                const float phi = 0.785398f * float(k);
                const float a = dist * std::cos(phi), b = dist * std::sin(phi);
                const Vec3f x(a, b, -0.5f * curv * (a * a + b * b));
                const Vec3f nx = Normalize(Vec3f(curv * a, curv * b, 1));
                std::array<double, 3> bf{};
                for (size_t j = 0; j < y.size(); ++j) {
                    const auto kd = p.KernelDouble(D3(x - y[j]), D3(n[j]), D3(nx));
                    for (int c = 0; c < 3; ++c) bf[c] += w[j] * kd[c];
                }
                const RGB k1 = p.Kernel(x - Pf, Nf, nx), k2 = p.KernelSpread(x - Pf, Nf, nx, s);
                for (int c = 0; c < 3; ++c) {
                    if (!(bf[c] > 1e-30)) continue;
                    err1 += (W * k1[c] - bf[c]) / bf[c];
                    err2 += (W * k2[c] - bf[c]) / bf[c];
                    ++cases;
                }
            }
        ASSERT_GT(cases, 50);
        err1 /= cases;
        err2 /= cases;
        std::printf("mean relative error: first order %.4f, second order %.4f\n", err1, err2);
        EXPECT_LT(err1, -0.02);  // the first-order estimate is low (Jensen's inequality)
        // Measured: flat -10.3% -> -0.6% (planar), -11.2% -> -0.7% (oriented); curved, dense
        // medium -12.1% -> -0.9% (planar), -9.9% -> +2.2% (oriented: the normals' spread).
        EXPECT_LT(std::abs(err2), (curv > 0 && geo == KernelGeometry::Oriented ? 0.3 : 0.1) * std::abs(err1));
    }
}

// The gather on a hierarchy over a sphere: threshold 0 is exact with or without the second
// moments; at a coarse relative delta the second-order estimate's mean bias over many exit
// points is a fraction of the first-order one's; with an absolute delta every accepted node still
// errs by at most its bound.
TEST(SecondOrder, GatherExactAtZeroAndLessBiased) {
    std::mt19937 g(5);
    std::uniform_real_distribution<float> u(0, 1);
    SurfaceSampleSet set;
    const float R = 8;
    const int N = 6000;
    for (int j = 0; j < N; ++j) {
        // Fibonacci sphere
        const float z = 1 - 2 * (float(j) + 0.5f) / float(N), r = std::sqrt(std::max(0.f, 1 - z * z));
        const float phi = 2.39996323f * float(j);
        SurfaceSample s;
        s.n = Vec3f(r * std::cos(phi), r * std::sin(phi), z);
        s.p = s.n * R;
        s.area = 4 * 3.14159265f * R * R / float(N);
        s.object = 0;
        set.samples.push_back(s);
    }
    ObjectSampleRange range;
    range.first = 0;
    range.count = uint32_t(N);
    set.objects = {range};
    SampleHierarchy h = SampleHierarchy::Build(&set);
    std::vector<RGB> E(set.size());
    for (size_t j = 0; j < set.size(); ++j) {
        const float t = std::max(0.f, set.samples[j].n.z + 0.3f);
        E[j] = RGB(1 + 2 * t, 0.5f + t * t, 0.2f + t);
    }
    h.Refit(set.samples, E);
    for (KernelGeometry geo : {KernelGeometry::Planar, KernelGeometry::Oriented}) {
        SCOPED_TRACE(geo == KernelGeometry::Planar ? "planar" : "oriented");
        const DiffusionProfile prof = Medium(geo, 10);
        double bias1 = 0, bias2 = 0;
        int cases = 0;
        for (int i = 0; i < 40; ++i) {
            const Vec3f nx = RandomUnit(g), x = nx * R;
            std::array<double, 3> bf{};
            for (size_t j = 0; j < set.size(); ++j) {
                const auto kd = prof.KernelDouble(D3(x - set.samples[j].p), D3(set.samples[j].n), D3(nx));
                for (int c = 0; c < 3; ++c) bf[c] += kd[c] * double(E[j][c]) * set.samples[j].area;
            }
            RGB first;
            for (bool second : {false, true}) {
                GatherSettings exact{GatherCriterion::Eq4, 0.f, false};
                exact.secondOrder = second;
                const RGB m0 = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, exact);
                // Threshold 0: every leaf summed exactly, the moments unused (bit for bit).
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(m0[c], bf[c], 1e-4 * bf[c]);
                if (second)
                    for (int c = 0; c < 3; ++c) EXPECT_EQ(m0[c], first[c]);
                first = m0;
                // Absolute delta: each accepted node within its bound.
                const float delta = 0.02f * float(bf[1]);
                GatherSettings ga{GatherCriterion::Eq4, delta, false};
                ga.secondOrder = second;
                int64_t visited = 0;
                const RGB ma = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, ga, &visited);
                for (int c = 0; c < 3; ++c)
                    EXPECT_LE(std::abs(ma[c] - bf[c]), double(visited) * delta * 1.0001 + 1e-6 * bf[c]);
                GatherSettings gr{GatherCriterion::Eq4, 0.1f, true};
                gr.secondOrder = second;
                const RGB mr = GatherIrradiance(h, set.samples, E, h.Root(0), prof, x, nx, 1.f, gr);
                for (int c = 0; c < 3; ++c) (second ? bias2 : bias1) += (mr[c] - bf[c]) / bf[c];
            }
            cases += 3;
        }
        bias1 /= cases;
        bias2 /= cases;
        std::printf("gather delta 0.1: mean relative error first order %.5f, second order %.5f\n", bias1, bias2);
        // Measured: -3.76% -> -0.85% (planar), -0.68% -> +0.13% (oriented).
        EXPECT_LT(bias1, -0.002);
        EXPECT_LT(std::abs(bias2), 0.3 * std::abs(bias1));
    }
}

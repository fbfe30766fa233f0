// The oriented kernel (DiffusionProfile::Kernel with KernelGeometry::Oriented, issue 13's curved
// bodies): it is the planar profile on a plane, its bound holds over every normal (checked by
// brute force), float agrees with double, and on a sphere it carries the finite body's extra
// multiple scattering that Mitsuba 3's volumetric path tracer measures.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <dms/methods/gather_kernel.h>
#include <dms/diffusion/profile.h>

#include "diffusion/profile_access.h"

using namespace dms;

namespace {

DiffusionProfile Medium(double sa, double ssp, double eta) {
    MediumCoefficientsDouble m;
    m.sigma_a = {sa, sa * 3, sa * 10};
    m.sigma_s_prime = {ssp, ssp * 1.2, ssp * 0.8};
    m.eta = eta;
    return DiffusionProfile::Create(ProfileModel::BetterDipole, m).WithGeometry(KernelGeometry::Oriented);
}

std::vector<DiffusionProfile> Media() {
    return {Medium(0.05, 1.0, 1.3),     // the validation slab's medium (and harder channels)
            Medium(0.032, 0.74, 1.33),  // Skin1-like
            Medium(0.002, 5.0, 1.5),    // high albedo, dense
            Medium(0.3, 0.4, 1.0001)};  // low albedo, index-matched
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

}  // namespace

TEST(KernelGeometry, PlanarDefaultAndFittedStayPlanar) {
    MediumCoefficients m{RGB(0.05f), RGB(1.f), 1.3f};
    DiffusionProfile p = DiffusionProfile::Create(ProfileModel::BetterDipole, m);
    EXPECT_EQ(p.Geometry(), KernelGeometry::Planar);
    // Planar: Rd of the distance whatever the normals.
    Vec3f d(0.3f, 1.1f, -0.7f);
    RGB k = p.Kernel(d, Vec3f(1, 0, 0), Vec3f(0, -1, 0)), rd = p.Rd(Length(d));
    for (int c = 0; c < 3; ++c) EXPECT_EQ(k[c], rd[c]);
    FittedProfileParams fp;
    for (auto &ch : fp.channels) ch = FittedChannel{{0.5}, {1.0}};
    DiffusionProfile f = DiffusionProfile::FromFitted(fp).WithGeometry(KernelGeometry::Oriented);
    EXPECT_EQ(f.Geometry(), KernelGeometry::Planar);
}

// On a plane (n_i = n_o, x_o - x_i in the plane) the oriented dipole is the planar profile.
TEST(KernelGeometry, ReducesToRdOnAPlane) {
    std::mt19937 g(7);
    std::uniform_real_distribution<float> u(0, 1);
    for (const DiffusionProfile &p : Media()) {
        const float mfp = p.MeanFreePath().g;
        for (int t = 0; t < 2000; ++t) {
            Vec3f n = RandomUnit(g);
            Vec3f a = Normalize(Cross(n, RandomUnit(g)));
            const double r = mfp * 40 * std::pow(double(u(g)), 2.0);
            std::array<double, 3> nd = D3(n), ad = D3(a), dd{ad[0] * r, ad[1] * r, ad[2] * r};
            // The in-plane offset exactly orthogonal to n in double (remove its n component).
            double dn = dd[0] * nd[0] + dd[1] * nd[1] + dd[2] * nd[2];
            double nn = nd[0] * nd[0] + nd[1] * nd[1] + nd[2] * nd[2];
            for (int k = 0; k < 3; ++k) dd[k] -= dn / nn * nd[k];
            double len = std::sqrt(nn);
            for (double &x : nd) x /= len;
            double rr = std::sqrt(dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]);
            std::array<double, 3> kd = p.KernelDouble(dd, nd, nd), rd = p.RdDouble(rr);
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(kd[c], rd[c], 1e-9 * rd[c] + 1e-300) << "r " << rr;
            // Float path (float rounding of the in-plane vector: |d.n| ~ 1e-7 r).
            RGB kf = p.Kernel(Vec3f(float(dd[0]), float(dd[1]), float(dd[2])), n, n);
            RGB rf = p.Rd(float(rr));
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(kf[c], rf[c], 2e-4f * rf[c] + 1e-30f) << "r " << rr;
        }
    }
}

// The bound the passes use (Eq. 4 table, Arbree's Eq. 6, the maximal BSSRDF vector) is a true
// upper bound of the kernel at every distance >= d, for every pair of normals: random and
// adversarial configurations (the real source pointed at x_o, opposite faces, thin parts).
TEST(KernelGeometry, UpperBoundHoldsForEveryNormal) {
    std::mt19937 g(11);
    std::uniform_real_distribution<float> u(0, 1);
    for (const DiffusionProfile &p : Media()) {
        const float mfp = p.MeanFreePath().r;
        int64_t checked = 0;
        for (int t = 0; t < 20000; ++t) {
            const float r = mfp * 60 * std::pow(u(g), 3.f);
            Vec3f dir = RandomUnit(g), d = dir * r;
            Vec3f ni = RandomUnit(g), no = RandomUnit(g);
            switch (t % 4) {
            case 1: ni = -dir; no = dir; break;           // real source towards x_o, flux along d
            case 2: ni = -dir; no = -dir; break;          // opposite faces of a thin part
            case 3: ni = Normalize(ni - dir * 0.9f); break;
            default: break;
            }
            RGB k = p.Kernel(d, ni, no);
            std::array<double, 3> kd = p.KernelDouble(D3(d), D3(ni), D3(no));
            RGB b = p.KernelUpperBound(Length(d)), b2 = p.KernelUpperBound(Length(d) * u(g));
            for (int c = 0; c < 3; ++c) {
                ASSERT_TRUE(std::isfinite(k[c]) && k[c] >= 0);
                ASSERT_LE(k[c], b[c]) << "r " << r << " c " << c;
                ASSERT_LE(kd[c], double(b[c])) << "r " << r << " c " << c;
                ASSERT_LE(b[c], b2[c]);  // non-increasing in the distance
                // Float agrees with double where the value matters (> 1e-12 of the peak).
                if (kd[c] > 1e-12 * p.KernelUpperBound(0)[c]) {
                    ASSERT_NEAR(k[c], kd[c], 1e-4 * kd[c] + 1e-6 * double(b[c])) << "r " << r;
                }
                ++checked;
            }
        }
        EXPECT_EQ(checked, 60000);
        // The planar profile is one configuration of the oriented kernel: bounded as well.
        for (float r : {0.f, 0.1f * mfp, mfp, 10 * mfp}) {
            for (int c = 0; c < 3; ++c) {
                EXPECT_LE(p.Rd(r)[c], p.KernelUpperBound(r)[c]);
            }
        }
    }
    RGB bad = Medium(0.05, 1.0, 1.3).Kernel(Vec3f(NAN, 0, 0), Vec3f(0, 0, 1), Vec3f(0, 0, 1));
    EXPECT_EQ(MaxComponent(bad), 0.f);
}

// The cluster bound (KernelUpperBound of a KernelPairRange from a box, a normal cone and an exit
// point, what Arbree's Eq. 6 evaluates) is a true bound of the float and double kernel for every
// sample of the cluster: random clusters from a point to 40 mean free paths, near and far, flat
// and curved, cones from 0 to pi, normals on the cone's boundary turned towards and away from
// x_o, exit normals along and against d. And it is tight on flat clusters, where the all-normals
// bound is not.
TEST(KernelGeometry, ClusterBoundHoldsForEverySampleOfTheCluster) {
    std::mt19937 g(23);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<DiffusionProfile> media = Media();
    media.push_back(Medium(0.05, 1.0, 1.3).WithFootprint(0.3f));
    int64_t checked = 0, flat = 0, flatTight = 0, flatLooseAll = 0;
    for (const DiffusionProfile &p : media) {
        const float mfp = p.MeanFreePath().r;
        for (int t = 0; t < 1500; ++t) {
            const int kind = t % 5;  // 0, 1: flat, 2: curved, 3: random cone, 4: wide cone
            const Vec3f xo = RandomUnit(g) * (mfp * 5 * u(g));
            Vec3f no = RandomUnit(g);
            const float dist = mfp * 80 * std::pow(u(g), 2.f);
            const float size = mfp * 40 * std::pow(u(g), 3.f);
            Vec3f axis = kind < 3 ? Normalize(no + RandomUnit(g) * (0.05f * u(g))) : RandomUnit(g);
            // Centre: along a direction nearly in x_o's tangent plane for the flat kinds.
            Vec3f dir = RandomUnit(g);
            if (kind < 3) dir = Normalize(dir - no * Dot(dir, no) + no * (0.02f * (u(g) - 0.5f)));
            const Vec3f centre = xo - dir * dist;
            const Vec3f t1 = Normalize(Cross(axis, RandomUnit(g))), t2 = Cross(axis, t1);
            std::vector<Vec3f> pts, nrm;
            const float bend = kind == 2 ? 0.5f / std::max(size, 1e-6f) : 0.f;  // curvature
            const float alpha = kind < 2 ? 0.02f * u(g) : (kind == 4 ? 3.1416f * u(g) : 1.5f * u(g));
            for (int j = 0; j < 24; ++j) {
                const float a = size * (u(g) - 0.5f), b = size * (u(g) - 0.5f);
                Vec3f pj = centre + t1 * a + t2 * b;
                Vec3f nj = axis;
                if (kind == 2) {
                    pj = pj - axis * (0.5f * bend * (a * a + b * b));
                    nj = Normalize(axis + (t1 * a + t2 * b) * bend);
                } else {
                    pj = pj + axis * (kind < 2 ? 1e-3f * size * (u(g) - 0.5f) : size * (u(g) - 0.5f));
                    // Normals on the cone's boundary, turned towards or away from x_o, or random.
                    Vec3f side = j % 3 == 0 ? Normalize(xo - pj) : (j % 3 == 1 ? Normalize(pj - xo) : RandomUnit(g));
                    side = side - axis * Dot(side, axis);
                    const float sl = Length(side);
                    side = sl > 1e-6f ? side / sl : t1;
                    const float gam = alpha * (j % 2 ? 1.f : u(g));
                    nj = Normalize(axis * std::cos(gam) + side * std::sin(gam));
                }
                pts.push_back(pj);
                nrm.push_back(nj);
            }
            Bounds3f box;
            for (const Vec3f &q : pts) box.Extend(q);
            const DirectionCone cone = ConeOfDirections(nrm);
            double thick = 0;
            for (const Vec3f &q : pts) thick = std::max(thick, double(std::abs(Dot(q - box.Centroid(), cone.axis))));
            for (int w = 0; w < 2; ++w) {
                const Vec3f noUse = w == 0 ? no : (t % 2 ? Normalize(xo - centre) : Normalize(centre - xo));
                const float thk = w == 0 ? float(thick * 1.0001) : std::numeric_limits<float>::infinity();
                const KernelPairRange range = KernelPairRangeOf(xo, noUse, box, cone, thk);
                const RGB b = p.KernelUpperBound(range), all = p.KernelUpperBound(range.dist);
                RGB kmax;
                for (size_t j = 0; j < pts.size(); ++j) {
                    const RGB k = p.Kernel(xo - pts[j], nrm[j], noUse);
                    const std::array<double, 3> kd = p.KernelDouble(D3(xo - pts[j]), D3(nrm[j]), D3(noUse));
                    for (int c = 0; c < 3; ++c) {
                        ASSERT_LE(k[c], b[c]) << "t " << t << " j " << j << " c " << c << " kind " << kind;
                        ASSERT_LE(kd[c], double(b[c])) << "t " << t << " j " << j << " c " << c;
                        kmax[c] = std::max(kmax[c], k[c]);
                        ++checked;
                    }
                }
                for (int c = 0; c < 3; ++c) ASSERT_LE(b[c], all[c] * (1 + 1e-6f));
                if (kind < 2 && w == 0 && range.dist > 4 * mfp && size < 0.3f * dist && kmax.r > 0) {
                    ++flat;
                    flatTight += b.r < 3 * kmax.r;
                    flatLooseAll += all.r > 10 * kmax.r;
                }
            }
        }
    }
    printf("checked %lld, flat clusters %lld: range bound < 3x the largest kernel %lld, all-normals > 10x %lld\n",
           (long long)checked, (long long)flat, (long long)flatTight, (long long)flatLooseAll);
    EXPECT_GT(flat, 200);
    EXPECT_GT(flatTight, flat * 8 / 10);   // tight where the cluster is flat
    EXPECT_GT(flatLooseAll, flat / 2);     // where the all-normals bound is loose
    // The defaults are the all-normals range; non-finite input too.
    const DiffusionProfile p = media[0];
    for (float d : {0.f, 1.f, 10.f}) {
        KernelPairRange r;
        r.dist = d;
        for (int c = 0; c < 3; ++c) EXPECT_EQ(p.KernelUpperBound(r)[c], p.KernelUpperBound(d)[c]);
    }
    const KernelPairRange bad = KernelPairRangeOf(Vec3f(NAN, 0, 0), Vec3f(0, 0, 1), Bounds3f(Vec3f(1, 1, 1)),
                                                  DirectionCone{});
    EXPECT_EQ(bad.dist, 0.f);
    EXPECT_TRUE(std::isinf(bad.pAbs));
}

// A sphere under a uniform sky: every surface point receives the same irradiance, so the
// multiple scattering leaving the pole is proportional to the kernel integrated over the sphere,
// and the plane's is R_d integrated over the plane (the total diffuse reflectance). The planar
// kernel at chord distance gives the same on both (a cap of chord radius c has area pi c^2). The
// ratio is compared with an independent number: Mitsuba 3.9.1's volumetric path tracer
// (volpath, scalar_rgb, 512 spp) of data/scenes/validation/sky_sphere.pbrt at scale 5, 10, 20
// (radius 5, 10, 20 mm of the slab's medium, sigma_a 0.05, sigma_s 1 /mm, eta 1.3): the
// whole-image mean minus its --max-depth 4 image (specular and single scattering), 0.5129,
// 0.4205, 0.3760, divided by the slab's multiple scattering 0.3391 (docs/validation.md, slab
// and sky_sphere tables). Tolerance 5%: Monte Carlo noise ~0.5%, view angles up to 14 degrees,
// and the diffusion model's own error (the oriented kernel gives 1.454 / 1.234 / 1.116).
TEST(KernelGeometry, SphereIntegralMatchesPathTracer) {
    MediumCoefficientsDouble m;
    m.sigma_a = {0.05, 0.05, 0.05};
    m.sigma_s_prime = {1, 1, 1};
    m.eta = 1.3;
    const DiffusionProfile planar = DiffusionProfile::Create(ProfileModel::BetterDipole, m);
    const DiffusionProfile oriented = planar.WithGeometry(KernelGeometry::Oriented);
    const double plane = planar.TotalReflectanceDouble()[0];
    struct Case {
        double radius, mitsuba;
    };
    for (Case cs : {Case{5, 0.5129 / 0.3391}, Case{10, 0.4205 / 0.3391}, Case{20, 0.3760 / 0.3391}}) {
        const double R = cs.radius;
        double sumO = 0, sumP = 0;
        const int N = 20000;
        for (int i = 0; i < N; ++i) {  // midpoint rule in the polar angle from the pole x_o
            const double th = std::numbers::pi * (i + 0.5) / N;
            const double w = 2 * std::numbers::pi * R * R * std::sin(th) * std::numbers::pi / N;
            const std::array<double, 3> ni{std::sin(th), 0, std::cos(th)}, no{0, 0, 1};
            const std::array<double, 3> d{-R * ni[0], 0, R - R * ni[2]};
            sumO += w * oriented.KernelDouble(d, ni, no)[0];
            sumP += w * planar.KernelDouble(d, ni, no)[0];
        }
        std::printf("sphere radius %g mm: oriented %.4f, planar %.4f of the plane; Mitsuba %.4f\n", R,
                    sumO / plane, sumP / plane, cs.mitsuba);
        EXPECT_NEAR(sumP / plane, 1.0, 0.01);  // the planar kernel cannot see the body
        EXPECT_NEAR(sumO / plane / cs.mitsuba, 1.0, 0.05) << "radius " << R;
    }
}

namespace {

/// A direction at angle `angle` from the unit `axis`, around it at a random azimuth.
Vec3f OnCone(Vec3f axis, float angle, std::mt19937 &g) {
    Vec3f w = Cross(axis, RandomUnit(g));
    while (Length(w) < 1e-3f) w = Cross(axis, RandomUnit(g));
    w = Normalize(w);
    return Normalize(axis * std::cos(angle) + w * std::sin(angle));
}

/// The direction within `half` of `axis` closest to v (v itself if it is inside the cone).
Vec3f ClosestInCone(Vec3f axis, float half, Vec3f v) {
    v = Normalize(v);
    const float c = std::clamp(Dot(axis, v), -1.f, 1.f);
    if (std::acos(c) <= half) return v;
    Vec3f w = v - axis * c;
    if (Length(w) < 1e-6f) return axis;  // v opposite the axis: any boundary direction will do
    w = Normalize(w);
    return Normalize(axis * std::cos(half) + w * std::sin(half));
}

Vec3f InBox(const Bounds3f &b, std::mt19937 &g) {
    std::uniform_real_distribution<float> u(0, 1);
    Vec3f p;
    for (int k = 0; k < 3; ++k) {
        float t = u(g);
        if (u(g) < 0.4f) t = t < 0.5f ? 0.f : 1.f;  // faces, edges and corners often
        p[k] = b.pMin[k] + t * (b.pMax[k] - b.pMin[k]);
    }
    return p;
}

}  // namespace

// The cluster bound as pass 2's normal cones use it (KernelUpperBound(KernelPairRangeOf(x_o,
// n_o, box, cone)) for a hierarchy node's box and cone against a camera sample's exact position
// and normal, no thickness): a true upper bound of the kernel over every position in the box and
// every normal in the cone. Brute force over random and adversarial configurations - flat and
// thick boxes, exact, narrow, wide and unknown cones, normals on the cone boundary turned towards
// or away from x_o, x_o inside the box - each followed by a local search for the maximum.
TEST(KernelGeometry, ConeBoundHoldsByBruteForce) {
    std::mt19937 g(23);
    std::uniform_real_distribution<float> u(0, 1);
    const float halfAngles[] = {0.f, 0.02f, 0.3f, 0.8f, 1.6f, 2.5f, 3.2f};
    for (const DiffusionProfile &p : Media()) {
        const float mfp = p.MeanFreePath().r;
        int64_t checked = 0, tighter = 0;
        for (int t = 0; t < 1500; ++t) {
            // Incident box: a cluster of samples; sometimes flat along a random axis.
            Vec3f c = RandomUnit(g) * (mfp * 30 * std::pow(u(g), 2.f));
            Vec3f ext(mfp * 4 * u(g), mfp * 4 * u(g), mfp * 4 * u(g));
            if (t % 3 == 0) ext[t % 2] = 0;
            Bounds3f inc(c - ext * 0.5f, c + ext * 0.5f);
            // Exit: a point (a camera sample), sometimes inside the incident box.
            Bounds3f ex;
            if (t % 7 == 3) {
                ex = Bounds3f(InBox(inc, g));
            } else {
                ex = Bounds3f(RandomUnit(g) * (mfp * 10 * std::pow(u(g), 2.f)));
            }
            const float hi = halfAngles[t % 7], ho = 0.f;
            Vec3f ai = RandomUnit(g), ao = RandomUnit(g);
            if (t % 11 == 5) ao = ai;       // same facing (a plane, a gentle curve)
            if (t % 11 == 6) ao = -ai;      // opposite faces
            DirectionCone ci{ai, hi};
            if (t % 13 == 12) ci.halfAngle = 4.f;  // every direction
            const bool any = ci.halfAngle >= 3.14159f;
            const float hiEff = any ? 3.1416f : hi, hoEff = ho;
            const KernelPairRange range = KernelPairRangeOf(ex.pMin, ao, inc, ci);
            const RGB bound = p.KernelUpperBound(range);
            // Never looser than the bound over every normal at the range's distance (the box
            // distance rounded down by ~1e-6 of the coordinates' scale).
            const RGB loose = p.KernelUpperBound(range.dist);
            for (int k = 0; k < 3; ++k) {
                ASSERT_TRUE(std::isfinite(bound[k]) && bound[k] >= 0);
                ASSERT_LE(bound[k], loose[k] * (1 + 1e-5f) + 1e-37f) << "never looser, t " << t;
                if (bound[k] < 0.5f * loose[k]) ++tighter;
            }
            // Candidates, then a local search from the best of each channel.
            auto pick = [&](Vec3f xi, Vec3f xo, int mode) {
                Vec3f d = xo - xi, dir = Length(d) > 0 ? Normalize(d) : RandomUnit(g);
                Vec3f ni, no;
                const float ri = u(g) < 0.6f ? hiEff : hiEff * u(g), ro = u(g) < 0.6f ? hoEff : hoEff * u(g);
                switch (mode % 5) {
                case 0: ni = OnCone(ai, ri, g); no = OnCone(ao, ro, g); break;
                case 1: ni = ClosestInCone(ai, hiEff, -dir); no = ClosestInCone(ao, hoEff, dir); break;
                case 2: ni = ClosestInCone(ai, hiEff, dir); no = ClosestInCone(ao, hoEff, -dir); break;
                case 3: ni = ClosestInCone(ai, hiEff, -dir); no = ClosestInCone(ao, hoEff, -dir); break;
                default: ni = ClosestInCone(ai, hiEff, dir); no = ClosestInCone(ao, hoEff, ai); break;
                }
                if (any && mode % 5 == 0) ni = RandomUnit(g);
                return std::pair<Vec3f, Vec3f>(ni, no);
            };
            struct Best {
                double v = -1;
                Vec3f xi, xo, ni, no;
            } best[3];
            auto check = [&](Vec3f xi, Vec3f ni, Vec3f xo, Vec3f no) {
                const Vec3f d = xo - xi;
                const RGB kf = p.Kernel(d, ni, no);
                const std::array<double, 3> kd = p.KernelDouble(D3(d), D3(ni), D3(no));
                for (int k = 0; k < 3; ++k) {
                    EXPECT_LE(kf[k], bound[k]) << "t " << t << " channel " << k;
                    EXPECT_LE(kd[k], double(bound[k])) << "t " << t << " channel " << k;
                    if (kd[k] > best[k].v) best[k] = {kd[k], xi, xo, ni, no};
                    ++checked;
                }
                return !::testing::Test::HasFailure();
            };
            for (int s = 0; s < 120; ++s) {
                Vec3f xi = InBox(inc, g), xo = InBox(ex, g);
                auto [ni, no] = pick(xi, xo, s);
                if (!check(xi, ni, xo, no)) return;
            }
            for (int k = 0; k < 3; ++k) {
                Best b = best[k];
                float step = mfp;
                for (int it = 0; it < 60; ++it, step *= 0.93f) {
                    Vec3f xi = b.xi + RandomUnit(g) * (step * u(g)), xo = b.xo + RandomUnit(g) * (step * u(g));
                    xi = Max(Min(xi, inc.pMax), inc.pMin);
                    xo = Max(Min(xo, ex.pMax), ex.pMin);
                    Vec3f ni = ClosestInCone(ai, hiEff, b.ni + RandomUnit(g) * (0.3f * u(g)));
                    Vec3f no = ClosestInCone(ao, hoEff, b.no + RandomUnit(g) * (0.3f * u(g)));
                    if (any) ni = Normalize(b.ni + RandomUnit(g) * (0.3f * u(g)));
                    const double before = best[k].v;
                    if (!check(xi, ni, xo, no)) return;
                    if (best[k].v > before) b = best[k];
                }
            }
        }
        EXPECT_EQ(checked, int64_t(1500) * (120 + 180) * 3);
        EXPECT_GT(tighter, 0);
    }
}

// On a plane (one normal, flat boxes) the cone bound is within 1.5x of R_d's bound at the box
// distance (its mean-value bounds of the fluence difference and the flux), while the bound over
// every normal is loose by about distance / z_r: the pass-2 saving.
TEST(KernelGeometry, ConeBoundIsTightOnAPlane) {
    for (const DiffusionProfile &p : Media()) {
        const float mfp = p.MeanFreePath().g;
        const Vec3f n(0, 0, 1);
        for (float r : {0.5f, 2.f, 8.f, 30.f}) {
            const float d = r * mfp;
            // A node of size mfp in the plane z = 0, its near edge at distance d from x_o.
            Bounds3f node(Vec3f(d, -0.5f * mfp, 0), Vec3f(d + mfp, 0.5f * mfp, 0));
            const RGB cone = p.KernelUpperBound(KernelPairRangeOf(Vec3f(0, 0, 0), n, node, DirectionCone{n, 0.f}));
            const RGB rd = p.RdUpperBound(d), all = p.KernelUpperBound(d);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LE(cone[c], rd[c] * 1.5f + 1e-30f) << "r " << r << " c " << c;
                EXPECT_GE(cone[c], rd[c] * 0.99f) << "r " << r << " c " << c;
            }
            if (r >= 8) {
                EXPECT_GT(all.g, 2 * cone.g) << "r " << r;
            }
        }
    }
}

// The float path at the edges of its range (the SSE lanes with their own e^-x): pairs closer than
// z_r (both sources' clamps can act, |d| down to 0) and pairs where the optical exponent
// s (|d| - z_r) is near the float path's limit of 40 (just below: float, just above: double).
// There the float kernel agrees with the double one (to the rounding of its direct fluence
// difference, which far in a plane cancels: ~2e-4 relative at s |d| ~ 40), is finite and >= 0,
// and the bound of the
// single pair (its KernelPairRange: a point box, an exact normal) is never below the kernel and
// never above the bound over every normal at the range's distance.
TEST(KernelGeometry, FloatPathAndPairBoundAtTheEdgesOfTheRange) {
    std::mt19937 g(31);
    std::uniform_real_distribution<float> u(0, 1);
    int64_t checked = 0;
    for (const DiffusionProfile &p : Media()) {
        for (int c = 0; c < 3; ++c) {
            const detail::DipoleChannelD &dc = detail::ProfileAccess::DipoleChannel(p, c);
            const double zr = dc.zr, s = dc.sigma_tr;
            std::vector<double> lengths{0.0, 1e-7 * zr, 1e-4 * zr, 1e-2 * zr, 0.5 * zr, zr};
            for (double x : {20.0, 39.0, 39.99, 40.01, 41.0, 60.0}) lengths.push_back(zr + x / s);
            for (double len : lengths) {
                for (int t = 0; t < 200; ++t) {
                    const Vec3f dir = RandomUnit(g);
                    Vec3f ni = RandomUnit(g), no = RandomUnit(g);
                    if (t % 4 == 1) ni = no = Normalize(Cross(dir, RandomUnit(g)));  // a plane
                    if (t % 4 == 2) ni = -dir, no = dir;                           // facing sources
                    const Vec3f d = dir * float(len);
                    const RGB kf = p.Kernel(d, ni, no);
                    const std::array<double, 3> kd = p.KernelDouble(D3(d), D3(ni), D3(no));
                    const RGB all = p.KernelUpperBound(Length(d));
                    const KernelPairRange range =
                        KernelPairRangeOf(d, no, Bounds3f(Vec3f(0, 0, 0)), DirectionCone{ni, 0.f});
                    const RGB pair = p.KernelUpperBound(range);
                    // The range's distance is |d| rounded down (by ~1e-6 of the coordinates).
                    const RGB allAtRange = p.KernelUpperBound(range.dist);
                    for (int k = 0; k < 3; ++k) {
                        ASSERT_TRUE(std::isfinite(kf[k]) && kf[k] >= 0) << "len " << len;
                        // Float rounding of the direct differences e_r - e_v and of the flux terms:
                        // the allowance the range bound itself adds, ~1e-6 (3 + 2 s |d|) of the
                        // terms' size (each at most the bound over every normal).
                        const double sk = detail::ProfileAccess::DipoleChannel(p, k).sigma_tr;
                        // (Values below FLT_MIN round to denormals or 0.)
                        ASSERT_NEAR(kf[k], kd[k],
                                    1e-4 * kd[k] + 1e-6 * (3 + 2 * sk * len) * double(all[k]) + 1.2e-38)
                            << "len " << len << " k " << k;
                        ASSERT_LE(kf[k], pair[k]) << "len " << len << " k " << k;
                        ASSERT_LE(kd[k], double(pair[k])) << "len " << len << " k " << k;
                        ASSERT_LE(pair[k], allAtRange[k] * (1 + 1e-5f) + 1e-37f) << "len " << len << " k " << k;
                        ++checked;
                    }
                }
            }
        }
    }
    EXPECT_EQ(checked, int64_t(4) * 3 * 12 * 200 * 3);
}

// The footprint (disk-averaged) gather kernel, DiffusionProfile::WithFootprint (issue 13): its
// centre value against the closed-form disk integral of the dipoles (derived here, independently
// of the library's quadrature), off-centre values against a brute-force 2D quadrature, the
// bound of both passes, and the plane integral against the total reflectance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <dms/diffusion/profile.h>

#include "diffusion/profile_access.h"

namespace {

using namespace dms;

constexpr double kPi = std::numbers::pi;

DiffusionProfile SlabMedium(ProfileModel model = ProfileModel::BetterDipole) {
    MediumCoefficientsDouble c;
    c.sigma_a = {0.05, 0.05, 0.05};
    c.sigma_s_prime = {1.0, 0.5, 2.0};
    c.eta = 1.3;
    return DiffusionProfile::Create(model, c);
}

/// int_0^a 2 pi s R(s) ds in closed form. With d(s) = sqrt(s^2 + z^2) and s ds = d dd:
///   fluence term  int 2 pi s e^{-sigma d}/d ds = (2 pi / sigma)(e^{-sigma z} - e^{-sigma d(a)}),
///   flux term     int 2 pi s z (1 + sigma d) e^{-sigma d}/d^3 ds = 2 pi (e^{-sigma z} - z e^{-sigma d(a)}/d(a)),
/// since d/dd (-e^{-sigma d}/d) = (1 + sigma d) e^{-sigma d}/d^2.
double DiskIntegralClosedForm(const detail::DipoleChannelD &k, double a) {
    const double s = k.sigma_tr;
    auto fluence = [&](double z) {
        const double da = std::sqrt(a * a + z * z);
        return 2 * kPi / s * (std::exp(-s * z) - std::exp(-s * da));
    };
    auto flux = [&](double z) {
        const double da = std::sqrt(a * a + z * z);
        return 2 * kPi * (std::exp(-s * z) - z * std::exp(-s * da) / da);
    };
    return k.kPhi * (fluence(k.zr) - fluence(k.zv)) + k.kE * (flux(k.zr) + flux(k.zv));
}

/// Brute-force average of the point profile over the disk of radius a at distance d (midpoint
/// rule on a polar grid about the disk centre).
double BruteDiskAverage(const DiffusionProfile &point, int c, double a, double d) {
    const int nr = 160, nphi = 160;
    double sum = 0;
    for (int i = 0; i < nr; ++i) {
        const double rho = (i + 0.5) * a / nr;
        for (int j = 0; j < nphi; ++j) {
            const double phi = (j + 0.5) * 2 * kPi / nphi;
            const double x = d + rho * std::cos(phi), y = rho * std::sin(phi);
            sum += point.RdDouble(std::sqrt(x * x + y * y))[c] * rho;
        }
    }
    return sum * (a / nr) * (2 * kPi / nphi) / (kPi * a * a);
}

TEST(Footprint, CentreEqualsClosedFormDiskIntegral) {
    for (ProfileModel model : {ProfileModel::BetterDipole, ProfileModel::Dipole}) {
        const DiffusionProfile p = SlabMedium(model);
        for (float a : {0.05f, 0.36f, 2.f}) {
            const DiffusionProfile f = p.WithFootprint(a);
            const RGB v = f.Rd(0);
            const auto vd = f.RdDouble(0);
            for (int c = 0; c < 3; ++c) {
                const double want = DiskIntegralClosedForm(detail::ProfileAccess::DipoleChannel(p, c), a) /
                                    (kPi * double(a) * a);
                EXPECT_NEAR(vd[c], want, 1e-7 * want) << "a " << a << " channel " << c;
                EXPECT_NEAR(v[c], want, 2e-6 * want) << "a " << a << " channel " << c;
            }
        }
    }
}

TEST(Footprint, OffCentreMatchesBruteForceQuadrature) {
    const DiffusionProfile p = SlabMedium();
    const float a = 0.36f;
    const DiffusionProfile f = p.WithFootprint(a);
    for (double d : {0.1 * a, 0.5 * a, 0.99 * a, 1.01 * a, 1.7 * a, 3.3 * a, 6.0 * a}) {
        for (int c = 0; c < 3; ++c) {
            const double want = BruteDiskAverage(p, c, a, d);
            EXPECT_NEAR(f.Rd(float(d))[c], want, 2e-4 * want) << "d/a " << d / a << " channel " << c;
        }
    }
    // Beyond the switch the kernel is the point profile.
    const float s = f.FootprintSwitchDistance();
    std::printf("footprint a = %.3f: switch at %.3f (%.1f a), dropped mass %.2e %.2e %.2e, jump at "
                "the switch %.2e\n", a, s, s / a, f.FootprintSwitchError().r, f.FootprintSwitchError().g,
                f.FootprintSwitchError().b, f.Rd(std::nextafter(s, 0.f)).g / p.Rd(s).g - 1);
    ASSERT_GE(s, 2 * a);
    for (float d : {s, 1.5f * s, 4 * s}) EXPECT_EQ(f.Rd(d).g, p.Rd(d).g);
}

TEST(Footprint, UpperBoundBoundsTheKernel) {
    FittedProfileParams fp;
    fp.model = FittedModel::GaussSum;
    for (auto &ch : fp.channels) {
        ch.weights = {0.6, -0.1, 0.3};
        ch.scales = {0.02, 0.05, 1.0};
    }
    fp.meanFreePath = RGB(0.5f);
    for (const DiffusionProfile &base : {SlabMedium(), DiffusionProfile::FromFitted(fp)}) {
        const DiffusionProfile f = base.WithFootprint(0.3f);
        const float sw = f.FootprintSwitchDistance();
        // Dense grid of distances d <= r, including both sides of the switch.
        for (int i = 0; i <= 400; ++i) {
            const float d = sw * 1.5f * float(i) / 400;
            const RGB ub = f.RdUpperBound(d);
            for (int j = i; j <= 400; j += 3) {
                const float r = sw * 1.5f * float(j) / 400;
                const RGB v = f.Rd(r);
                for (int c = 0; c < 3; ++c) ASSERT_GE(ub[c], v[c]) << "d " << d << " r " << r;
            }
        }
    }
}

TEST(Footprint, UpperBoundIsTightBelowTheSwitch) {
    // The dipoles' kernel decreases, so a bound that only widens by the table step can be at most
    // the kernel one step closer (plus float slack). The first version (the point profile at
    // d - a - step) was several times larger near the switch, which stopped selective
    // reconstruction from skipping anything (DualMatrix.SelectiveSkipsTheDarkUnseenHalf).
    const float a = 0.3f, step = a / 32;
    const DiffusionProfile f = SlabMedium().WithFootprint(a);
    const float sw = f.FootprintSwitchDistance();
    for (int i = 0; i < 400; ++i) {
        const float d = sw * float(i) / 400;
        const RGB ub = f.RdUpperBound(d), k = f.Rd(std::max(0.f, d - step));
        for (int c = 0; c < 3; ++c) ASSERT_LE(ub[c], k[c] * (1 + 1e-4f)) << "d " << d << " c " << c;
    }
    // Beyond the switch it is the point profile's bound.
    const DiffusionProfile p = SlabMedium();
    for (float d : {sw, 1.5f * sw, 3 * sw}) EXPECT_EQ(f.RdUpperBound(d).g, p.RdUpperBound(d).g);
}

TEST(Footprint, PlaneIntegralKeepsTotalWithinSwitchTolerance) {
    const DiffusionProfile p = SlabMedium();
    for (float tol : {1e-3f, 1e-2f}) {
        const DiffusionProfile f = p.WithFootprint(0.36f, tol);
        const double rmax = f.MaxRadius(1e-9f) * 1.5;
        const int n = 100000;
        std::array<double, 3> sum{};
        for (int i = 0; i < n; ++i) {
            const double r = (i + 0.5) * rmax / n;
            const RGB v = f.Rd(float(r));
            for (int c = 0; c < 3; ++c) sum[c] += 2 * kPi * r * v[c] * rmax / n;
        }
        const RGB err = f.FootprintSwitchError();
        for (int c = 0; c < 3; ++c) {
            const double total = p.TotalReflectanceDouble()[c];
            EXPECT_LE(std::abs(err[c]), tol);
            // The integral is the total minus what the switch drops (measured at build time).
            EXPECT_NEAR(sum[c] / total, 1 + err[c], 2e-4) << "tol " << tol << " channel " << c;
        }
    }
}

TEST(Footprint, OptionsAndPointProfile) {
    const DiffusionProfile p = SlabMedium();
    EXPECT_THROW(p.WithFootprint(0.f), std::invalid_argument);
    EXPECT_THROW(p.WithFootprint(NAN), std::invalid_argument);
    EXPECT_THROW(p.WithFootprint(0.1f, 0.f), std::invalid_argument);
    const DiffusionProfile f = p.WithFootprint(0.2f).WithFootprint(0.4f);
    EXPECT_FLOAT_EQ(f.FootprintRadius(), 0.4f);
    EXPECT_EQ(f.PointProfile().FootprintRadius(), 0.f);
    EXPECT_EQ(f.PointProfile().Rd(0.1f).g, p.Rd(0.1f).g);
    EXPECT_LT(f.Rd(0).g, p.Rd(0).g);  // the average of a peaked profile is below its peak
}

}  // namespace

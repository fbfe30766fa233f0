// Diffusion profiles: reference values (mpmath), closed-form totals vs quadrature, the hard-case
// grid of issue 3, float vs double, upper bounds, truncation radius, fitted profiles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <dms/diffusion/profile.h>

#include "diffusion/profile_access.h"

#include "diffusion_reference_values.h"

namespace {

using namespace dms;
using dms_test::kRefMaterials;
using dms_test::kRefRadii;

double RelErr(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

MediumCoefficientsDouble RefCoefficients(const dms_test::RefMaterial &m) {
    MediumCoefficientsDouble c;
    for (int i = 0; i < 3; ++i) {
        c.sigma_a[i] = m.ch[i].sigma_a;
        c.sigma_s_prime[i] = m.ch[i].sigma_sp;
    }
    c.eta = m.eta;
    return c;
}

// ---- adaptive Simpson (independent of the library's quadrature) --------------------------------
double SimpsonStep(const std::function<double(double)> &f, double a, double b, double fa,
                   double fm, double fb, double whole, double tol, int depth) {
    double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
    double flm = f(lm), frm = f(rm);
    double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
    double diff = left + right - whole;
    if (depth <= 0 || std::abs(diff) <= 15 * tol) return left + right + diff / 15;
    return SimpsonStep(f, a, m, fa, flm, fm, left, tol / 2, depth - 1) +
           SimpsonStep(f, m, b, fm, frm, fb, right, tol / 2, depth - 1);
}

double Simpson(const std::function<double(double)> &f, double a, double b, double tol) {
    double fa = f(a), fb = f(b), fm = f(0.5 * (a + b));
    return SimpsonStep(f, a, b, fa, fm, fb, (b - a) / 6 * (fa + 4 * fm + fb), tol, 50);
}

/// int_0^inf 2 pi r R(r) dr in t = ln r over [ln(1e-10 L), ln(1e13 L)] split into pieces (the
/// contribution below 1e-10 L is ~1e-20, the r^-3 tail beyond 1e13 L is ~1e-13 relative).
double PlaneIntegral(const std::function<double(double)> &R, double L, double scaleHint) {
    const double t0 = std::log(1e-10 * L), t1 = std::log(1e13 * L);
    const int pieces = 92;
    double sum = 0;
    auto f = [&](double t) {
        double r = std::exp(t);
        return 2 * std::numbers::pi * r * r * R(r);
    };
    for (int i = 0; i < pieces; ++i) {
        double a = t0 + (t1 - t0) * i / pieces, b = t0 + (t1 - t0) * (i + 1) / pieces;
        sum += Simpson(f, a, b, 1e-11 * scaleHint / pieces);
    }
    return sum;
}

// ---- reference values ---------------------------------------------------------------------------
struct Deviation {
    const char *group;
    double maxRel = 0;
    void Add(double a, double b) { maxRel = std::max(maxRel, RelErr(a, b)); }
    ~Deviation() { std::printf("[reference] %s: max rel deviation %.3g\n", group, maxRel); }
};

TEST(DipoleReference, ClassicalWithJensenFdrMatches) {
    Deviation dev{"classical_Rd + classical_total + derived.classical (moments fit)"};
    for (const auto &m : kRefMaterials) {
        DiffusionProfile p =
            DiffusionProfile::Create(ProfileModel::Dipole, RefCoefficients(m), MomentsMode::Fit);
        for (int k = 0; k < 5; ++k) {
            std::array<double, 3> v = p.RdDouble(kRefRadii[k]);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LT(RelErr(v[c], m.ch[c].classicalRd[k]), 1e-9) << m.name << c << " r " << k;
                dev.Add(v[c], m.ch[c].classicalRd[k]);
            }
        }
        for (int c = 0; c < 3; ++c) {
            const auto &ref = m.ch[c];
            EXPECT_LT(RelErr(p.TotalReflectanceDouble()[c], ref.classicalTotal), 1e-9) << m.name;
            dev.Add(p.TotalReflectanceDouble()[c], ref.classicalTotal);
            const auto &k = detail::ProfileAccess::DipoleChannel(p, c);
            EXPECT_LT(RelErr(k.sigma_tr, ref.classical[1]), 1e-12);
            EXPECT_LT(RelErr(k.zr, ref.classical[3]), 1e-12);
            EXPECT_LT(RelErr(k.zv, ref.classical[4]), 1e-12);  // height above the surface
            dev.Add(k.sigma_tr, ref.classical[1]);
            dev.Add(k.zv, ref.classical[4]);
            EXPECT_LT(RelErr(p.MeanFreePath()[c], 1 / ref.sigma_tp), 1e-7);
            EXPECT_LT(RelErr(p.DiffuseMeanFreePath()[c], 1 / ref.classical[1]), 1e-7);
        }
    }
}

TEST(DipoleReference, BetterDipoleWithFitMomentsMatches) {
    Deviation dev{"better_Rd + better_total + derived.better (moments fit)"};
    for (const auto &m : kRefMaterials) {
        DiffusionProfile p = DiffusionProfile::Create(ProfileModel::BetterDipole,
                                                      RefCoefficients(m), MomentsMode::Fit);
        for (int k = 0; k < 5; ++k) {
            std::array<double, 3> v = p.RdDouble(kRefRadii[k]);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LT(RelErr(v[c], m.ch[c].betterRd[k]), 1e-9) << m.name << c << " r " << k;
                dev.Add(v[c], m.ch[c].betterRd[k]);
            }
        }
        for (int c = 0; c < 3; ++c) {
            const auto &ref = m.ch[c];
            EXPECT_LT(RelErr(p.TotalReflectanceDouble()[c], ref.betterTotal), 1e-9) << m.name;
            dev.Add(p.TotalReflectanceDouble()[c], ref.betterTotal);
            const auto &k = detail::ProfileAccess::DipoleChannel(p, c);
            EXPECT_LT(RelErr(k.sigma_tr, ref.better[1]), 1e-12);
            EXPECT_LT(RelErr(k.zr, ref.better[4]), 1e-12);
            EXPECT_LT(RelErr(-k.zv, ref.better[5]), 1e-12);  // reference stores z_v < 0
            EXPECT_LT(RelErr(k.zv - k.zr, 2 * ref.better[3]), 1e-12);  // 2 z_b
            dev.Add(k.sigma_tr, ref.better[1]);
            dev.Add(-k.zv, ref.better[5]);
            // kE = alpha'^2 C_E / (4 pi), kPhi = alpha'^2 C_phi / (4 pi D)
            double a2 = ref.alpha_p * ref.alpha_p;
            EXPECT_LT(RelErr(k.kE, a2 * ref.better[7] / (4 * std::numbers::pi)), 1e-12);
            EXPECT_LT(RelErr(k.kPhi, a2 * ref.better[6] / (4 * std::numbers::pi * ref.better[0])),
                      1e-12);
            EXPECT_LT(RelErr(p.DiffuseMeanFreePath()[c], 1 / ref.better[1]), 1e-7);
        }
    }
}

TEST(DipoleReference, BetterDipoleWithExactMomentsMatches) {
    Deviation dev{"better_Rd_exact_fresnel_moments (moments exact)"};
    for (const auto &m : kRefMaterials) {
        DiffusionProfile p = DiffusionProfile::Create(ProfileModel::BetterDipole,
                                                      RefCoefficients(m), MomentsMode::Exact);
        for (int k = 0; k < 5; ++k) {
            std::array<double, 3> v = p.RdDouble(kRefRadii[k]);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LT(RelErr(v[c], m.ch[c].betterRdExact[k]), 1e-9)
                    << m.name << c << " r " << k;
                dev.Add(v[c], m.ch[c].betterRdExact[k]);
            }
        }
    }
}

TEST(DipoleReference, EnergyCheckIndexMatched) {
    // sigma_t' = 1, eta = 1: the better dipole with exact moments (C1 = C2 = 0, A = 1); the
    // reference's classical value uses Jensen's F_dr(1) = 0.0016 (A = 1.0032), i.e. moments "fit".
    for (const auto &e : dms_test::kRefEnergyCheck) {
        MediumCoefficientsDouble c;
        c.sigma_a.fill(1 - e[0]);
        c.sigma_s_prime.fill(e[0]);
        c.eta = 1.0;
        auto better = DiffusionProfile::Create(ProfileModel::BetterDipole, c);
        auto classical = DiffusionProfile::Create(ProfileModel::Dipole, c, MomentsMode::Fit);
        EXPECT_LT(RelErr(better.TotalReflectanceDouble()[0], e[1]), 1e-9) << e[0];
        EXPECT_LT(RelErr(classical.TotalReflectanceDouble()[0], e[2]), 1e-9) << e[0];
    }
}

TEST(DipoleReference, FloatTailOfMarbleRed) {
    // float32_naive_better_dipole_marble_R: naive float has 1.3e-4 error at 100 mm, 2.9e-3 at 300
    // and underflows at 800 mm. Ours: cancellation-free form, double fallback past exponent 80.
    const auto &m = kRefMaterials[0];
    ASSERT_STREQ(m.name, "Marble");
    DiffusionProfile p =
        DiffusionProfile::Create(ProfileModel::BetterDipole, RefCoefficients(m), MomentsMode::Fit);
    for (const auto &rv : dms_test::kRefMarbleRTail) {
        double d = p.RdDouble(rv[0])[0];
        EXPECT_LT(RelErr(d, rv[1]), 1e-9) << rv[0];  // reference has 10 digits
        float f = p.Rd(float(rv[0])).r;
        if (rv[1] > 1e-37) {
            EXPECT_LT(RelErr(f, rv[1]), 5e-6) << rv[0];
        } else {
            EXPECT_EQ(f, 0.f) << rv[0];  // below float's range: rounds to 0 (no NaN)
        }
    }
}

// ---- hard-case grid (issue 3) ---------------------------------------------------------------
const double kAlphas[] = {0, 1e-9, 1e-6, 0.5, 0.99, 1 - 1e-6, 1};
const double kSigmaTs[] = {1e-4, 1e-2, 1, 1e2, 1e4};
const double kEtas[] = {0.5, 0.8, 1, 1 + 1e-6, 1.3, 1.5, 2.5, 3.5};

MediumCoefficientsDouble GridCoefficients(double alpha, double sigma_t, double eta) {
    MediumCoefficientsDouble c;
    // sigma_a from 1 - alpha' as the grid lists it; for alpha' = 1 - 1e-6 use the exact 1e-6.
    double oneMinus = alpha == 1 - 1e-6 ? 1e-6 : 1 - alpha;
    c.sigma_a.fill(oneMinus * sigma_t);
    c.sigma_s_prime.fill(alpha * sigma_t);
    c.eta = eta;
    return c;
}

std::vector<double> GridRadii(double mfp) {
    std::vector<double> r = {0, 1e-12, 1e-6, mfp, 1e3 * mfp, 1e8};
    return r;
}

std::vector<double> DenseRadii(double mfp) {
    std::vector<double> r = {0};
    for (double x = 1e-12 * mfp; x < 1e10 * mfp; x *= 1.05) r.push_back(x);
    return r;
}

struct Case {
    ProfileModel model;
    MomentsMode moments;
};

class HardCases : public ::testing::TestWithParam<Case> {};

std::string CaseName(const ::testing::TestParamInfo<Case> &c) {
    return std::string(c.param.model == ProfileModel::Dipole ? "Dipole" : "BetterDipole") +
           (c.param.moments == MomentsMode::Exact ? "Exact" : "Fit");
}

TEST_P(HardCases, FiniteNonNegativeMonotoneAndIntegratesToTheClosedForm) {
    const Case cs = GetParam();
    double worstIntegral = 0, worstFloat = 0;
    int integrals = 0;
    for (double eta : kEtas) {
        if (cs.moments == MomentsMode::Fit && eta > 2.5) continue;  // fits diverge (tested below)
        for (double alpha : kAlphas)
            for (double st : kSigmaTs) {
                MediumCoefficientsDouble c = GridCoefficients(alpha, st, eta);
                DiffusionProfile p = DiffusionProfile::Create(cs.model, c, cs.moments);
                const double mfp = 1 / st;
                std::string where = "alpha' " + std::to_string(alpha) + " sigma_t' " +
                                    std::to_string(st) + " eta " + std::to_string(eta);
                // totals in [0, 1], finite
                std::array<double, 3> total = p.TotalReflectanceDouble();
                ASSERT_TRUE(std::isfinite(total[0])) << where;
                EXPECT_GE(total[0], 0) << where;
                EXPECT_LE(total[0], 1 + 1e-12) << where;
                if (alpha == 0) {
                    EXPECT_EQ(total[0], 0) << where;
                }
                // the radii, both paths
                for (double r : GridRadii(mfp)) {
                    double d = p.RdDouble(r)[0];
                    float f = p.Rd(float(r)).r;
                    ASSERT_TRUE(std::isfinite(d) && d >= 0) << where << " r " << r;
                    ASSERT_TRUE(std::isfinite(f) && f >= 0) << where << " r " << r;
                    if (alpha == 0) {
                        EXPECT_EQ(d, 0);
                    }
                }
                // monotone (dense grid), float agrees with double, bound is valid
                double prevD = std::numeric_limits<double>::infinity();
                float prevF = std::numeric_limits<float>::infinity();
                for (double r : DenseRadii(mfp)) {
                    const float rf = float(r);
                    const double d = p.RdDouble(double(rf))[0];
                    const float f = p.Rd(rf).r;
                    ASSERT_TRUE(std::isfinite(f) && f >= 0);
                    EXPECT_LE(d, prevD * (1 + 1e-13)) << where << " r " << r;
                    EXPECT_LE(f, prevF * (1 + 1e-6f) + 1e-44f) << where << " r " << r;
                    prevD = d;
                    prevF = f;
                    if (d >= FLT_MIN) {  // float can represent it: agree to 1e-5
                        double e = RelErr(f, d);
                        worstFloat = std::max(worstFloat, e);
                        EXPECT_LT(e, 1e-5) << where << " r " << r;
                    } else {  // denormal / zero: within one denormal step
                        EXPECT_LE(std::abs(double(f) - d), 1.5e-45) << where;
                    }
                    EXPECT_GE(double(p.RdUpperBound(rf).r), d) << where << " r " << r;
                }
                // numeric integral of 2 pi r R_d vs the closed form, 1e-6
                if (total[0] > 0) {
                    double num = PlaneIntegral([&](double r) { return p.RdDouble(r)[0]; }, mfp,
                                               total[0]);
                    double e = RelErr(num, total[0]);
                    worstIntegral = std::max(worstIntegral, e);
                    EXPECT_LT(e, 1e-6) << where << " numeric " << num << " closed " << total[0];
                    ++integrals;
                }
            }
    }
    std::printf("[hard cases] %d integrals: max rel |quadrature - closed form| %.3g; max float "
                "vs double rel err %.3g\n",
                integrals, worstIntegral, worstFloat);
}

INSTANTIATE_TEST_SUITE_P(Models, HardCases,
                         ::testing::Values(Case{ProfileModel::Dipole, MomentsMode::Exact},
                                           Case{ProfileModel::BetterDipole, MomentsMode::Exact},
                                           Case{ProfileModel::Dipole, MomentsMode::Fit},
                                           Case{ProfileModel::BetterDipole, MomentsMode::Fit}),
                         CaseName);

TEST(HardCasesExtra, TotalRisesMonotonicallyInAlbedoToOne) {
    for (ProfileModel model : {ProfileModel::Dipole, ProfileModel::BetterDipole})
        for (double eta : kEtas) {
            double prev = -1;
            for (double u = 1; u >= 0; u -= 1.0 / 256) {
                MediumCoefficientsDouble c;
                c.sigma_a.fill(u * u);
                c.sigma_s_prime.fill(1 - u * u);
                c.eta = eta;
                double t = DiffusionProfile::Create(model, c).TotalReflectanceDouble()[0];
                EXPECT_GE(t, prev) << eta;
                prev = t;
            }
            // alpha' = 1: the total is exactly 1 for both dipoles (2 C_phi A + C_E = 1).
            EXPECT_NEAR(prev, 1.0, 1e-13) << eta;
        }
}

TEST(HardCasesExtra, FitMomentsRejectedWhereTheyDiverge) {
    MediumCoefficientsDouble c = GridCoefficients(0.5, 1, 3.5);
    EXPECT_THROW(DiffusionProfile::Create(ProfileModel::BetterDipole, c, MomentsMode::Fit),
                 std::invalid_argument);
    EXPECT_NO_THROW(DiffusionProfile::Create(ProfileModel::BetterDipole, c, MomentsMode::Exact));
}

TEST(HardCasesExtra, ExtremeRadiiAndNonFiniteInputsAreSafe) {
    MediumCoefficientsDouble c = GridCoefficients(1, 1e4, 1.3);  // sigma_a = 0, tiny mfp
    for (ProfileModel model : {ProfileModel::Dipole, ProfileModel::BetterDipole}) {
        DiffusionProfile p = DiffusionProfile::Create(model, c);
        for (float r : {0.f, 1e-30f, 1e8f, 1e20f, 3e38f, INFINITY, -1.f, NAN}) {
            RGB v = p.Rd(r);
            EXPECT_TRUE(IsFinite(v) && v.r >= 0) << r;
            EXPECT_TRUE(IsFinite(p.RdUpperBound(r))) << r;
        }
        for (double r : {1e150, 1e300, double(INFINITY), double(NAN)}) {
            auto v = p.RdDouble(r);
            EXPECT_TRUE(std::isfinite(v[0]) && v[0] >= 0) << r;
        }
        EXPECT_EQ(p.Rd(-0.5f), p.Rd(0.5f));  // |r|
        EXPECT_EQ(p.DiffuseMeanFreePath().r, std::numeric_limits<float>::infinity());
        EXPECT_TRUE(std::isfinite(p.MaxRadius()));
    }
}

TEST(HardCasesExtra, InvalidCoefficientsThrow) {
    auto make = [](double sa, double ss, double eta) {
        MediumCoefficientsDouble c;
        c.sigma_a.fill(sa);
        c.sigma_s_prime.fill(ss);
        c.eta = eta;
        return DiffusionProfile::Create(ProfileModel::BetterDipole, c);
    };
    EXPECT_THROW(make(std::nan(""), 1, 1.3), std::invalid_argument);
    EXPECT_THROW(make(0.1, std::nan(""), 1.3), std::invalid_argument);
    EXPECT_THROW(make(-0.1, 1, 1.3), std::invalid_argument);
    EXPECT_THROW(make(0.1, -1, 1.3), std::invalid_argument);
    EXPECT_THROW(make(0, 0, 1.3), std::invalid_argument);  // sigma_t' == 0
    EXPECT_THROW(make(INFINITY, 1, 1.3), std::invalid_argument);
    EXPECT_THROW(make(0.1, 1, 0), std::invalid_argument);
    EXPECT_THROW(make(0.1, 1, -1.3), std::invalid_argument);
    EXPECT_THROW(make(0.1, 1, std::nan("")), std::invalid_argument);
    EXPECT_NO_THROW(make(0, 1, 1.3));  // alpha' = 1 is legal
    EXPECT_NO_THROW(make(1, 0, 1.3));  // alpha' = 0 is legal (R_d == 0)
    MediumCoefficients f{RGB(0.1f), RGB(1.f), 1.3f};
    EXPECT_THROW(DiffusionProfile::Create(ProfileModel::Fitted, f), std::invalid_argument);
    std::string why;
    f.sigma_a.g = -1;
    EXPECT_FALSE(f.IsValid(&why));
    EXPECT_NE(why.find("sigma_a[1]"), std::string::npos) << why;
}

TEST(Profile, FloatInputsMatchDoubleInputsToFloatPrecision) {
    MediumCoefficients f{RGB(0.0021f, 0.0041f, 0.0071f), RGB(2.19f, 2.62f, 3.0f), 1.3f};
    DiffusionProfile pf = DiffusionProfile::Create(ProfileModel::BetterDipole, f);
    DiffusionProfile pd =
        DiffusionProfile::Create(ProfileModel::BetterDipole, RefCoefficients(kRefMaterials[0]));
    for (double r : {0.0, 0.5, 5.0, 50.0})
        for (int c = 0; c < 3; ++c)
            EXPECT_LT(RelErr(pf.RdDouble(r)[c], pd.RdDouble(r)[c]), 1e-5) << r;
    EXPECT_EQ(pf.Model(), ProfileModel::BetterDipole);
    EXPECT_EQ(pf.Moments(), MomentsMode::Exact);
    EXPECT_FLOAT_EQ(pf.Eta(), 1.3f);
}

TEST(Profile, ClassicalExactUsesTheExactDiffuseReflectance) {
    // Exact mode: F_dr = 2C1(eta) by quadrature, A = (1 + 2C1)/(1 - 2C1) (d'Eon 2012).
    const auto &m = kRefMaterials[0];
    DiffusionProfile p = DiffusionProfile::Create(ProfileModel::Dipole, RefCoefficients(m));
    const double twoC1 = dms_test::kRefMoments[1].exact2C1;  // eta 1.3
    ASSERT_EQ(dms_test::kRefMoments[1].eta, 1.3);
    double A = (1 + twoC1) / (1 - twoC1);
    for (int c = 0; c < 3; ++c) {
        double zr = 1 / m.ch[c].sigma_tp, D = zr / 3;
        EXPECT_LT(RelErr(detail::ProfileAccess::DipoleChannel(p, c).zv, zr + 4 * A * D), 1e-9);
        // closed form total (alpha'/2)(1 + e^{-(4/3) A sqrt(3(1-a))}) e^{-sqrt(3(1-a))}
        double a = m.ch[c].alpha_p, s = std::sqrt(3 * (1 - a));
        double total = a / 2 * (1 + std::exp(-4.0 / 3 * A * s)) * std::exp(-s);
        EXPECT_LT(RelErr(p.TotalReflectanceDouble()[c], total), 1e-9);
    }
}

TEST(Profile, MaxRadiusTruncatesAtRelEps) {
    for (const auto &m : kRefMaterials)
        for (ProfileModel model : {ProfileModel::Dipole, ProfileModel::BetterDipole}) {
            DiffusionProfile p = DiffusionProfile::Create(model, RefCoefficients(m));
            for (float eps : {1e-2f, 1e-4f, 1e-6f}) {
                float rmax = p.MaxRadius(eps);
                bool someAbove = false;
                for (int c = 0; c < 3; ++c) {
                    double r0 = p.RdDouble(0)[c];
                    EXPECT_LT(p.RdDouble(rmax * 1.0001)[c], eps * r0);
                    EXPECT_LT(p.RdDouble(rmax * 3)[c], eps * r0);
                    if (p.RdDouble(rmax * 0.999)[c] >= eps * r0) someAbove = true;
                }
                EXPECT_TRUE(someAbove) << m.name << " eps " << eps;
            }
        }
    DiffusionProfile zero =
        DiffusionProfile::Create(ProfileModel::BetterDipole, GridCoefficients(0, 1, 1.3));
    EXPECT_EQ(zero.MaxRadius(), 0.f);
}

TEST(Profile, UpperBoundIsNonIncreasingAndCoversTheProfile) {
    DiffusionProfile p =
        DiffusionProfile::Create(ProfileModel::BetterDipole, RefCoefficients(kRefMaterials[1]));
    RGB prev(INFINITY);
    for (float d = 0; d < 500; d = d * 1.1f + 0.01f) {
        RGB ub = p.RdUpperBound(d);
        for (int c = 0; c < 3; ++c) {
            EXPECT_LE(ub[c], prev[c]);
            for (float r = d; r < 2 * d + 1; r += 0.1f * (d + 0.1f))
                EXPECT_GE(double(ub[c]), p.RdDouble(r)[c]);
        }
        prev = ub;
    }
}

// ---- fitted profiles ------------------------------------------------------------------------
FittedProfileParams SkinGaussians() {
    // GPU Gems 3 three-layer skin sum of 6 Gaussians (d'Eon & Luebke, GPU Gems 3, ch. 14), variances in mm^2.
    FittedProfileParams p;
    p.model = FittedModel::GaussSum;
    const std::vector<double> v = {0.0064, 0.0484, 0.187, 0.567, 1.99, 7.41};
    p.channels[0] = {{0.233, 0.100, 0.118, 0.113, 0.358, 0.078}, v};
    p.channels[1] = {{0.455, 0.336, 0.198, 0.007, 0.004, 0}, v};
    p.channels[2] = {{0.649, 0.344, 0, 0.007, 0, 0}, v};
    p.eta = 1.4f;
    p.meanFreePath = RGB(0.5f);
    return p;
}

TEST(Fitted, GaussSumClosedFormsAndIntegral) {
    FittedProfileParams params = SkinGaussians();
    DiffusionProfile p = DiffusionProfile::FromFitted(params);
    EXPECT_EQ(p.Model(), ProfileModel::Fitted);
    for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (double w : params.channels[c].weights) sum += w;
        EXPECT_NEAR(p.TotalReflectanceDouble()[c], sum, 1e-15);
        double num = PlaneIntegral([&](double r) { return p.RdDouble(r)[c]; }, 0.1, sum);
        EXPECT_LT(RelErr(num, sum), 1e-8);
        // pointwise formula at r = 0.3
        double expect = 0;
        for (size_t i = 0; i < 6; ++i) {
            double vi = params.channels[c].scales[i];
            expect += params.channels[c].weights[i] * std::exp(-0.09 / (2 * vi)) /
                      (2 * std::numbers::pi * vi);
        }
        EXPECT_LT(RelErr(p.RdDouble(0.3)[c], expect), 1e-14);
        EXPECT_LT(RelErr(p.Rd(0.3f)[c], expect), 1e-5);
    }
    EXPECT_FLOAT_EQ(p.DiffuseMeanFreePath().r, std::sqrt(7.41f));
    EXPECT_FLOAT_EQ(p.MeanFreePath().g, 0.5f);
    EXPECT_FLOAT_EQ(p.Eta(), 1.4f);
}

TEST(Fitted, ExpSumAndBurley) {
    FittedProfileParams e;
    e.model = FittedModel::ExpSum;
    for (int c = 0; c < 3; ++c) e.channels[c] = {{0.3, 0.5}, {0.2 + c, 2.0}};
    DiffusionProfile pe = DiffusionProfile::FromFitted(e);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(pe.TotalReflectanceDouble()[c], 0.8, 1e-15);
        double num = PlaneIntegral([&](double r) { return pe.RdDouble(r)[c]; }, 0.1, 0.8);
        EXPECT_LT(RelErr(num, 0.8), 1e-8);
    }
    FittedProfileParams b;
    b.model = FittedModel::Burley;
    for (int c = 0; c < 3; ++c) b.channels[c] = {{0.7}, {1.5 * (c + 1)}};
    DiffusionProfile pb = DiffusionProfile::FromFitted(b);
    for (int c = 0; c < 3; ++c) {
        double d = 1.5 * (c + 1), A = 0.7;
        EXPECT_NEAR(pb.TotalReflectanceDouble()[c], A, 1e-15);
        auto burley = [&](double r) {
            return A * (std::exp(-r / d) + std::exp(-r / (3 * d))) / (8 * std::numbers::pi * d * r);
        };
        EXPECT_LT(RelErr(pb.RdDouble(0.5)[c], burley(0.5)), 1e-14);
        EXPECT_LT(RelErr(pb.Rd(0.5f)[c], burley(0.5)), 1e-5);
        EXPECT_LT(RelErr(pb.RdDouble(0)[c], burley(1e-2 * d)), 1e-14);  // clamped at r = 1e-2 d
        // the clamp removes ~0.25% of the analytic integral A
        double num = PlaneIntegral([&](double r) { return pb.RdDouble(r)[c]; }, d, A);
        EXPECT_LT(num, A);
        EXPECT_GT(num, A * (1 - 0.003));
        EXPECT_FLOAT_EQ(pb.DiffuseMeanFreePath()[c], float(d));
    }
}

TEST(Fitted, NonMonotoneFitKeepsAValidNonIncreasingBound) {
    // R = (1.5 e^{-r} - 2 e^{-2r}) / (2 pi): negative (clamped to 0) at 0, peaks, then decays.
    FittedProfileParams e;
    e.model = FittedModel::ExpSum;
    for (int c = 0; c < 3; ++c) e.channels[c] = {{1.5, -0.5}, {1.0, 0.5}};
    DiffusionProfile p = DiffusionProfile::FromFitted(e);
    EXPECT_EQ(p.RdDouble(0)[0], 0.0);
    EXPECT_GT(p.RdDouble(1)[0], 0.0);
    std::vector<double> rs;
    for (double r = 0; r < 60; r += 0.01) rs.push_back(r);
    std::vector<double> suffixMax(rs.size());
    double m = 0;
    for (size_t i = rs.size(); i-- > 0;) suffixMax[i] = m = std::max(m, p.RdDouble(rs[i])[0]);
    float prev = INFINITY;
    for (size_t i = 0; i < rs.size(); i += 7) {
        float ub = p.RdUpperBound(float(rs[i])).r;
        EXPECT_GE(double(ub), suffixMax[i]) << rs[i];
        EXPECT_LE(double(ub), suffixMax[i] * 1.2 + 1e-12) << rs[i];  // and reasonably tight
        EXPECT_LE(ub, prev);
        prev = ub;
    }
    float rmax = p.MaxRadius(1e-4f);
    // relative to R(0) = 0 the notion is degenerate; the bound at 0 is used (peak value)
    EXPECT_GT(rmax, 0.f);
    EXPECT_LT(p.RdDouble(rmax * 1.001)[0], 1e-4 * p.RdUpperBound(0).r);
}

TEST(Fitted, FloatAgreesWithDoubleAndIsSafeEverywhere) {
    std::vector<FittedProfileParams> all = {SkinGaussians()};
    FittedProfileParams e;
    e.model = FittedModel::ExpSum;
    for (int c = 0; c < 3; ++c) e.channels[c] = {{1.5, -0.5, 0.2}, {1.0, 0.5, 1e-3}};
    all.push_back(e);
    FittedProfileParams b;
    b.model = FittedModel::Burley;
    for (int c = 0; c < 3; ++c) b.channels[c] = {{c == 2 ? -0.1 : 0.9}, {1e-3 * (c + 1)}};
    all.push_back(b);
    for (const FittedProfileParams &params : all) {
        DiffusionProfile p = DiffusionProfile::FromFitted(params);
        ASSERT_NE(p.FittedParams(), nullptr);
        EXPECT_EQ(p.FittedParams()->model, params.model);
        for (double r = 0; r < 1e6; r = r * 1.07 + 1e-7) {
            RGB f = p.Rd(float(r));
            auto d = p.RdDouble(double(float(r)));
            for (int c = 0; c < 3; ++c) {
                ASSERT_TRUE(std::isfinite(f[c]) && f[c] >= 0);
                ASSERT_TRUE(std::isfinite(d[c]) && d[c] >= 0);
                if (d[c] >= FLT_MIN) {
                    EXPECT_LT(RelErr(f[c], d[c]), 1e-5) << int(params.model) << " r " << r;
                } else {
                    EXPECT_LE(std::abs(double(f[c]) - d[c]), 1.5e-45);
                }
                EXPECT_GE(double(p.RdUpperBound(float(r))[c]), d[c]) << r;
            }
        }
        EXPECT_EQ(p.Rd(INFINITY), RGB(0.f));
        EXPECT_EQ(p.Rd(NAN), RGB(0.f));
    }
    DiffusionProfile dip =
        DiffusionProfile::Create(ProfileModel::Dipole, RefCoefficients(kRefMaterials[0]));
    EXPECT_EQ(dip.FittedParams(), nullptr);
}

TEST(Fitted, InvalidParamsThrow) {
    FittedProfileParams p = SkinGaussians();
    p.channels[1].scales[2] = 0;
    EXPECT_THROW(DiffusionProfile::FromFitted(p), std::invalid_argument);
    p = SkinGaussians();
    p.channels[0].weights.pop_back();
    EXPECT_THROW(DiffusionProfile::FromFitted(p), std::invalid_argument);
    p = SkinGaussians();
    p.model = FittedModel::Burley;
    EXPECT_THROW(DiffusionProfile::FromFitted(p), std::invalid_argument);
    p = SkinGaussians();
    p.channels[2].weights[0] = NAN;
    EXPECT_THROW(DiffusionProfile::FromFitted(p), std::invalid_argument);
    p = SkinGaussians();
    p.meanFreePath.b = 0;
    EXPECT_THROW(DiffusionProfile::FromFitted(p), std::invalid_argument);
    p = SkinGaussians();
    p.eta = 0;
    EXPECT_THROW(DiffusionProfile::FromFitted(p), std::invalid_argument);
}

TEST(Profile, CopiesAreIndependentValues) {
    DiffusionProfile a = DiffusionProfile::FromFitted(SkinGaussians());
    DiffusionProfile b = a;
    a = DiffusionProfile::Create(ProfileModel::Dipole, RefCoefficients(kRefMaterials[0]));
    EXPECT_EQ(b.Model(), ProfileModel::Fitted);
    EXPECT_GT(b.Rd(0.1f).r, 0.f);
    EXPECT_EQ(a.Model(), ProfileModel::Dipole);
}

}  // namespace

// Fresnel reflectance, exact and fitted Fresnel moments, Jensen's F_dr, entry/exit factors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include <dms/diffusion/fresnel.h>
#include <dms/diffusion/profile.h>

#include "diffusion_reference_values.h"

namespace {

using namespace dms;
using dms_test::kRefMoments;

double RelErr(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

/// Independent brute-force internal moment: composite midpoint rule in mu over
/// FrDielectric(mu, 1/eta) (light inside the medium), with the TIR cut as a separate interval.
double BruteMoment(double eta, int n) {
    double muc = eta > 1 ? std::sqrt(1 - 1 / (eta * eta)) : 0;
    double sum = eta > 1 ? std::pow(muc, n + 1) / (n + 1) : 0;
    const int N = 400000;
    // mu = muc + (1 - muc) s^2 clusters points at the square-root singularity of the TIR edge.
    for (int i = 0; i < N; ++i) {
        double s = (i + 0.5) / N;
        double mu = muc + (1 - muc) * s * s;
        double jac = 2 * (1 - muc) * s;
        sum += FrDielectric(mu, 1 / eta) * std::pow(mu, n) * jac / N;
    }
    return sum;
}

TEST(FrDielectric, NormalIncidenceClosedForm) {
    for (double eta : {0.5, 0.8, 1.0, 1.3, 1.5, 2.5, 3.5}) {
        double r0 = (eta - 1) / (eta + 1);
        EXPECT_NEAR(FrDielectric(1, eta), r0 * r0, 1e-15) << eta;
        EXPECT_NEAR(FrDielectric(-1, eta), r0 * r0, 1e-15) << eta;  // other side: 1/eta, same R0
    }
}

TEST(FrDielectric, IndexMatchedIsZeroAndGrazingIsOne) {
    for (double c : {0.01, 0.3, 0.7, 1.0}) EXPECT_EQ(FrDielectric(c, 1.0), 0.0);
    for (double eta : {0.5, 1.3, 3.5}) EXPECT_NEAR(FrDielectric(0, eta), 1.0, 1e-15);
}

TEST(FrDielectric, TotalInternalReflection) {
    // Light inside glass (n = 1.5) going out: relative eta = 1/1.5; critical cos sqrt(1 - 1/1.5^2).
    double cosc = std::sqrt(1 - 1 / (1.5 * 1.5));
    EXPECT_EQ(FrDielectric(cosc * 0.999, 1 / 1.5), 1.0);
    EXPECT_LT(FrDielectric(cosc * 1.001, 1 / 1.5), 1.0);
    // Negative cosine flips the side: arriving from inside the eta = 1.5 medium.
    EXPECT_EQ(FrDielectric(-cosc * 0.999, 1.5), 1.0);
    EXPECT_DOUBLE_EQ(FrDielectric(-0.9, 1.5), FrDielectric(0.9, 1 / 1.5));
}

TEST(FrDielectric, ReciprocityAcrossTheBoundary) {
    // F_r is the same for the refracted pair (theta_i from outside, theta_t from inside).
    for (double eta : {1.3, 1.5, 2.5}) {
        for (double ci : {0.05, 0.3, 0.6, 0.95}) {
            double st = std::sqrt(1 - ci * ci) / eta;
            double ct = std::sqrt(1 - st * st);
            EXPECT_NEAR(FrDielectric(ci, eta), FrDielectric(ct, 1 / eta), 1e-13);
            EXPECT_NEAR(FtDielectric(ci, eta), 1 - FrDielectric(ci, eta), 1e-16);
        }
    }
}

TEST(FrDielectric, RangeAndInvalidEta) {
    for (double eta : {0.2, 0.5, 1.0, 1.0 + 1e-6, 1.3, 3.5, 10.0})
        for (int i = -100; i <= 100; ++i) {
            double f = FrDielectric(i / 100.0, eta);
            EXPECT_GE(f, 0);
            EXPECT_LE(f, 1);
        }
    EXPECT_TRUE(std::isnan(FrDielectric(0.5, 0)));
    EXPECT_TRUE(std::isnan(FrDielectric(0.5, -1)));
    EXPECT_TRUE(std::isnan(FrDielectric(0.5, std::nan(""))));
}

TEST(FresnelMoments, ExactMatchesReferenceTo1e9) {
    double maxDev = 0;
    for (const auto &ref : kRefMoments) {
        FresnelMoments m = ComputeFresnelMoments(ref.eta, MomentsMode::Exact);
        if (ref.eta == 1.0) {
            EXPECT_EQ(m.twoC1, 0.0);  // reference: 3.5e-57 (mpmath noise), exact value 0
            EXPECT_EQ(m.threeC2, 0.0);
            continue;
        }
        EXPECT_LT(RelErr(m.twoC1, ref.exact2C1), 1e-9) << ref.eta;
        EXPECT_LT(RelErr(m.threeC2, ref.exact3C2), 1e-9) << ref.eta;
        double aBetter = (1 + m.threeC2) / (1 - m.twoC1);
        EXPECT_LT(RelErr(aBetter, ref.aBetterExact), 1e-9) << ref.eta;
        maxDev = std::max({maxDev, RelErr(m.twoC1, ref.exact2C1), RelErr(m.threeC2, ref.exact3C2),
                           RelErr(aBetter, ref.aBetterExact)});
    }
    std::printf("[reference] fresnel_moments exact: max rel deviation %.3g\n", maxDev);
}

TEST(FresnelMoments, FitMatchesReference) {
    double maxDev = 0;
    for (const auto &ref : kRefMoments) {
        FresnelMoments m = ComputeFresnelMoments(ref.eta, MomentsMode::Fit);
        EXPECT_LT(RelErr(m.twoC1, ref.fit2C1), 1e-11) << ref.eta;
        EXPECT_LT(RelErr(m.threeC2, ref.fit3C2), 1e-9) << ref.eta;
        double aBetter = (1 + m.threeC2) / (1 - m.twoC1);
        EXPECT_LT(RelErr(aBetter, ref.aBetterFit), 1e-11) << ref.eta;
        EXPECT_LT(RelErr(JensenFdr(ref.eta), ref.fdr), 1e-12) << ref.eta;
        if (ref.eta >= 1) {
            double f = JensenFdr(ref.eta);
            EXPECT_LT(RelErr((1 + f) / (1 - f), ref.aClassicalJensen), 1e-12) << ref.eta;
        }
        maxDev = std::max({maxDev, RelErr(m.twoC1, ref.fit2C1), RelErr(m.threeC2, ref.fit3C2),
                           RelErr(aBetter, ref.aBetterFit), RelErr(JensenFdr(ref.eta), ref.fdr)});
    }
    // Just below 1 the eta < 1 branch is used.
    FresnelMoments below = ComputeFresnelMoments(std::nextafter(1.0, 0.0), MomentsMode::Fit);
    EXPECT_NEAR(below.twoC1, dms_test::kRefFitOtherBranch2C1, 1e-12);
    EXPECT_NEAR(below.threeC2, dms_test::kRefFitOtherBranch3C2, 1e-12);
    std::printf("[reference] fresnel_moments fit / F_dr / A: max rel deviation %.3g\n", maxDev);
}

TEST(FresnelMoments, ExactAgreesWithBruteForceOverTheHardEtas) {
    for (double eta : {0.5, 0.8, 1.0 + 1e-6, 1.01, 1.3, 1.5, 2.5, 3.5}) {
        FresnelMoments m = ComputeFresnelMoments(eta, MomentsMode::Exact);
        EXPECT_NEAR(m.twoC1, 2 * BruteMoment(eta, 1), 1e-8) << eta;
        EXPECT_NEAR(m.threeC2, 3 * BruteMoment(eta, 2), 1e-8) << eta;
        EXPECT_GE(m.twoC1, 0);
        EXPECT_LT(m.twoC1, 1);
        EXPECT_GE(m.threeC2, 0);
        EXPECT_LT(m.threeC2, 1);
    }
}

TEST(FresnelMoments, ExactIsContinuousAndMonotoneAboveOne) {
    // Exact 2C1 rises from 0 at eta = 1 (infinite slope; 2C1(1.01) = 0.0228 by quadrature).
    EXPECT_NEAR(ComputeFresnelMoments(1.01, MomentsMode::Exact).twoC1, 0.0228, 1e-4);
    double prev = 0;
    for (double eta = 1.0 + 1e-9; eta < 4; eta *= 1.01) {
        double v = ComputeFresnelMoments(eta, MomentsMode::Exact).twoC1;
        EXPECT_GE(v, prev) << eta;
        prev = v;
    }
    EXPECT_LT(ComputeFresnelMoments(1.0 + 1e-9, MomentsMode::Exact).twoC1, 1e-3);
    EXPECT_LT(ComputeFresnelMoments(1.0 - 1e-9, MomentsMode::Exact).twoC1, 1e-3);
}

TEST(FresnelMoments, FitsDivergeAboveTwoPointFiveButExactDoesNot) {
    EXPECT_GT(ComputeFresnelMoments(3.0, MomentsMode::Fit).twoC1, 1.0);  // 1.15388 (d'Eon & Irving 2011 fit)
    EXPECT_NEAR(ComputeFresnelMoments(3.0, MomentsMode::Exact).twoC1, 0.91958, 1e-5);
    EXPECT_NEAR(ComputeFresnelMoments(3.0, MomentsMode::Exact).threeC2, 0.88269, 1e-5);
    EXPECT_NEAR(ComputeFresnelMoments(2.5, MomentsMode::Exact).twoC1, 0.87550, 1e-5);
    EXPECT_NEAR(ComputeFresnelMoments(2.5, MomentsMode::Exact).threeC2, 0.82064, 1e-5);
}

TEST(FresnelMoments, InvalidEtaThrows) {
    EXPECT_THROW(ComputeFresnelMoments(0, MomentsMode::Exact), std::invalid_argument);
    EXPECT_THROW(ComputeFresnelMoments(-1.3, MomentsMode::Fit), std::invalid_argument);
    EXPECT_THROW(ComputeFresnelMoments(std::nan(""), MomentsMode::Exact), std::invalid_argument);
    EXPECT_THROW(ComputeFresnelMoments(INFINITY, MomentsMode::Exact), std::invalid_argument);
}

TEST(FresnelMoments, CacheIsThreadSafeAndDeterministic) {
    std::vector<double> etas;
    for (int i = 0; i < 200; ++i) etas.push_back(0.6 + 0.013 * i);
    std::vector<FresnelMoments> serial;
    for (double e : etas) serial.push_back(ComputeFresnelMoments(e, MomentsMode::Exact));
    std::vector<std::vector<FresnelMoments>> par(4, std::vector<FresnelMoments>(etas.size()));
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            for (size_t i = 0; i < etas.size(); ++i) {
                size_t j = (i * 7 + t * 13) % etas.size();
                par[t][j] = ComputeFresnelMoments(etas[j] + 1e-7, MomentsMode::Exact);  // misses
                par[t][j] = ComputeFresnelMoments(etas[j], MomentsMode::Exact);         // hits
            }
        });
    for (auto &th : threads) th.join();
    for (int t = 0; t < 4; ++t)
        for (size_t i = 0; i < etas.size(); ++i) {
            EXPECT_EQ(par[t][i].twoC1, serial[i].twoC1);
            EXPECT_EQ(par[t][i].threeC2, serial[i].threeC2);
        }
}

/// Hemispherical integral of f(cos) cos over the outgoing hemisphere: 2 pi int_0^1 f(mu) mu dmu.
template <typename F>
double HemisphereCosIntegral(const F &f) {
    const int N = 200000;
    double sum = 0;
    for (int i = 0; i < N; ++i) {
        double mu = (i + 0.5) / N;
        sum += f(mu) * mu;
    }
    return 2 * std::numbers::pi * sum / N;
}

TEST(ExitFactor, NormalizedIntegratesToOneJensenToOneMinusExternal2C1) {
    for (double eta : {0.8, 1.0, 1.3, 1.5, 2.5}) {
        MediumCoefficientsDouble c;
        c.sigma_a = {0.01, 0.01, 0.01};
        c.sigma_s_prime = {1, 1, 1};
        c.eta = eta;
        DiffusionProfile p = DiffusionProfile::Create(ProfileModel::BetterDipole, c);
        double ext2C1 = ComputeFresnelMoments(1 / eta, MomentsMode::Exact).twoC1;
        EXPECT_NEAR(p.ExitNormalizationConstant(), 1 - ext2C1, 1e-6);
        double norm = HemisphereCosIntegral(
            [&](double mu) { return ExitFactor(p, float(mu), ExitNormalization::Normalized); });
        double jensen = HemisphereCosIntegral(
            [&](double mu) { return ExitFactor(p, float(mu), ExitNormalization::Jensen); });
        EXPECT_NEAR(norm, 1.0, 2e-5) << eta;
        EXPECT_NEAR(jensen, 1 - ext2C1, 2e-5) << eta;
        // Entry transmittance from outside is F_t(eta, cos) and its cosine-weighted hemispherical
        // average is 1 - 2C1(1/eta) as well.
        double entry = HemisphereCosIntegral([&](double mu) {
                           return EntryTransmittance(float(eta), float(mu));
                       }) / std::numbers::pi;
        EXPECT_NEAR(entry, 1 - ext2C1, 2e-5) << eta;
    }
}

TEST(ExitFactor, IndexMatchedIsOneOverPi) {
    MediumCoefficients c{RGB(0.1f), RGB(1.f), 1.0f};
    DiffusionProfile p = DiffusionProfile::Create(ProfileModel::BetterDipole, c);
    for (float mu : {0.1f, 0.5f, 1.f}) {
        EXPECT_FLOAT_EQ(ExitFactor(p, mu, ExitNormalization::Jensen), float(std::numbers::inv_pi));
        EXPECT_FLOAT_EQ(ExitFactor(p, mu, ExitNormalization::Normalized),
                        float(std::numbers::inv_pi));
        EXPECT_FLOAT_EQ(EntryTransmittance(1.f, mu), 1.f);
    }
}

}  // namespace

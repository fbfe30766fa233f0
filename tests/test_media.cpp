// Measured media tables (Jensen 2001, Narasimhan 2006 as in pbrt-v4), scale convention and the
// coefficient <-> appearance conversions.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include <dms/diffusion/media.h>

namespace {

using namespace dms;

double RelErr(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST(MeasuredMedia, TableHasThePbrtNamesOnceEach) {
    auto media = MeasuredMedia();
    EXPECT_EQ(media.size(), 47u);  // 12 Jensen + 35 Narasimhan
    std::set<std::string> names;
    for (const auto &m : media) EXPECT_TRUE(names.insert(std::string(m.name)).second) << m.name;
    for (const char *n : {"Apple", "Chicken1", "Chicken2", "Cream", "Ketchup", "Marble", "Potato",
                          "Skimmilk", "Skin1", "Skin2", "Spectralon", "Wholemilk", "Lowfat Milk",
                          "Regular Milk", "Espresso", "Coke", "Merlot",
                          "Head & Shoulders Shampoo", "Pacific Ocean Surface Water"})
        EXPECT_TRUE(FindMeasuredMedium(n).has_value()) << n;
    EXPECT_FALSE(FindMeasuredMedium("marble").has_value());  // exact names
    EXPECT_FALSE(FindMeasuredMedium("Unobtainium").has_value());
    EXPECT_FALSE(FindMeasuredMedium("").has_value());
}

TEST(MeasuredMedia, RowsMatchTheCsv) {
    // Published rows (mm^-1; Jensen et al. 2001 Fig. 5, Narasimhan et al. 2006): Marble, Ketchup, Regular Milk, Spectralon.
    auto marble = *FindMeasuredMedium("Marble");
    EXPECT_EQ(marble.sigma_a64, (std::array<double, 3>{0.0021, 0.0041, 0.0071}));
    EXPECT_EQ(marble.sigma_s_prime64, (std::array<double, 3>{2.19, 2.62, 3.0}));
    EXPECT_FLOAT_EQ(marble.eta, 1.5f);  // Marble's eta in Jensen et al. 2001
    EXPECT_EQ(marble.eta64, 1.5);
    auto ketchup = *FindMeasuredMedium("Ketchup");
    EXPECT_EQ(ketchup.sigma_a, RGB(0.061f, 0.97f, 1.45f));
    EXPECT_EQ(ketchup.sigma_s_prime, RGB(0.18f, 0.07f, 0.03f));
    EXPECT_FLOAT_EQ(ketchup.eta, 1.3f);
    auto milk = *FindMeasuredMedium("Regular Milk");
    EXPECT_EQ(milk.sigma_a64, (std::array<double, 3>{0.0015333, 0.0046, 0.019933}));
    EXPECT_EQ(milk.sigma_s_prime64, (std::array<double, 3>{4.5513, 5.8294, 7.136}));
    EXPECT_EQ(milk.eta64, 1.33);
    auto spectralon = *FindMeasuredMedium("Spectralon");
    EXPECT_EQ(spectralon.sigma_a, RGB(0.f));
    for (const auto &m : MeasuredMedia()) {
        const bool jensen = std::string(m.source).rfind("Jensen", 0) == 0;
        EXPECT_TRUE(jensen || std::string(m.source).rfind("Narasimhan", 0) == 0) << m.name;
        if (!jensen) {
            EXPECT_EQ(m.eta64, 1.33) << m.name;
        } else if (m.name != "Marble") {
            EXPECT_EQ(m.eta64, 1.3) << m.name;
        }
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(m.sigma_a[c], float(m.sigma_a64[c]));
            EXPECT_EQ(m.sigma_s_prime[c], float(m.sigma_s_prime64[c]));
        }
    }
}

TEST(MeasuredMedia, UnreducedNarasimhanReducesToThePbrtValues) {
    // Mitsuba's unreduced rows (sigma_s and g) times (1 - g) reproduce the pbrt-v4 reduced values
    // to ~1e-4 relative.
    struct Row {
        const char *name;
        RGB sigma_s, g;
    };
    const Row rows[] = {
        {"Regular Milk", RGB(18.2052f, 20.3826f, 22.3698f), RGB(0.75f, 0.714f, 0.681f)},
        {"Lowfat Milk", RGB(13.1157f, 15.4445f, 17.9572f), RGB(0.932f, 0.902f, 0.859f)},
        {"Espresso", RGB(7.78262f, 8.1305f, 8.53875f), RGB(0.907f, 0.896f, 0.88f)},
    };
    for (const Row &r : rows) {
        auto m = *FindMeasuredMedium(r.name);
        MediumCoefficients c = FromScatteringAndAnisotropy(m.sigma_a, r.sigma_s, r.g, 1.33f);
        for (int i = 0; i < 3; ++i)
            EXPECT_LT(RelErr(c.sigma_s_prime[i], m.sigma_s_prime[i]), 2e-3) << r.name << i;
        EXPECT_EQ(c.sigma_a, m.sigma_a);
    }
    EXPECT_THROW(FromScatteringAndAnisotropy(RGB(0.1f), RGB(1.f), RGB(1.f), 1.3f),
                 std::invalid_argument);
    EXPECT_THROW(FromScatteringAndAnisotropy(RGB(-0.1f), RGB(1.f), RGB(0.f), 1.3f),
                 std::invalid_argument);
    EXPECT_EQ(ReducedScattering(RGB(2.f), RGB(0.5f, 0.f, -0.5f)), RGB(1.f, 2.f, 3.f));
}

TEST(MeasuredMedia, ScaleConvention) {
    auto m = *FindMeasuredMedium("Skin1");
    MediumCoefficients c = ScaleCoefficients(m, 1000.f);  // scene in metres
    EXPECT_FLOAT_EQ(c.sigma_a.r, 32.f);
    EXPECT_FLOAT_EQ(c.sigma_s_prime.b, 1010.f);
    EXPECT_FLOAT_EQ(c.eta, 1.3f);
    MediumCoefficientsDouble d = ScaleCoefficientsDouble(m, 1000);
    EXPECT_DOUBLE_EQ(d.sigma_a[1], 170);
    EXPECT_EQ(d.eta, 1.3);
    EXPECT_THROW(ScaleCoefficients(m, 0.f), std::invalid_argument);
    EXPECT_THROW(ScaleCoefficientsDouble(m, -1), std::invalid_argument);
    // R_d scales as scale^2 at r / scale; the total is invariant.
    auto p1 = DiffusionProfile::Create(ProfileModel::BetterDipole, ScaleCoefficientsDouble(m, 1));
    auto p2 =
        DiffusionProfile::Create(ProfileModel::BetterDipole, ScaleCoefficientsDouble(m, 1000));
    for (int i = 0; i < 3; ++i) {
        EXPECT_LT(RelErr(p2.RdDouble(0.5e-3)[i], 1e6 * p1.RdDouble(0.5)[i]), 1e-12);
        EXPECT_LT(RelErr(p2.TotalReflectanceDouble()[i], p1.TotalReflectanceDouble()[i]), 1e-12);
    }
}

TEST(MeasuredMedia, EveryMediumGivesASafeProfile) {
    for (const auto &m : MeasuredMedia())
        for (ProfileModel model : {ProfileModel::Dipole, ProfileModel::BetterDipole})
            for (MomentsMode mode : {MomentsMode::Exact, MomentsMode::Fit}) {
                auto p = DiffusionProfile::Create(model, ScaleCoefficientsDouble(m, 1), mode);
                for (int c = 0; c < 3; ++c) {
                    double t = p.TotalReflectanceDouble()[c];
                    EXPECT_TRUE(t >= 0 && t <= 1) << m.name;
                }
                for (float r : {0.f, 0.1f, 1.f, 10.f, 1000.f}) {
                    RGB v = p.Rd(r);
                    EXPECT_TRUE(IsFinite(v) && v.r >= 0 && v.g >= 0 && v.b >= 0) << m.name;
                }
                EXPECT_TRUE(std::isfinite(p.MaxRadius())) << m.name;
            }
}

TEST(MeasuredMedia, JensenTotalsAsRecomputedInTheNotes) {
    // Jensen et al. 2001 Fig. 5: classical totals with Jensen's F_dr. Marble at eta 1.5: 0.830, 0.791,
    // 0.753;
    // Chicken1 at 1.3 (pbrt's sigma_a): 0.314, 0.156, 0.126.
    auto marble = DiffusionProfile::Create(
        ProfileModel::Dipole, ScaleCoefficientsDouble(*FindMeasuredMedium("Marble"), 1),
        MomentsMode::Fit);
    EXPECT_NEAR(marble.TotalReflectanceDouble()[0], 0.830, 5e-4);
    EXPECT_NEAR(marble.TotalReflectanceDouble()[1], 0.791, 5e-4);
    EXPECT_NEAR(marble.TotalReflectanceDouble()[2], 0.753, 5e-4);
    auto chicken = DiffusionProfile::Create(
        ProfileModel::Dipole, ScaleCoefficientsDouble(*FindMeasuredMedium("Chicken1"), 1),
        MomentsMode::Fit);
    EXPECT_NEAR(chicken.TotalReflectanceDouble()[0], 0.314, 5e-4);
    EXPECT_NEAR(chicken.TotalReflectanceDouble()[1], 0.156, 5e-4);
    EXPECT_NEAR(chicken.TotalReflectanceDouble()[2], 0.126, 5e-4);
}

TEST(DiffuseInversion, RoundTripsBothModelsAndBothMfpKinds) {
    for (ProfileModel model : {ProfileModel::Dipole, ProfileModel::BetterDipole})
        for (MeanFreePathKind kind : {MeanFreePathKind::Transport, MeanFreePathKind::Diffuse})
            for (const char *name : {"Marble", "Skin1", "Ketchup", "Regular Milk", "Cream"}) {
                DiffuseInversionOptions o;
                o.model = model;
                o.mfpKind = kind;
                MediumCoefficientsDouble c = ScaleCoefficientsDouble(*FindMeasuredMedium(name), 1);
                DiffuseAppearance a = DiffuseFromCoefficients(c, o);
                MediumCoefficientsDouble back = CoefficientsFromDiffuse(a.albedo, a.mfp, c.eta, o);
                for (int i = 0; i < 3; ++i) {
                    // ill-conditioned near alpha' -> 0 (R ~ alpha'^2): compare coefficients loosely
                    // there and the forward appearance tightly everywhere.
                    EXPECT_LT(RelErr(back.sigma_s_prime[i], c.sigma_s_prime[i]), 1e-6) << name;
                    EXPECT_LT(RelErr(back.sigma_a[i], c.sigma_a[i]), 1e-6) << name;
                }
                DiffuseAppearance again = DiffuseFromCoefficients(back, o);
                for (int i = 0; i < 3; ++i) {
                    EXPECT_LT(RelErr(again.albedo[i], a.albedo[i]), 1e-12) << name;
                    EXPECT_LT(RelErr(again.mfp[i], a.mfp[i]), 1e-12) << name;
                }
            }
}

TEST(DiffuseInversion, EdgesAndErrors) {
    DiffuseInversionOptions o;
    auto c = CoefficientsFromDiffuse({0, 1, 0.5}, {1, 2, 3}, 1.3, o);
    EXPECT_EQ(c.sigma_s_prime[0], 0);  // albedo 0 -> alpha' = 0
    EXPECT_DOUBLE_EQ(c.sigma_a[0], 1);
    EXPECT_EQ(c.sigma_a[1], 0);  // albedo 1 -> alpha' = 1 (Transport mfp)
    EXPECT_DOUBLE_EQ(c.sigma_s_prime[1], 0.5);
    EXPECT_DOUBLE_EQ(c.sigma_a[2] + c.sigma_s_prime[2], 1 / 3.0);
    // the total as a function of alpha' is what gets inverted
    double alpha = c.sigma_s_prime[2] / (c.sigma_a[2] + c.sigma_s_prime[2]);
    EXPECT_NEAR(TotalReflectanceFromAlbedo(alpha, 1.3, ProfileModel::BetterDipole), 0.5, 1e-12);
    o.mfpKind = MeanFreePathKind::Diffuse;
    auto d = CoefficientsFromDiffuse({1, 1, 1}, {1, 1, 1}, 1.3, o);
    EXPECT_GT(d.sigma_a[0], 0);  // alpha' capped below 1 so that 1/sigma_tr is finite
    EXPECT_THROW(CoefficientsFromDiffuse({1.5, 0, 0}, {1, 1, 1}, 1.3, o), std::invalid_argument);
    EXPECT_THROW(CoefficientsFromDiffuse({0.5, 0.5, 0.5}, {0, 1, 1}, 1.3, o),
                 std::invalid_argument);
    EXPECT_THROW(CoefficientsFromDiffuse({0.5, 0.5, 0.5}, {1, 1, 1}, 0, o), std::invalid_argument);
    o.model = ProfileModel::Fitted;
    EXPECT_THROW(CoefficientsFromDiffuse({0.5, 0.5, 0.5}, {1, 1, 1}, 1.3, o),
                 std::invalid_argument);
    EXPECT_THROW(TotalReflectanceFromAlbedo(1.5, 1.3, ProfileModel::Dipole), std::invalid_argument);
}

}  // namespace

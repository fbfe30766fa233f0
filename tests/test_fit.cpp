// Tests of issue 7: the Ceres fits of compact profiles (apps/fit/fitting.h, profile_fit_job.h),
// the appearance inversion (inversion.h), the profile files (dms/diffusion/profile_io.h) and, in the App*
// tests, the built dms_fit binary.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <numeric>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <dms/diffusion/media.h>
#include <dms/diffusion/profile.h>
#include <dms/diffusion/profile_io.h>

#include "fit_args.h"
#include "fitting.h"
#include "inversion.h"
#include "profile_fit_job.h"

namespace {

using namespace dms;
using namespace dms::fit;

constexpr double kPi = std::numbers::pi;

/// A job for user coefficients (1/scene-unit), all three channels given.
FitJob CoefficientJob(std::array<double, 3> sigma_a, std::array<double, 3> sigma_sp, double eta,
                      FitModel model, int terms = -1) {
    FitJob job;
    job.coefficients.sigma_a = sigma_a;
    job.coefficients.sigma_s_prime = sigma_sp;
    job.coefficients.eta = eta;
    job.options.model = model;
    job.options.terms = terms > 0 ? terms : DefaultTerms(model);
    return job;
}

/// Everything a result reports is finite (the "never NaN" requirement).
void ExpectAllFinite(const FitJobResult &r) {
    for (int c = 0; c < 3; ++c) {
        const ChannelFit &f = r.fits[c];
        for (double v : {f.maxRelError, f.rmsRelError, f.energyRelError, f.rhoMin, f.rhoMax,
                         f.total})
            EXPECT_TRUE(std::isfinite(v)) << "channel " << c;
        for (double w : f.weights) EXPECT_TRUE(std::isfinite(w));
        for (double s : f.scales) EXPECT_TRUE(std::isfinite(s) && s > 0);
    }
}

double SumOf(const std::vector<double> &v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// ---- the fitting core --------------------------------------------------------------------------

TEST(FitChannel, RecoversAnExactExponentialSum) {
    const double w[3] = {0.2, 0.3, 0.1}, s[3] = {0.3, 2, 10};
    ChannelTarget t{[&](double r) {
                        double v = 0;
                        for (int i = 0; i < 3; ++i)
                            v += w[i] * std::exp(-r / s[i]) / (2 * kPi * s[i] * s[i]);
                        return v;
                    },
                    0.6};
    FitOptions o;
    o.model = FitModel::ExpSum;
    o.terms = 3;
    ChannelFit f = FitChannel(t, o);
    ASSERT_TRUE(f.usable);
    ASSERT_EQ(f.weights.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(f.weights[i], w[i], 1e-7);
        EXPECT_NEAR(f.scales[i] / s[i], 1, 1e-7);
    }
    EXPECT_LT(f.maxRelError, 1e-8);
    EXPECT_NEAR(f.energyRelError, 0, 1e-14);
}

TEST(FitChannel, RecoversAnExactGaussianSum) {
    const double w[2] = {0.25, 0.5}, v[2] = {0.1, 3};
    ChannelTarget t{[&](double r) {
                        return w[0] * std::exp(-r * r / (2 * v[0])) / (2 * kPi * v[0]) +
                               w[1] * std::exp(-r * r / (2 * v[1])) / (2 * kPi * v[1]);
                    },
                    0.75};
    FitOptions o;
    o.model = FitModel::GaussSum;
    o.terms = 2;
    ChannelFit f = FitChannel(t, o);
    ASSERT_TRUE(f.usable);
    EXPECT_NEAR(f.weights[0], 0.25, 1e-7);
    EXPECT_NEAR(f.scales[1] / 3, 1, 1e-7);
    EXPECT_LT(f.maxRelError, 1e-8);
}

TEST(FitChannel, EnclosingRadiusMatchesTheClosedFormCdf) {
    // One exponential term: enclosed fraction F(r) = 1 - (1 + r/s) e^{-r/s}.
    const double s = 0.7;
    ChannelTarget t{[&](double r) { return 0.4 * std::exp(-r / s) / (2 * kPi * s * s); }, 0.4};
    for (double frac : {1e-3, 0.5, 0.999}) {
        const double r = EnclosingRadius(t, frac);
        const double F = 1 - (1 + r / s) * std::exp(-r / s);
        EXPECT_NEAR(F, frac, 2e-4 * frac + 1e-6) << frac;
    }
}

TEST(FitChannel, ModelsIntegrateToTheirWeights) {
    // Numeric integral of 2 pi r R over the plane equals sum w (the energy convention).
    for (FitModel m : {FitModel::Burley, FitModel::ExpSum, FitModel::GaussSum}) {
        std::vector<double> w = m == FitModel::Burley ? std::vector<double>{0.7}
                                                       : std::vector<double>{0.3, 0.4};
        std::vector<double> s = m == FitModel::Burley ? std::vector<double>{1.3}
                                                       : std::vector<double>{0.5, 2.0};
        double sum = 0;
        const double h = 1e-3;
        for (double x = std::log(1e-7); x < std::log(1e4); x += h) {
            const double r = std::exp(x);
            sum += 2 * kPi * r * r * EvaluateModel(m, w, s, r) * h;
        }
        EXPECT_NEAR(sum, SumOf(w), 2e-4) << FitModelName(m);
    }
}

TEST(FitChannel, RejectsInvalidOptions) {
    ChannelTarget t{[](double) { return 1.0; }, 0.5};
    FitOptions o;
    o.terms = 9;
    EXPECT_THROW(FitChannel(t, o), std::invalid_argument);
    o.terms = 2;
    o.model = FitModel::Burley;
    EXPECT_THROW(FitChannel(t, o), std::invalid_argument);
    FitOptions ok;
    ChannelTarget bad{[](double) { return 1.0; }, std::nan("")};
    EXPECT_THROW(FitChannel(bad, ok), std::invalid_argument);
}

// ---- fits to the better dipole ------------------------------------------------------------------

TEST(FitJob, MarbleGaussSumIsAccurateAndKeepsEnergy) {
    FitJob job;
    auto m = FindMeasuredMedium("Marble");
    ASSERT_TRUE(m);
    job.medium = "Marble";
    job.coefficients = ScaleCoefficientsDouble(*m, 1);
    job.lengthUnit = "mm";
    job.options.model = FitModel::GaussSum;
    job.options.terms = 8;
    FitJobResult r = RunFitJob(job);
    ASSERT_TRUE(r.ok) << r.message;
    ExpectAllFinite(r);
    const DiffusionProfile ref = DiffusionProfile::Create(ProfileModel::BetterDipole, job.coefficients);
    const auto totals = ref.TotalReflectanceDouble();
    for (int c = 0; c < 3; ++c) {
        const ProfileFileChannel &ch = r.file.channels[c];
        EXPECT_NEAR(SumOf(ch.weights) / totals[c], 1, 1e-12);
        EXPECT_LT(ch.quality.maxRelError, 0.02);
        // Independent spot check in mm: the file's parameters against the library's dipole.
        const double rr = std::sqrt(ch.quality.radiusMin * ch.quality.radiusMax);
        const double fit = EvaluateModel(FitModel::GaussSum, ch.weights, ch.scales, rr);
        EXPECT_NEAR(fit / ref.RdDouble(rr)[c], 1, ch.quality.maxRelError * 1.01 + 1e-9);
        // The library's evaluation of the same parameters agrees with the fit's own measure.
        EXPECT_NEAR(r.libraryMaxRelError[c], ch.quality.maxRelError,
                    1e-6 + 0.02 * ch.quality.maxRelError);
        EXPECT_DOUBLE_EQ(ch.meanFreePath, 1 / (m->sigma_a64[c] + m->sigma_s_prime64[c]));
    }
}

TEST(FitJob, FitsScaleExactlyWithTheMeanFreePath) {
    // Optical units: scaling the coefficients by k scales lengths by 1/k, weights unchanged.
    // Powers of two keep alpha' bit-identical, so the fits must be exactly the same; for 1e-4 and
    // 1e4 (mean free paths 1e4 and 1e-4) alpha' differs in the last bit, so the fitted profiles
    // agree to solver tolerance.
    // (Exponential fits have several nearly equal local minima, so a 1-ulp change of alpha' may
    // select another one: the inexact case checks the profiles within the fits' own errors.)
    for (FitModel model : {FitModel::GaussSum, FitModel::ExpSum}) {
        const std::array<double, 3> sa{0.01, 0.05, 0.2}, ss{1, 1, 1};
        FitJob job = CoefficientJob(sa, ss, 1.3, model, 4);
        job.maxRelError = 1;
        FitJobResult base = RunFitJob(job);
        ASSERT_TRUE(base.ok) << base.message;
        for (double k : {0x1p-13, 0x1p13, 1e-4, 1e4}) {
            const bool exact = k == 0x1p-13 || k == 0x1p13;
            for (int c = 0; c < 3; ++c) {
                job.coefficients.sigma_a[c] = sa[c] * k;
                job.coefficients.sigma_s_prime[c] = ss[c] * k;
            }
            FitJobResult r = RunFitJob(job);
            ASSERT_TRUE(r.ok) << r.message;
            const double f = model == FitModel::GaussSum ? 1 / (k * k) : 1 / k;
            for (int c = 0; c < 3; ++c) {
                const ProfileFileChannel &a = r.file.channels[c], &b = base.file.channels[c];
                if (exact) {
                    EXPECT_EQ(a.weights, b.weights);
                    for (size_t i = 0; i < a.scales.size(); ++i)
                        EXPECT_EQ(a.scales[i], b.scales[i] * f);
                }
                for (double rho : {0.1, 1.0, 5.0}) {  // the profiles, in optical radii
                    const double va = EvaluateModel(model, a.weights, a.scales, rho / k) / (k * k);
                    const double vb = EvaluateModel(model, b.weights, b.scales, rho);
                    const double bound = r.fits[c].maxRelError + base.fits[c].maxRelError;
                    EXPECT_NEAR(va / vb, 1, exact ? 1e-13 : 1.01 * bound) << k << " " << rho;
                }
                EXPECT_NEAR(r.fits[c].maxRelError, base.fits[c].maxRelError, exact ? 0 : 0.01);
            }
        }
    }
}

TEST(FitJob, HardCaseAlbedoNearZero) {
    // alpha' = 1e-6: R_d ~ 1e-12, the profile lives within ~1 mfp.
    FitJobResult r =
        RunFitJob(CoefficientJob({1 - 1e-6, 1 - 1e-6, 1 - 1e-6}, {1e-6, 1e-6, 1e-6}, 1.3,
                                 FitModel::GaussSum));
    ASSERT_TRUE(r.ok) << r.message;
    ExpectAllFinite(r);
    EXPECT_GT(r.fits[0].total, 0);
    EXPECT_LT(r.fits[0].total, 1e-10);
    EXPECT_LT(r.fits[0].maxRelError, 0.01);
    EXPECT_NEAR(SumOf(r.fits[0].weights) / r.fits[0].total, 1, 1e-12);
}

TEST(FitJob, HardCaseAlbedoNearOne) {
    // alpha' = 1 - 1e-6: a power-law tail over ~4 decades. 8 Gaussians miss the 5% default
    // (measured ~7%): a clear failure, not a silent bad fit; exponentials meet their tolerance.
    auto job = CoefficientJob({1e-6, 1e-6, 1e-6}, {1 - 1e-6, 1 - 1e-6, 1 - 1e-6}, 1.3,
                              FitModel::GaussSum);
    FitJobResult g = RunFitJob(job);
    ExpectAllFinite(g);
    if (!g.ok) EXPECT_NE(g.message.find("max relative error"), std::string::npos) << g.message;
    else EXPECT_LE(g.fits[0].maxRelError, 0.05);
    job.options.model = FitModel::ExpSum;
    job.options.terms = 6;
    FitJobResult e = RunFitJob(job);
    ASSERT_TRUE(e.ok) << e.message;
    EXPECT_LT(e.fits[0].maxRelError, 0.15);
    EXPECT_NEAR(SumOf(e.fits[0].weights) / e.fits[0].total, 1, 1e-12);
}

TEST(FitJob, HardCaseSigmaAZeroChannel) {
    // Spectralon-like: sigma_a = 0 (alpha' = 1, total exactly 1, R ~ r^-3 tail). Over the default
    // 99.9% range 8 Gaussians are outside 5% and the job fails with a message; over 99% they fit.
    auto job = CoefficientJob({0, 0.01, 0.01}, {10, 10, 10}, 1.3, FitModel::GaussSum);
    FitJobResult r = RunFitJob(job);
    ExpectAllFinite(r);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.message.find("channel R: max relative error"), std::string::npos) << r.message;
    EXPECT_EQ(r.message.find("channel G"), std::string::npos) << r.message;
    EXPECT_NEAR(r.fits[0].total, 1, 1e-12);
    job.options.energyHigh = 0.99;
    FitJobResult n = RunFitJob(job);
    ASSERT_TRUE(n.ok) << n.message;
    EXPECT_NEAR(SumOf(n.fits[0].weights), 1, 1e-12);
}

TEST(FitJob, HardCaseEtaOneAndBelowOne) {
    for (double eta : {1.0, 0.75}) {
        FitJobResult r =
            RunFitJob(CoefficientJob({0.001, 0.05, 0.5}, {1, 1, 1}, eta, FitModel::GaussSum));
        ASSERT_TRUE(r.ok) << "eta " << eta << ": " << r.message;
        ExpectAllFinite(r);
        for (int c = 0; c < 3; ++c) EXPECT_LT(r.fits[c].maxRelError, 0.02);
    }
}

TEST(FitJob, ZeroScatteringChannelIsAnExactZeroProfile) {
    // sigma_s' = 0 (Coke's blue channel): R_d == 0, zero weights, no solve.
    FitJobResult r = RunFitJob(CoefficientJob({0.1, 0.1, 0.2}, {1, 1, 0}, 1.33, FitModel::GaussSum));
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_TRUE(r.fits[2].zero);
    EXPECT_EQ(SumOf(r.file.channels[2].weights), 0);
    EXPECT_TRUE(r.file.IsValid(nullptr));
}

TEST(FitJob, NoMediumIsAnError) {
    EXPECT_THROW(RunFitJob(CoefficientJob({0, 0.1, 0.1}, {0, 1, 1}, 1.3, FitModel::GaussSum)),
                 std::invalid_argument);
}

TEST(FitJob, BurleyKeepsTheTotalExactly) {
    FitJobResult r = RunFitJob(CoefficientJob({0.01, 0.1, 1}, {1, 1, 1}, 1.3, FitModel::Burley));
    ASSERT_TRUE(r.ok) << r.message;
    for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(r.fits[c].weights.size(), 1u);
        EXPECT_DOUBLE_EQ(r.fits[c].weights[0], r.fits[c].total);
        EXPECT_LT(r.fits[c].rmsRelError, 5.0);
    }
}

// ---- inversion ------------------------------------------------------------------------------------

TEST(Inversion, RoundTripsOverTheHardCases) {
    for (MeanFreePathKind kind : {MeanFreePathKind::Transport, MeanFreePathKind::Diffuse})
        for (double eta : {0.75, 1.0, 1.3, 2.5})
            for (std::array<double, 3> albedo : {std::array<double, 3>{1e-6, 0.01, 0.5},
                                                 std::array<double, 3>{0.9, 0.99, 1 - 1e-6}}) {
                const std::array<double, 3> mfp{1e-4, 1, 1e4};
                InversionResult r = InvertAppearance(albedo, mfp, eta, kind);
                ASSERT_TRUE(r.ok) << r.message;
                for (int c = 0; c < 3; ++c) {
                    const InversionChannel &ch = r.channels[c];
                    EXPECT_TRUE(std::isfinite(ch.sigma_a) && ch.sigma_a > 0);
                    EXPECT_TRUE(std::isfinite(ch.sigma_s_prime) && ch.sigma_s_prime > 0);
                    // The library's own total at the solution matches the target (built from
                    // sigma_a, sigma_s' directly: 1 - alpha' ~ 1e-13 is not representable as
                    // alpha').
                    MediumCoefficientsDouble mc;
                    mc.eta = eta;
                    mc.sigma_a = {ch.sigma_a, ch.sigma_a, ch.sigma_a};
                    mc.sigma_s_prime = {ch.sigma_s_prime, ch.sigma_s_prime, ch.sigma_s_prime};
                    const double R =
                        DiffusionProfile::Create(ProfileModel::BetterDipole, mc)
                            .TotalReflectanceDouble()[0];
                    EXPECT_LE(std::abs(R - albedo[c]),
                              1e-8 * std::min(albedo[c], 1 - albedo[c]) + 1e-15);
                    EXPECT_LE(ch.mfpRelError, 1e-12);
                    if (kind == MeanFreePathKind::Transport) {  // the library's bisection agrees
                        EXPECT_NEAR(ch.alphaPrime, ch.alphaPrimeBisection,
                                    1e-9 * (1 - ch.alphaPrime) + 1e-15);
                    }
                }
            }
}

TEST(Inversion, EndPointsAreExact) {
    InversionResult r = InvertAppearance({0, 1, 0.5}, {2, 2, 2}, 1.3, MeanFreePathKind::Transport);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.channels[0].sigma_s_prime, 0);
    EXPECT_EQ(r.channels[1].sigma_a, 0);
    EXPECT_DOUBLE_EQ(r.channels[1].sigma_s_prime, 0.5);
    EXPECT_THROW(InvertAppearance({1, 0.5, 0.5}, {1, 1, 1}, 1.3, MeanFreePathKind::Diffuse),
                 std::invalid_argument);
    EXPECT_THROW(InvertAppearance({1.5, 0.5, 0.5}, {1, 1, 1}, 1.3, MeanFreePathKind::Transport),
                 std::invalid_argument);
    EXPECT_THROW(InvertAppearance({0.5, 0.5, 0.5}, {0, 1, 1}, 1.3, MeanFreePathKind::Transport),
                 std::invalid_argument);
}

// ---- profile files --------------------------------------------------------------------------------

ProfileFile SampleFile() {
    ProfileFile f;
    f.model = FittedModel::ExpSum;
    f.eta = 1.33;
    f.medium = "Test";
    f.lengthUnit = "mm";
    f.generator = "test";
    for (int c = 0; c < 3; ++c) {
        f.channels[c].weights = {0.1 + c, 0.2};
        f.channels[c].scales = {0.3, 1.0 / 3.0};
        f.channels[c].meanFreePath = 0.1 * (c + 1);
        f.channels[c].quality.termination = "CONVERGENCE";
        f.channels[c].quality.maxRelError = 0.01;
        f.channels[c].quality.radiusMin = 1e-3;
        f.channels[c].quality.radiusMax = 10;
    }
    return f;
}

TEST(ProfileIo, RoundTripsExactly) {
    const ProfileFile f = SampleFile();
    const ProfileFile g = ProfileFileFromJson(ProfileFileToJson(f));
    EXPECT_EQ(g.version, kProfileFileVersion);
    EXPECT_EQ(g.model, f.model);
    EXPECT_EQ(g.eta, f.eta);
    EXPECT_EQ(g.medium, "Test");
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(g.channels[c].weights, f.channels[c].weights);
        EXPECT_EQ(g.channels[c].scales, f.channels[c].scales);  // 1/3 round-trips bit-exactly
        EXPECT_EQ(g.channels[c].meanFreePath, f.channels[c].meanFreePath);
        EXPECT_EQ(g.channels[c].quality.termination, "CONVERGENCE");
        EXPECT_EQ(g.channels[c].quality.radiusMax, 10);
    }
    const FittedProfileParams p = g.Params();
    EXPECT_TRUE(p.IsValid(nullptr));
    EXPECT_NEAR(DiffusionProfile::FromFitted(p).TotalReflectanceDouble()[1], 1.3, 1e-12);
}

TEST(ProfileIo, RejectsBadFilesWithClearMessages) {
    nlohmann::json good = nlohmann::json::parse(ProfileFileToJson(SampleFile()));
    auto expectError = [](const nlohmann::json &j, const std::string &needle) {
        try {
            ProfileFileFromJson(j.dump(), "bad.json");
            ADD_FAILURE() << "accepted: " << needle;
        } catch (const std::runtime_error &e) {
            const std::string what = e.what();
            EXPECT_EQ(what.rfind("bad.json: ", 0), 0u) << what;
            EXPECT_NE(what.find(needle), std::string::npos) << what;
        }
    };
    auto j = good;
    j.erase("format");
    expectError(j, "format");
    j = good;
    j["version"] = kProfileFileVersion + 1;
    expectError(j, "newer");
    j = good;
    j["model"] = "spline";
    expectError(j, "model");
    j = good;
    j["channels"][1]["scales"] = {1.0};
    expectError(j, "equal length");
    j = good;
    j["channels"][0]["scales"][0] = -1.0;
    expectError(j, "scales");
    j = good;
    j["channels"].erase(2);
    expectError(j, "3");
    j = good;
    j["channels"][2].erase("mean_free_path");
    expectError(j, "mean_free_path");
    EXPECT_THROW(ProfileFileFromJson("{not json", "x"), std::runtime_error);
    EXPECT_THROW(ReadProfileFile("/nonexistent/profile.json"), std::runtime_error);
}

TEST(ProfileIo, ShippedProfilesLoad) {
    const std::filesystem::path dir = std::filesystem::path(DMS_TEST_DATA_DIR) / ".." / "data" /
                                      "profiles";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
    int n = 0;
    for (const auto &e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() != ".json") continue;
        const ProfileFile f = ReadProfileFile(e.path().string());
        ++n;
        for (int c = 0; c < 3; ++c) {
            EXPECT_LE(std::abs(f.channels[c].quality.energyRelError), 0.01) << e.path();
            if (f.channels[c].referenceTotal > 0) {
                EXPECT_NEAR(SumOf(f.channels[c].weights) / f.channels[c].referenceTotal, 1, 0.01);
            }
        }
    }
    EXPECT_GE(n, 47);
}

TEST(FitArgs, ParsesTriplesStrictly) {
    EXPECT_EQ(ParseTriple("1,2,3", "--a"), (std::array<double, 3>{1, 2, 3}));
    EXPECT_EQ(ParseTriple("0.5", "--b"), (std::array<double, 3>{0.5, 0.5, 0.5}));
    EXPECT_THROW(ParseTriple("1,2", "--c"), ArgError);
    EXPECT_THROW(ParseTriple("1,,3", "--c"), ArgError);
    EXPECT_THROW(ParseDoubleStrict("x", "--d"), ArgError);
    EXPECT_THROW(ParseDoubleStrict("inf", "--d"), ArgError);
    EXPECT_THROW(ParseDoubleStrict("1e999", "--d"), ArgError);
    EXPECT_THROW(ParseDoubleStrict("2abc", "--d"), ArgError);
    EXPECT_EQ(ParseList("1,2.5,-3", "--e"), (std::vector<double>{1, 2.5, -3}));
}

TEST(FitArgs, ValidatorsReportTheProblem) {
    std::string good = "1,2,3", bad = "1,nan,3", one = "7";
    EXPECT_EQ(RgbTriple()(good), "");
    EXPECT_EQ(RgbTriple()(one), "");
    EXPECT_NE(RgbTriple()(bad).find("not a finite number"), std::string::npos);
    std::string num = "1e-3", notNum = "1e-3x";
    EXPECT_EQ(FiniteNumber()(num), "");
    EXPECT_NE(FiniteNumber()(notNum), "");
}

TEST(FitArgs, JobFromOptionsChecksThemTogether) {
    FitArgs a;
    a.medium = "Marble";
    a.model = "gauss-sum";
    a.energyRange = "0.01,0.99";
    const FitJob job = FitJobFromArgs(a);
    EXPECT_EQ(job.options.model, FitModel::GaussSum);
    EXPECT_EQ(job.options.energyLow, 0.01);
    EXPECT_EQ(job.options.energyHigh, 0.99);
    a.sigmaA = "1";  // --medium and --sigma-a together
    EXPECT_THROW(FitJobFromArgs(a), ArgError);
    a.medium.reset();  // --sigma-a without --sigma-s-prime
    EXPECT_THROW(FitJobFromArgs(a), ArgError);
    a.sigmaSPrime = "1,2,3";
    EXPECT_NO_THROW(FitJobFromArgs(a));
    a.energyRange = "0.1";
    EXPECT_THROW(FitJobFromArgs(a), ArgError);
}

// ---- the built binary (label "app") -------------------------------------------------------------

struct RunResult {
    int exitCode = -1;
    std::string out;
};

RunResult RunDmsFit(const std::string &args) {
    const std::string cmd = std::string("\"") + DMS_FIT_EXE + "\" " + args + " 2>&1";
    RunResult r;
    FILE *p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int status = pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string TempPath(const std::string &name) {
    return (std::filesystem::temp_directory_path() /
            ("dms_test_fit_" + std::to_string(getpid()) + "_" + name))
        .string();
}

TEST(AppFit, WritesAReadableProfileFile) {
    const std::string out = TempPath("marble.json");
    RunResult r = RunDmsFit("fit --medium Marble --model gauss-sum --out " + out);
    ASSERT_EQ(r.exitCode, 0) << r.out;
    EXPECT_NE(r.out.find("CONVERGENCE"), std::string::npos) << r.out;
    const ProfileFile f = ReadProfileFile(out);
    EXPECT_EQ(f.medium, "Marble");
    EXPECT_EQ(f.lengthUnit, "mm");
    EXPECT_EQ(f.model, FittedModel::GaussSum);
    EXPECT_EQ(f.eta, 1.5);
    EXPECT_EQ(f.channels[0].weights.size(), 8u);
    std::filesystem::remove(out);
}

TEST(AppFit, FailsClearlyOutsideToleranceAndWritesNothing) {
    const std::string out = TempPath("spectralon.json");
    RunResult r = RunDmsFit("fit --medium Spectralon --model gauss-sum --out " + out);
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_NE(r.out.find("dms_fit fit: error: fit outside tolerance"), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(out));
    r = RunDmsFit("fit --medium Spectralon --model gauss-sum --energy-range 0.001,0.99 --out " +
                  out);
    EXPECT_EQ(r.exitCode, 0) << r.out;
    std::filesystem::remove(out);
}

TEST(AppFit, BadArgumentsExitOne) {
    for (const char *args :
         {"fit --medium Nope --model gauss-sum --out /tmp/x.json",
          "fit --medium Marble --model spline --out /tmp/x.json",
          "fit --medium Marble --model gauss-sum",
          "fit --medium Marble --model gauss-sum --terms 9 --out /tmp/x.json",
          "fit --sigma-a 0,1,1 --sigma-s-prime 0,1,1 --model exp-sum --out /tmp/x.json",
          "fit --sigma-a 1,1,1 --model exp-sum --out /tmp/x.json",
          "invert --albedo 1.5 --mfp 1", "invert --albedo 0.5 --mfp -1",
          "invert --albedo 1 --mfp 1 --mfp-kind diffuse"}) {
        RunResult r = RunDmsFit(args);
        EXPECT_EQ(r.exitCode, 1) << args << "\n" << r.out;
        EXPECT_NE(r.out.find("error: "), std::string::npos) << args << "\n" << r.out;
        EXPECT_EQ(r.out.find("nan"), std::string::npos) << args;
    }
}

TEST(AppEval, EvaluatesAProfileFileLikeTheLibrary) {
    const std::string out = TempPath("skin2.json");
    RunResult r = RunDmsFit("fit --medium Skin2 --model exp-sum --out " + out);
    ASSERT_EQ(r.exitCode, 0) << r.out;
    r = RunDmsFit("eval --profile " + out + " --radii 0.01,0.5,3 --json");
    ASSERT_EQ(r.exitCode, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["model"], "exp-sum");
    const DiffusionProfile p = DiffusionProfile::FromFitted(LoadFittedProfile(out));
    const double radii[3] = {0.01, 0.5, 3};
    for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c)
            EXPECT_DOUBLE_EQ(j["Rd"][k][c].get<double>(), p.RdDouble(radii[k])[c]);
    EXPECT_DOUBLE_EQ(j["total"][1].get<double>(), p.TotalReflectanceDouble()[1]);
    r = RunDmsFit("eval --profile " + out + " --model dipole --radii 1");
    EXPECT_EQ(r.exitCode, 1) << r.out;
    std::filesystem::remove(out);
}

TEST(AppInvert, JsonOutputRoundTrips) {
    RunResult r = RunDmsFit("invert --albedo 1e-6,0.999999,1 --mfp 1e-4,1,1e4 --eta 1 --json");
    ASSERT_EQ(r.exitCode, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    for (int c = 0; c < 3; ++c) {
        EXPECT_TRUE(std::isfinite(j["sigma_a"][c].get<double>()));
        EXPECT_LE(j["forward"]["albedo_error"][c].get<double>(), 1e-8);
    }
    EXPECT_EQ(j["sigma_a"][2].get<double>(), 0);
    EXPECT_EQ(j["termination"][2], "EXACT");
    EXPECT_EQ(j["termination"][0], "CONVERGENCE");
}

TEST(AppFit, PlotsWhenMatplotlibIsAvailable) {
    if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "no python3 with matplotlib";
    const std::string out = TempPath("skin.json"), png = TempPath("skin.png");
    RunResult r = RunDmsFit("fit --medium Skin1 --model exp-sum --out " + out + " --plot " + png);
    ASSERT_EQ(r.exitCode, 0) << r.out;
    ASSERT_TRUE(std::filesystem::exists(png));
    std::ifstream in(png, std::ios::binary);
    char magic[4] = {};
    in.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
    std::filesystem::remove(out);
    std::filesystem::remove(png);
}

}  // namespace

// Runs the built `dms_fit eval` and checks its JSON output against the reference values and its
// error handling (exit code 1, one "dms_fit eval: error: ..." line).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "diffusion_reference_values.h"
#include "run_program.h"

namespace {

using dms_test::kRefMaterials;
using dms_test::RunProgram;
using dms_test::RunResult;

/// Runs dms_fit with the given argument string (shell-quoted by the caller); stderr is merged
/// into stdout when mergeErr.
RunResult RunDmsFit(const std::string &args, bool mergeErr = false) {
    return RunProgram(DMS_FIT_EXE, args, mergeErr);
}

double RelErr(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

const std::string kRadii = "--radii 0,0.01,0.1,1,10";

void CheckAgainst(const nlohmann::json &j, const dms_test::RefMaterial &m, int which) {
    ASSERT_EQ(j["radii"].size(), 5u);
    ASSERT_EQ(j["Rd"].size(), 5u);
    for (int k = 0; k < 5; ++k) {
        EXPECT_EQ(j["radii"][k].get<double>(), dms_test::kRefRadii[k]);
        for (int c = 0; c < 3; ++c) {
            const auto &ch = m.ch[c];
            double ref = which == 0   ? ch.classicalRd[k]
                         : which == 1 ? ch.betterRd[k]
                                      : ch.betterRdExact[k];
            EXPECT_LT(RelErr(j["Rd"][k][c].get<double>(), ref), 1e-9) << m.name << " " << k << c;
        }
    }
    if (which < 2)
        for (int c = 0; c < 3; ++c) {
            double ref = which == 0 ? m.ch[c].classicalTotal : m.ch[c].betterTotal;
            EXPECT_LT(RelErr(j["total"][c].get<double>(), ref), 1e-9) << m.name;
        }
}

TEST(DmsFitEval, MediumJsonMatchesReference) {
    const auto &marble = kRefMaterials[0];  // Marble at eta 1.3 (the table's Marble eta is 1.5)
    ASSERT_STREQ(marble.name, "Marble");
    struct Variant {
        const char *args;
        int which;
    };
    for (Variant v : {Variant{"--model dipole --moments fit", 0},
                      Variant{"--model better-dipole --moments fit", 1},
                      Variant{"--model better-dipole", 2},
                      Variant{"--model better-dipole --moments exact", 2}}) {
        RunResult r = RunDmsFit("eval --medium Marble --eta 1.3 " + std::string(v.args) + " " +
                                kRadii + " --json");
        ASSERT_EQ(r.exitCode, 0) << v.args;
        nlohmann::json j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j.size(), 5u);
        EXPECT_EQ(j["model"], v.which == 0 ? "dipole" : "better-dipole");
        EXPECT_EQ(j["eta"].get<double>(), 1.3);
        CheckAgainst(j, marble, v.which);
    }
}

TEST(DmsFitEval, TableEtaIsUsedUnlessGiven) {
    const auto &marble15 = kRefMaterials[2];
    ASSERT_STREQ(marble15.name, "Marble_eta1.5");
    RunResult r =
        RunDmsFit("eval --medium Marble --model better-dipole --moments fit " + kRadii + " --json");
    ASSERT_EQ(r.exitCode, 0);
    nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["eta"].get<double>(), 1.5);
    CheckAgainst(j, marble15, 1);
}

TEST(DmsFitEval, ExplicitCoefficientsAndScale) {
    const auto &skim = kRefMaterials[1];
    ASSERT_STREQ(skim.name, "Skimmilk");
    std::string coeffs = "--sigma-a 0.0014,0.0025,0.0142 --sigma-s-prime 0.7,1.22,1.9 --eta 1.3";
    RunResult r =
        RunDmsFit("eval " + coeffs + " --model dipole --moments fit " + kRadii + " --json");
    ASSERT_EQ(r.exitCode, 0);
    CheckAgainst(nlohmann::json::parse(r.out), skim, 0);
    // --scale 1000 (metres): R_d(r/1000) = 1e6 R_d(r), totals unchanged.
    r = RunDmsFit("eval " + coeffs +
                  " --scale 1000 --model dipole --moments fit --radii 0.001 --json");
    ASSERT_EQ(r.exitCode, 0);
    nlohmann::json j = nlohmann::json::parse(r.out);
    for (int c = 0; c < 3; ++c) {
        EXPECT_LT(RelErr(j["Rd"][0][c].get<double>(), 1e6 * skim.ch[c].classicalRd[3]), 1e-9);
        EXPECT_LT(RelErr(j["total"][c].get<double>(), skim.ch[c].classicalTotal), 1e-9);
    }
}

TEST(DmsFitEval, TextOutputAndHelp) {
    RunResult r = RunDmsFit("eval --medium Skin1 --model better-dipole --radii 0,1");
    ASSERT_EQ(r.exitCode, 0);
    EXPECT_NE(r.out.find("total"), std::string::npos);
    r = RunDmsFit("eval --help");
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_NE(r.out.find("dms_fit eval"), std::string::npos);
    EXPECT_NE(r.out.find("--radii"), std::string::npos);
}

TEST(DmsFitEval, BadArgumentsExitOneWithOneLineError) {
    const char *bad[] = {
        "eval --medium Nope --model dipole --radii 1",
        "eval --medium Marble --model tripole --radii 1",
        "eval --medium Marble --model dipole",
        "eval --medium Marble --radii 1",
        "eval --model dipole --radii 1",
        "eval --sigma-a 0.1,0.1,0.1 --model dipole --radii 1",
        "eval --medium Marble --sigma-a 1,1,1 --sigma-s-prime 1,1,1 --model dipole --radii 1",
        "eval --medium Marble --model dipole --radii 1,-2",
        "eval --medium Marble --model dipole --radii 1,abc",
        "eval --medium Marble --model dipole --radii 1 --eta 0",
        "eval --medium Marble --model dipole --radii 1 --scale -3",
        "eval --medium Marble --model dipole --radii 1 --moments approx",
        "eval --medium Marble --model dipole --radii 1 --bogus",
        "eval --sigma-a 0.1,0.1 --sigma-s-prime 1,1,1 --model dipole --radii 1",
        "eval --sigma-a 0,0,0 --sigma-s-prime 0,0,0 --model dipole --radii 1",
        "eval --sigma-a -1,0,0 --sigma-s-prime 1,1,1 --model dipole --radii 1",
        "eval --medium Marble --eta 3.5 --moments fit --model better-dipole --radii 1",
        "eval --medium Marble --model dipole --radii",
    };
    for (const char *args : bad) {
        RunResult r = RunDmsFit(args, true);
        EXPECT_EQ(r.exitCode, 1) << args;
        EXPECT_EQ(r.out.rfind("dms_fit eval: error: ", 0), 0u) << args << " -> " << r.out;
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << " -> " << r.out;
    }
}

}  // namespace

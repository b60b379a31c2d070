// The optimize job end to end through the built `stickslip` binary: the
// written "profile" is a simulate job's voltage, an independent simulate run
// confirms the cut in stick time and its tolerance robustness, and bad input
// gives one clear error line and exit code 2.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "../cli/test_util.h"
#include "json_reader.h"

namespace stickslip::cli::testing {
namespace {

Json ReadJson(const fs::path& path) { return Json::parse(ReadFile(path)); }

// Runs a simulate job of the given voltage at mu = 2 over 30 s, at rtol.
double SimulateStickTime(const ScratchDir& dir, const Json& voltage, double rtol,
                         const std::string& tag) {
  Json job = {{"job", "simulate"}, {"mu", 2.0}, {"t_a", 30.0}, {"voltage", voltage},
              {"solver", {{"rtol", rtol}, {"atol", 1e-12 * rtol / 1e-10}}},
              {"output", {{"sample_interval", 0.0}, {"every_step", true}, {"plot", false}}}};
  WriteFile(dir / (tag + ".json"), job.dump());
  const CliResult r = RunCli(dir.path(), "run " + tag + ".json --out " + tag + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return ReadJson(dir / tag / "result.json")["stick_time"].get<double>();
}

// configs/design_paper_mu2.json's set-up: mu = 2.0, the paper's sine gives ~10.95 s of stick in
// 30 s; V_peak = 8 V, V_rms <= sqrt(24) V. A modest search of the sine family
// (24 Halton points, one short local refinement: ~50 evaluations, ~10 s on
// two cores) must cut the stick time by at least 30 %; the full design is
// configs/design_paper_mu2.json and bench/bench_optimize.
TEST(OptimizeJob, SineDesignAtMu2CutsStickTimeByThirtyPercentCheckedBySimulate) {
  ScratchDir dir("optimize_mu2");
  WriteFile(dir / "job.json", R"({
    "job": "optimize", "mu": 2.0, "t_a": 30,
    "family": {"type": "sine", "bounds": {"v0": [0, 8], "v1": [0, 8], "omega_v": [1, 100]}},
    "budget": {"v_peak": 8, "v_rms": 4.898979485566356},
    "search": {"global_samples": 24, "local_starts": 1, "max_iterations": 2,
               "max_evaluations": 60, "threads": 2},
    "output": {"plot": true}
  })");
  const CliResult r = RunCli(dir.path(), "run job.json --out res");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = ReadJson(dir / "res/result.json");
  ASSERT_EQ(j["ok"], true);
  for (const char* key : {"profile", "best_parameters", "objective", "constraints", "baseline",
                          "robustness", "evaluations", "wall_seconds", "history", "scenario"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["profile"]["type"], "sine");
  EXPECT_EQ(j["profile"].size(), 4u);  // type, v0, v1, omega_v: exactly a simulate voltage
  const double best = j["best"]["stick_time"].get<double>();
  const double baseline = j["baseline"]["stick_time"].get<double>();
  // The paper's figure: ~10.95 s (converged to < 1e-9 s at mu = 2.0).
  EXPECT_NEAR(baseline, 10.95, 0.01);
  EXPECT_LE(best, 0.7 * baseline);

  // Independent simulate runs of the written profile: the same stick time
  // at the same tolerance (same simulator, same numbers; 1e-9 s allows for
  // nothing but rounding), and within 1 % at 100x tighter rtol.
  const double again = SimulateStickTime(dir, j["profile"], 1e-10, "check");
  EXPECT_NEAR(again, best, 1e-9);
  EXPECT_LE(again, 0.7 * baseline);
  const double tight = SimulateStickTime(dir, j["profile"], 1e-12, "tight");
  EXPECT_LE(std::fabs(tight - again), 0.01 * again + 1e-9);
  EXPECT_EQ(j["robustness"]["passed"], true);

  // Constraints as reported, against the limits.
  EXPECT_LE(j["constraints"]["peak"].get<double>(), 8.0 * (1 + 1e-12));
  EXPECT_LE(j["constraints"]["rms"].get<double>(), 4.898979485566356 * (1 + 1e-12));
  EXPECT_EQ(j["constraints"]["feasible"], true);
  EXPECT_TRUE(fs::exists(dir / "res/history.csv"));
  EXPECT_TRUE(fs::exists(dir / "res/best_trajectory.csv"));
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(dir / "res/profile.png"));
    EXPECT_TRUE(fs::exists(dir / "res/convergence.png"));
  }
}

TEST(OptimizeJob, ShippedDesignConfigsAreValid) {
  for (const char* name : {"design_paper_mu2.json", "design_paper_mu2_fourier.json",
                           "design_paper_mu2_piecewise_linear.json", "design_dopt_sine.json"}) {
    SCOPED_TRACE(name);
    const CliResult r =
        RunCli(STICKSLIP_SOURCE_DIR, std::string("validate configs/") + name);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("optimize"), std::string::npos) << r.out;
  }
}

// The D-optimal job writes predicted standard errors for the design and the
// baseline (a short search: the full one is configs/design_dopt_sine.json).
TEST(OptimizeJob, DOptimalJobReportsStandardErrors) {
  ScratchDir dir("optimize_dopt");
  WriteFile(dir / "job.json", R"({
    "job": "optimize", "mu": 2.0, "t_a": 0.5,
    "family": {"type": "sine", "bounds": {"v0": [0, 8], "v1": [0, 8], "omega_v": [1, 100]}},
    "budget": {"v_peak": 8, "v_rms": 4.898979485566356},
    "objective": {"type": "d_optimal", "sample_rate": 1000, "sigma_current": 0.01,
                  "sigma_angle": 0.001},
    "search": {"global_samples": 8, "local_starts": 0, "threads": 2},
    "output": {"plot": false}
  })");
  const CliResult r = RunCli(dir.path(), "run job.json --out res --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = ReadJson(dir / "res/result.json");
  for (const char* who : {"best", "baseline"}) {
    SCOPED_TRACE(who);
    for (const char* p : {"mu", "b_m", "k_e"}) {
      EXPECT_GT(j[who]["std_errors"][p].get<double>(), 0.0) << p;
      EXPECT_GT(j[who]["relative_std_errors"][p].get<double>(), 0.0) << p;
    }
    EXPECT_TRUE(j[who]["log_det_fisher"].is_number());
  }
  // The objective is -ln det F.
  EXPECT_EQ(j["objective"]["value"].get<double>(), -j["best"]["log_det_fisher"].get<double>());
  EXPECT_TRUE(j["robustness"].contains("fd_step_change"));
}

// Bad input: exit 2, one line "error: ...", no result directory.
void ExpectRejected(const std::string& job, const std::vector<std::string>& expected) {
  ScratchDir dir("optimize_bad");
  WriteFile(dir / "job.json", job);
  for (const std::string args : {"run job.json --out res", "validate job.json"}) {
    SCOPED_TRACE(args);
    const CliResult r = RunCli(dir.path(), args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    const std::vector<std::string> lines = Lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
    for (const std::string& e : expected)
      EXPECT_NE(lines[0].find(e), std::string::npos) << "expected \"" << e << "\" in: " << lines[0];
    EXPECT_FALSE(fs::exists(dir / "res"));
  }
}

TEST(OptimizeJobBadInput, LowerAboveUpperBound) {
  ExpectRejected(R"({"job": "optimize", "budget": {"v_peak": 8},
    "family": {"type": "sine", "bounds": {"omega_v": [50, 40]}}})",
                 {"family.bounds.omega_v = [50, 40]", "lower bound 50 > upper bound 40"});
}

TEST(OptimizeJobBadInput, UnknownFamilySuggestsTheClosest) {
  ExpectRejected(R"({"job": "optimize", "budget": {"v_peak": 8},
    "family": {"type": "fourir"}})",
                 {"family.type", "fourir", "fourier"});
}

TEST(OptimizeJobBadInput, BudgetNoProfileOfTheFamilyCanMeet) {
  ExpectRejected(R"({"job": "optimize", "budget": {"v_peak": 2},
    "family": {"type": "sine", "bounds": {"v0": [3, 8]}}})",
                 {"v_peak = 2", "no profile of the family can meet it", "lowest peak is 3 V"});
}

TEST(OptimizeJobBadInput, RmsBudgetNoPiecewiseLinearProfileCanMeet) {
  ExpectRejected(R"({"job": "optimize", "budget": {"v_rms": 1},
    "family": {"type": "piecewise_linear", "knots": 4, "bounds": {"knot": [2, 8]}}})",
                 {"v_rms = 1", "lowest RMS is 2 V"});
}

TEST(OptimizeJobBadInput, NoBudgetIsRefusedWithAnExplanation) {
  ExpectRejected(R"({"job": "optimize", "family": {"type": "sine"}})",
                 {"no supply budget", "full voltage all the time"});
}

TEST(OptimizeJobBadInput, UnknownKeySuggests) {
  ExpectRejected(R"({"job": "optimize", "budget": {"v_peek": 8}, "family": {"type": "sine"}})",
                 {"v_peek", "v_peak"});
}

TEST(OptimizeJobBadInput, KeyOfAnotherObjectiveIsNamed) {
  ExpectRejected(R"({"job": "optimize", "budget": {"v_peak": 8}, "family": {"type": "sine"},
    "objective": {"type": "stick_time", "sample_rate": 100}})",
                 {"objective.sample_rate", "does not apply"});
}

}  // namespace
}  // namespace stickslip::cli::testing

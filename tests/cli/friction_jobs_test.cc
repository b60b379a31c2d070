// Jobs with the friction models beyond one Coulomb coefficient (viscous cart
// friction, Stribeck, a friction field; cli/SCHEMA.md): they run, write
// their results and plot, resolve to a job that reads back the same, and
// leave the results of jobs without them as they were.
#include <cmath>
#include <memory>
#include <utility>

#include <gtest/gtest.h>

#include "job.h"
#include "json_reader.h"
#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

Json ReadJson(const fs::path& path) { return Json::parse(ReadFile(path)); }

bool GnuplotAvailable() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

// All three models: a step of the field at x = 3 mm (mu 0.3 below, 2.0 /
// mu_s 2.4 above), Stribeck's fall from mu_s to mu within ~1 cm/s, c_v.
const char* const kFrictionJob = R"({
  "job": "simulate", "t_a": 2, "c_v": 10, "v_stribeck": 0.01,
  "friction_field": {"x": [0.003], "mu": [0.3, 2.0], "mu_static": [0.3, 2.4]},
  "output": {"sample_interval": 0.002}
})";

TEST(FrictionJobs, SimulateWithAllThreeModelsWritesItsResultAndPlot) {
  ScratchDir dir("friction");
  WriteFile(dir / "job.json", kFrictionJob);
  const CliResult r = RunCli(dir.path(), "run job.json --out res -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = ReadJson(dir / "res/result.json");
  EXPECT_EQ(j["ok"], true);
  ASSERT_FALSE(j["stick_episodes"].empty());
  // Stick only on the high side of the step (mu = 0.3 cannot hold).
  for (const Json& e : j["stick_episodes"])
    EXPECT_GT(0.01 * std::cos(e["alpha"].get<double>()), 0.003);
  // The ledger has the viscous term and closes (the 1e-8 of docs/checks.md).
  ASSERT_TRUE(j["energy"].contains("viscous_cart"));
  EXPECT_GT(j["energy"]["viscous_cart"].get<double>(), 0.0);
  EXPECT_LT(j["energy"]["relative_residual"].get<double>(), 1e-8);
  // The resolved job keeps the models and reads back as the same job.
  const Json scenario = j["scenario"];
  EXPECT_EQ(scenario["c_v"], 10.0);
  EXPECT_EQ(scenario["v_stribeck"], 0.01);
  EXPECT_EQ(scenario["friction_field"]["mu_static"], Json::parse("[0.3, 2.4]"));
  EXPECT_FALSE(scenario.contains("mu"));
  WriteFile(dir / "again.json", scenario.dump());
  std::unique_ptr<Job> again = LoadJob(dir / "again.json");
  EXPECT_EQ(again->Resolved(RunContext{}), scenario);
  // The plot script has a fourth panel: x(t) with the breakpoint at 3 mm.
  const std::string gp = ReadFile(dir / "res/simulate.gp");
  EXPECT_NE(gp.find("set multiplot layout 4,1"), std::string::npos);
  EXPECT_NE(gp.find("first 3 to graph 1, first 3 nohead"), std::string::npos) << gp;
  EXPECT_NE(gp.find("\"mu 2, mu_s 2.4\""), std::string::npos);
  if (GnuplotAvailable()) {
    EXPECT_TRUE(fs::exists(dir / "res/simulate.png")) << r.err;
  }
  // A rough rail of 60 segments (more than the 50 drawn one by one): the
  // panel names their number and draws no breakpoint line or label.
  std::string x = "[", mu = "[1";
  for (int i = 0; i < 59; ++i) {
    x += (i ? ", " : "") + std::to_string(-0.0095 + 0.0003 * i);
    mu += ", 1";
  }
  WriteFile(dir / "rough.json", R"({"job": "simulate", "t_a": 0.2, "friction_field": {"x": )" + x +
                                    "], \"mu\": " + mu + "]}}");
  const CliResult rough = RunCli(dir.path(), "run rough.json --out rough -q");
  ASSERT_EQ(rough.exit_code, 0) << rough.err;
  const std::string rough_gp = ReadFile(dir / "rough/simulate.gp");
  EXPECT_NE(rough_gp.find("friction field of 60 segments"), std::string::npos) << rough_gp;
  EXPECT_EQ(rough_gp.find("set arrow from graph 0"), std::string::npos);
  EXPECT_EQ(rough_gp.find("mu_s"), std::string::npos);
}

TEST(FrictionJobs, WithoutTheModelsTheResultHasNoNewKeys) {
  ScratchDir dir("plain");
  WriteFile(dir / "job.json", R"({"job": "simulate", "t_a": 1, "output": {"plot": false}})");
  ASSERT_EQ(RunCli(dir.path(), "run job.json --out res -q").exit_code, 0);
  const Json j = ReadJson(dir / "res/result.json");
  EXPECT_FALSE(j["energy"].contains("viscous_cart"));
  for (const char* key : {"c_v", "v_stribeck", "stribeck_exponent", "friction_field"})
    EXPECT_FALSE(j["scenario"].contains(key)) << key;
  EXPECT_TRUE(j["scenario"].contains("mu"));
}

TEST(FrictionJobs, SweepsTakeAFieldSegmentAndTheStribeckVelocityByName) {
  ScratchDir dir("sweep");
  WriteFile(dir / "segment.json", R"({"job": "sweep", "t_a": 1,
      "friction_field": {"x": [0.003], "mu": [0.3, 2.0]},
      "sweep": {"parameter": "mu_2", "values": [1.5, 2.5], "threads": 1},
      "output": {"plot": false}})");
  ASSERT_EQ(RunCli(dir.path(), "run segment.json --out a -q").exit_code, 0);
  const Json a = ReadJson(dir / "a/result.json");
  ASSERT_EQ(a["points"].size(), 2u);
  EXPECT_EQ(a["points"][1]["mu_2"], 2.5);
  // The swept value reaches the run (the stick time is not monotone in a
  // coefficient, docs/model.md section 7, but these two differ).
  EXPECT_NE(a["points"][0]["stick_time"], a["points"][1]["stick_time"]);
  WriteFile(dir / "stribeck.json", R"({"job": "sweep", "t_a": 1, "mu": 1.5, "mu_static": 2.0,
      "sweep": {"parameter": "v_stribeck", "values": [0, 0.01], "threads": 1},
      "output": {"plot": false}})");
  ASSERT_EQ(RunCli(dir.path(), "run stribeck.json --out b -q").exit_code, 0);
  const Json b = ReadJson(dir / "b/result.json");
  ASSERT_EQ(b["points"].size(), 2u);
  EXPECT_NE(b["points"][0]["stick_time"], b["points"][1]["stick_time"]);
}

TEST(FrictionJobs, IdentifyFitsTheStribeckVelocityOfASynthesizedTrace) {
  // synthesize at v_stribeck = 0.02 m/s, then identify it with mu from
  // guesses 40% and 10% off (tests/identify/friction_fit_test.cc holds the
  // library to 3 SE; here the jobs pass the names through).
  ScratchDir dir("identify");
  WriteFile(dir / "syn.json", R"({"job": "synthesize", "t_a": 1, "mu": 1.5, "mu_static": 2.0,
      "v_stribeck": 0.02, "synthesize": {"sample_rate": 1000, "sigma_current": 0.05,
      "sigma_angle": 0.002, "seed": 5}})");
  ASSERT_EQ(RunCli(dir.path(), "run syn.json --out syn -q").exit_code, 0);
  WriteFile(dir / "fit.json", R"({"job": "identify", "mu_static": 2.0, "trace": "syn/trace.csv",
      "sigma_current": 0.05, "sigma_angle": 0.002,
      "fit": {"parameters": {"v_stribeck": {"initial": 0.012}, "mu": {"initial": 1.35}}}})");
  const CliResult r = RunCli(dir.path(), "run fit.json --out fit -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json p = ReadJson(dir / "fit/result.json")["parameters"];
  for (const auto& [name, truth] : {std::pair<const char*, double>{"v_stribeck", 0.02},
                                    {"mu", 1.5}}) {
    const double estimate = p[name]["estimate"].get<double>();
    EXPECT_LE(std::fabs(estimate - truth), 3.0 * p[name]["std_error"].get<double>()) << name;
  }
}

}  // namespace
}  // namespace stickslip::cli::testing

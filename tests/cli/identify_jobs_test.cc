// The synthesize and identify jobs through the real command line: every
// bad-data case of docs/identification.md (exit 2, one line naming file,
// line and column, nothing written), the shipped recordings reproduced byte for byte from
// their recipes, and the example fit's result contract.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

const fs::path kSource = STICKSLIP_SOURCE_DIR;

// A small valid trace: 0.2 s at 100 Hz written by hand is enough for the
// parser; the fits below use the shipped data.
std::string GoodTrace() {
  std::string s = "t,current,angle\n";
  for (int i = 0; i <= 20; ++i) {
    s += std::to_string(0.01 * i) + ",13.0," + std::to_string(1.5707963267948966 + 0.01 * i) + "\n";
  }
  return s;
}

const char* const kIdentifyJob = R"({"job": "identify", "trace": "data/t.csv",
  "fit": {"parameters": ["mu", "b_m", "k_e"]}})";

// Runs the job three ways (default out dir, --out, validate); each must
// fail with exit 2, one "error: " line containing every `expected`, and
// leave the directory as it was.
void ExpectBadInput(const std::string& job, const std::string& trace,
                    const std::vector<std::string>& expected) {
  ScratchDir dir("idbad");
  WriteFile(dir / "job.json", job);
  WriteFile(dir / "data/t.csv", trace);
  std::vector<std::string> before = Entries(dir.path());
  std::sort(before.begin(), before.end());
  for (const std::string args :
       {"run job.json", "run job.json --out results/r1", "validate job.json"}) {
    SCOPED_TRACE(args);
    const CliResult r = RunCli(dir.path(), args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    const std::vector<std::string> lines = Lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
    for (const std::string& e : expected) {
      EXPECT_NE(lines[0].find(e), std::string::npos) << "expected \"" << e << "\" in: " << lines[0];
    }
    EXPECT_EQ(r.out, "");
    std::vector<std::string> after = Entries(dir.path());
    std::sort(after.begin(), after.end());
    EXPECT_EQ(after, before) << "the run left files behind";
    EXPECT_FALSE(fs::exists(dir / "out"));
    EXPECT_FALSE(fs::exists(dir / "results"));
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(IdentifyBadData, MissingRequiredColumnNamesFileLineAndColumn) {
  ExpectBadInput(R"({"job": "identify", "trace": "data/t.csv", "channels": ["current", "angle"]})",
                 "t,current\n0,1\n0.1,2\n0.2,3\n0.3,4\n",
                 {"data/t.csv:1:", "no column \"angle\" in the header"});
}

TEST(IdentifyBadData, MissingTimeColumn) {
  ExpectBadInput(kIdentifyJob, "time,current,angle\n0,1,2\n",
                 {"data/t.csv:1:", "no column \"t\" in the header"});
}

TEST(IdentifyBadData, NeitherCurrentNorAngle) {
  ExpectBadInput(kIdentifyJob, "t,volts\n0,1\n0.1,2\n",
                 {"data/t.csv:1:", "no column \"current\""});
}

TEST(IdentifyBadData, RecordedVoltageNeedsAVoltageColumn) {
  ExpectBadInput(R"({"job": "identify", "trace": "data/t.csv", "use_recorded_voltage": true})",
                 GoodTrace(), {"data/t.csv:1:", "no column \"voltage\""});
}

TEST(IdentifyBadData, TextInANumberField) {
  ExpectBadInput(kIdentifyJob, Replace(GoodTrace(), "0.050000,13.0", "0.050000,abc"),
                 {"data/t.csv:7:", "column \"current\": \"abc\" is not a finite number"});
}

TEST(IdentifyBadData, NaNAndInfinity) {
  ExpectBadInput(kIdentifyJob, Replace(GoodTrace(), "0.030000,13.0", "0.030000,nan"),
                 {"data/t.csv:5:", "column \"current\": \"nan\" is not a finite number"});
  ExpectBadInput(kIdentifyJob, Replace(GoodTrace(), "0.030000,13.0", "0.030000,-inf"),
                 {"data/t.csv:5:", "column \"current\": \"-inf\" is not a finite number"});
}

TEST(IdentifyBadData, TimeNotStrictlyIncreasing) {
  ExpectBadInput(kIdentifyJob, Replace(GoodTrace(), "0.040000,", "0.030000,"),
                 {"data/t.csv:6:", "column \"t\": time 0.03 is not greater than the previous time 0.03"});
}

TEST(IdentifyBadData, FewerSamplesThanParameters) {
  // One sample of one channel for three listed parameters and the two the
  // fit adds for the current (offset, gain; no delay: one sample spans no
  // time).
  ExpectBadInput(kIdentifyJob, "t,current\n0,13\n",
                 {"data/t.csv:", "fewer samples than parameters", "5 fitted parameters"});
}

TEST(IdentifyBadData, WrongRowLengthAndMissingFile) {
  ExpectBadInput(kIdentifyJob, "t,current,angle\n0,1,2\n0.1,2\n",
                 {"data/t.csv:3:", "expected 3 comma-separated fields"});
  ExpectBadInput(Replace(kIdentifyJob, "data/t.csv", "data/none.csv"), GoodTrace(),
                 {"trace = \"data/none.csv\": file not found"});
}

// "channels" means the same in a synthesize job and in an identify
// experiment (cli/SCHEMA.md): a non-empty list of "current" and "angle".
TEST(IdentifyBadData, ChannelsHoldOnlyCurrentAndAngle) {
  ExpectBadInput(R"({"job": "identify", "trace": "data/t.csv", "channels": ["current", "torque"]})",
                 GoodTrace(),
                 {"field \"channels\" may hold only \"current\" and \"angle\", got \"torque\""});
  ExpectBadInput(R"({"job": "identify", "experiments": [{"trace": "data/t.csv", "channels": []}]})",
                 GoodTrace(), {"field \"experiments[0].channels\" must be a non-empty array"});
  ExpectBadInput(R"({"job": "synthesize", "synthesize": {"channels": ["angle", "torque"]}})",
                 GoodTrace(),
                 {"field \"synthesize.channels\" may hold only \"current\" and \"angle\", got "
                  "\"torque\""});
}

TEST(IdentifyBadData, UnknownFitChoiceListsTheChoices) {
  ExpectBadInput(R"({"job": "identify", "trace": "data/t.csv", "fit": {"derivative": "backward"}})",
                 GoodTrace(),
                 {"fit.derivative = \"backward\"",
                  "(expected one of \"central\", \"forward\", \"ridders\")"});
  ExpectBadInput(R"({"job": "identify", "trace": "data/t.csv",
                     "fit": {"parameters": {"mu": {"space": "logg"}}}})",
                 GoodTrace(), {"fit.parameters.mu.space = \"logg\"", "did you mean \"log\"?"});
}

TEST(IdentifyBadData, UnknownParameterAndFitKeySuggest) {
  ExpectBadInput(R"({"job": "identify", "trace": "data/t.csv", "fit": {"parameters": ["muu"]}})",
                 GoodTrace(), {"\"muu\" is not a fittable parameter", "did you mean \"mu\"?"});
  ExpectBadInput(R"({"job": "identify", "trace": "data/t.csv", "fit": {"strats": 3}})", GoodTrace(),
                 {"unknown key \"strats\" in \"fit\"", "did you mean \"starts\"?"});
}

TEST(SynthesizeJob, ShippedRecordingsAreReproducedByteForByteFromTheirRecipes) {
  // data/README-style provenance (SUNDIALS ANSWER_FILE): each data/trace_*.csv
  // is exactly what its configs/synthesize_*.json writes, and its sidecar
  // trace_*.json is the recipe the job writes beside it.
  for (const std::string name : {"mu08_sine", "mu15_fourier", "mu10_noisy"}) {
    SCOPED_TRACE(name);
    ScratchDir dir("synth");
    const CliResult r = RunCli(dir.path(), "run -q '" + (kSource / "configs" / ("synthesize_" + name + ".json")).string() +
                                               "' --out out");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(ReadFile(dir / "out/trace.csv"), ReadFile(kSource / "data" / ("trace_" + name + ".csv")));
    const auto made = nlohmann::json::parse(ReadFile(dir / "out/trace.json"));
    const auto shipped = nlohmann::json::parse(ReadFile(kSource / "data" / ("trace_" + name + ".json")));
    EXPECT_EQ(made["job"], shipped["job"]);
    EXPECT_EQ(made["noise"], shipped["noise"]);
    EXPECT_EQ(made["format"], "stickslip-trace-recipe-1");
  }
}

TEST(SynthesizeJob, HeaderHasTheRecordedChannels) {
  ScratchDir dir("synth2");
  WriteFile(dir / "job.json", R"({"job": "synthesize", "t_a": 0.1,
    "synthesize": {"sample_rate": 100, "channels": ["angle"], "voltage": true}})");
  const CliResult r = RunCli(dir.path(), "run -q job.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(ReadFile(dir / "out/job/trace.csv"));
  ASSERT_EQ(lines.size(), 12u);
  EXPECT_EQ(lines[0], "t,angle,voltage");
}

TEST(IdentifyJob, AFitWhoseEveryStartFailsWritesAResultAndExitsWith1) {
  // A step budget no simulation can meet: both starts fail; the job still
  // writes result.json with every start and its message, prints one error
  // line (no solver log), and exits 1.
  ScratchDir dir("idfail");
  WriteFile(dir / "job.json", R"({"job": "identify", "mu": 0.8,
    "trace": ")" + (kSource / "data/trace_mu08_sine.csv").string() + R"(",
    "solver": {"max_steps": 5}, "fit": {"starts": 2}})");
  const CliResult r = RunCli(dir.path(), "run job.json --out out");
  EXPECT_EQ(r.exit_code, 1);
  const std::vector<std::string> lines = Lines(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find("every start failed"), std::string::npos) << lines[0];
  const auto j = nlohmann::json::parse(ReadFile(dir / "out/result.json"));
  EXPECT_FALSE(j["ok"].get<bool>());
  ASSERT_EQ(j["starts"].size(), 2u);
  for (const auto& s : j["starts"]) {
    EXPECT_FALSE(s["ok"].get<bool>());
    EXPECT_NE(s["message"].get<std::string>().find("step limit"), std::string::npos);
  }
}

TEST(IdentifyJob, MultipleShootingWithAProfileWritesItsKeysAndPlot) {
  // The example's record (2 s at mu = 1, regular) fitted by multiple
  // shooting with mu profiled: the result names the method, its windows
  // and the profile interval, and the plot is written.
  ScratchDir dir("idms");
  auto job = nlohmann::json::parse(ReadFile(kSource / "configs/identify_example.json"));
  job["trace"] = (kSource / "data/trace_mu10_noisy.csv").string();
  job["fit"]["method"] = "multiple_shooting";
  job["fit"]["window"] = 0.5;
  job["fit"]["profile"] = {"mu"};
  WriteFile(dir / "job.json", job.dump());
  const CliResult r = RunCli(dir.path(), "run -q job.json --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(ReadFile(dir / "out/result.json"));
  const auto recipe = nlohmann::json::parse(ReadFile(kSource / "data/trace_mu10_noisy.json"));
  EXPECT_EQ(j["method_used"], "multiple_shooting");
  // 0.5 s windows over 2 s: four, give or take a boundary moved into a
  // stick run or a window split.
  EXPECT_GE(j["shooting"]["windows"].get<int>(), 3);
  EXPECT_EQ(j["shooting"]["window"].get<double>(), 0.5);
  const auto& mu = j["parameters"]["mu"];
  const double truth = recipe["job"]["mu"].get<double>();
  // 3 SE, as the single-shooting example above: real noise.
  EXPECT_LE(std::fabs(mu["estimate"].get<double>() - truth), 3.0 * mu["std_error"].get<double>());
  ASSERT_EQ(mu["profile_ci95"].size(), 2u) << j["profiles"].dump();
  EXPECT_LT(mu["profile_ci95"][0].get<double>(), mu["estimate"].get<double>());
  EXPECT_GT(mu["profile_ci95"][1].get<double>(), mu["estimate"].get<double>());
  EXPECT_EQ(j["profiles"]["mu"]["plot"], "profile_mu.png");
  // The path's points and the gnuplot script always; the PNG where gnuplot
  // runs (listed in "files" exactly when written).
  EXPECT_TRUE(fs::exists(dir / "out/profile_mu.dat"));
  EXPECT_TRUE(fs::exists(dir / "out/profile_mu.gp"));
  const auto& files = j["files"];
  EXPECT_EQ(std::find(files.begin(), files.end(), "profile_mu.png") != files.end(),
            fs::exists(dir / "out/profile_mu.png"));
}

TEST(IdentifyJob, ExampleRecoversTheRecipeParametersWithinThreeStandardErrors) {
  // configs/identify_example.json fits mu, b_m, k_e to data/trace_mu10_noisy.csv
  // from guesses a factor 2 off; the truth is in the recipe.
  ScratchDir dir("idex");
  const CliResult r = RunCli(dir.path(), "run -q '" + (kSource / "configs/identify_example.json").string() +
                                             "' --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(ReadFile(dir / "out/result.json"));
  const auto recipe = nlohmann::json::parse(ReadFile(kSource / "data/trace_mu10_noisy.json"));
  EXPECT_TRUE(j["ok"].get<bool>());
  for (const std::string name : {"mu", "b_m", "k_e"}) {
    SCOPED_TRACE(name);
    const auto& p = j["parameters"][name];
    ASSERT_TRUE(p.contains("estimate") && p.contains("std_error") && p.contains("ci95"));
    const double truth = recipe["job"][name].get<double>();
    const double est = p["estimate"].get<double>(), se = p["std_error"].get<double>();
    EXPECT_GT(se, 0.0);
    // 3 SE: the noise is real (0.05 A, 1000-count encoder), so the estimate
    // may miss by a few SE, rarely by more than 3.
    EXPECT_LE(std::fabs(est - truth), 3.0 * se);
    EXPECT_LE(p["ci95"][0].get<double>(), est);
    EXPECT_GE(p["ci95"][1].get<double>(), est);
  }
  for (const char* key : {"correlation", "cost", "rmse", "iterations", "simulations",
                          "wall_seconds", "termination", "starts", "warnings", "horizons",
                          "method_used", "method_choice"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // mu, b_m, k_e and the sensor parameters a fit adds by default: the
  // current's offset and gain and the delay, and with single shooting the
  // angle's offset (multiple shooting fits every window's angle instead).
  const bool windows = j["method_used"] == "multiple_shooting";
  EXPECT_EQ(j["correlation"]["names"].size(), windows ? 6u : 7u) << j["method_choice"].dump();
  // Regular motion over 2 s: no parameter is flagged.
  EXPECT_TRUE(j["identifiable"].get<bool>()) << j["warnings"].dump();
  // RMSE per channel close to the noise levels (0.05 A; q/sqrt(12) rad).
  EXPECT_NEAR(j["rmse"]["current"].get<double>(), 0.05, 0.005);
  EXPECT_NEAR(j["rmse"]["angle"].get<double>(), 1.8138e-3, 2e-4);
  const std::vector<std::string> fit = Lines(ReadFile(dir / "out/fit.csv"));
  ASSERT_EQ(fit.size(), 1002u);  // header + 1001 samples
  EXPECT_EQ(fit[0], "t,current,current_fit,current_residual,angle,angle_fit,angle_residual");
  EXPECT_TRUE(fs::exists(dir / "out/identify.gp"));
  // The resolved job ("scenario") is a job again: its trace path made
  // absolute (it is relative to configs/), it validates.
  nlohmann::json again = j["scenario"];
  again["experiments"][0]["trace"] = (kSource / "data/trace_mu10_noisy.csv").string();
  WriteFile(dir / "again.json", again.dump());
  const CliResult v = RunCli(dir.path(), "validate again.json");
  EXPECT_EQ(v.exit_code, 0) << v.err;
}

}  // namespace
}  // namespace stickslip::cli::testing

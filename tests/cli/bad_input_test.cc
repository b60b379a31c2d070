// Bad input through the real command line: each mistake gives exit code 2,
// one line on stderr naming the field and the value, and leaves no result
// directory (nor its DIR.partial staging directory) behind.
#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

// Writes `job` as job.json (plus `files`) into a scratch directory, runs
// `stickslip run` there with the default output directory and with --out,
// and `stickslip validate`; each must reject the job the same way.
void ExpectBadInput(const std::string& job, const std::vector<std::string>& expected,
                    const std::map<std::string, std::string>& files = {}) {
  ScratchDir dir("bad");
  WriteFile(dir / "job.json", job);
  for (const auto& [name, text] : files) WriteFile(dir / name, text);
  std::vector<std::string> before = Entries(dir.path());
  std::sort(before.begin(), before.end());

  for (const std::string args :
       {"run job.json", "run job.json --out results/r1", "validate job.json"}) {
    SCOPED_TRACE(args);
    const CliResult r = RunCli(dir.path(), args);
    EXPECT_EQ(r.exit_code, 2);
    const std::vector<std::string> lines = Lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
    for (const std::string& e : expected) {
      EXPECT_NE(lines[0].find(e), std::string::npos)
          << "expected \"" << e << "\" in: " << lines[0];
    }
    EXPECT_EQ(r.out, "");
    std::vector<std::string> after = Entries(dir.path());
    std::sort(after.begin(), after.end());
    EXPECT_EQ(after, before) << "the run left files behind";
    EXPECT_FALSE(fs::exists(dir / "out"));
    EXPECT_FALSE(fs::exists(dir / "out/job.partial"));
    EXPECT_FALSE(fs::exists(dir / "results"));
  }
}

const char* const kCsvJob = R"({"job": "simulate", "t_a": 2,
  "voltage": {"type": "piecewise_linear", "csv": "data/v.csv",
              "time_column": "t", "value_column": "voltage"}})";

TEST(BadInput, MalformedJsonNamesFileLineAndColumn) {
  ExpectBadInput("{\n  \"job\": \"simulate\",\n  \"mu\": 1.0,,\n  \"t_a\": 2\n}\n",
                 {"job.json:3:13:", "invalid JSON"});
}

TEST(BadInput, PlotWindowOutsideTheHorizon) {
  ExpectBadInput(R"({"job": "simulate", "t_a": 2, "output": {"plot_window": [1, 3]}})",
                 {"output.plot_window = [1, 3]", "t_a = 2"});
  ExpectBadInput(R"({"job": "simulate", "t_a": 2, "output": {"plot_window": [1]}})",
                 {"output.plot_window = [1]"});
}

TEST(BadInput, TruncatedJsonIsMalformed) {
  ExpectBadInput("{\"job\": \"simulate\", \"mu\": ", {"job.json:1:", "invalid JSON"});
}

TEST(BadInput, UnknownKeySuggestsTheClosestValidKey) {
  ExpectBadInput(R"({"job": "simulate", "muu": 0.8})",
                 {"job.json: unknown key \"muu\" (did you mean \"mu\"?)"});
}

TEST(BadInput, UnknownNestedKeyNamesItsObjectAndSuggests) {
  ExpectBadInput(R"({"job": "simulate", "solver": {"rtoll": 1e-8}})",
                 {"unknown key \"rtoll\" in \"solver\"", "did you mean \"rtol\"?"});
}

TEST(BadInput, UnknownKeyInSweepSuggests) {
  ExpectBadInput(
      R"({"job": "sweep", "sweep": {"parameter": "mu", "strat": 0, "stop": 1, "step": 0.5}})",
      {"unknown key \"strat\" in \"sweep\"", "did you mean \"start\"?"});
}

TEST(BadInput, WrongTypeNamesFieldAndValue) {
  ExpectBadInput(R"({"job": "simulate", "l": "abc"})",
                 {"field \"l\" must be a number, got \"abc\""});
}

TEST(BadInput, WrongNestedTypeNamesDottedField) {
  ExpectBadInput(R"({"job": "simulate", "output": {"plot": "yes"}})",
                 {"field \"output.plot\" must be true or false, got \"yes\""});
}

TEST(BadInput, ZeroInductanceIsRejected) {
  ExpectBadInput(R"({"job": "simulate", "l": 0})", {"l = 0", "must be > 0"});
}

TEST(BadInput, NegativeInductanceIsRejected) {
  ExpectBadInput(R"({"job": "simulate", "l": -1})", {"l = -1", "must be > 0"});
}

TEST(BadInput, NegativeMuIsRejected) {
  ExpectBadInput(R"({"job": "simulate", "mu": -0.5})", {"mu = -0.5", "must be >= 0"});
}

TEST(BadInput, NegativeMuInASweepListNamesTheEntry) {
  ExpectBadInput(R"({"job": "sweep", "sweep": {"parameter": "mu", "values": [0.5, -1]}})",
                 {"sweep.values[1]", "mu = -1"});
}

TEST(BadInput, SweepRangeWithStartAboveStopIsEmpty) {
  ExpectBadInput(
      R"({"job": "sweep", "sweep": {"parameter": "mu", "start": 4, "stop": 3.5, "step": 0.01}})",
      {"sweep.start = 4", "sweep.stop = 3.5", "empty sweep range"});
}

TEST(BadInput, SweepRangeWithZeroStepIsEmpty) {
  ExpectBadInput(
      R"({"job": "sweep", "sweep": {"parameter": "mu", "start": 0, "stop": 3.5, "step": 0}})",
      {"sweep.step = 0", "must be > 0"});
}

TEST(BadInput, SweepRangeWithNegativeStepIsEmpty) {
  ExpectBadInput(
      R"({"job": "sweep", "sweep": {"parameter": "mu", "start": 0, "stop": 3.5, "step": -0.01}})",
      {"sweep.step = -0.01", "must be > 0"});
}

TEST(BadInput, SweepWithEmptyValueListIsEmpty) {
  ExpectBadInput(R"({"job": "sweep", "sweep": {"parameter": "mu", "values": []}})",
                 {"\"sweep.values\" is empty"});
}

TEST(BadInput, UnknownSweepParameterSuggests) {
  ExpectBadInput(R"({"job": "sweep", "sweep": {"parameter": "muu", "values": [1]}})",
                 {"sweep.parameter = \"muu\"", "did you mean \"mu\"?"});
}

TEST(BadInput, UnknownJobKindSuggests) {
  ExpectBadInput(R"({"job": "simulat"})", {"job = \"simulat\"", "did you mean \"simulate\"?"});
}

TEST(BadInput, KeyOfAnotherVoltageTypeIsNamed) {
  ExpectBadInput(R"({"job": "simulate", "voltage": {"type": "constant", "v0": 6, "v1": 2}})",
                 {"\"voltage.v1\" does not apply to a \"constant\" voltage"});
}

TEST(BadInput, DuplicateKeyIsRejected) {
  ExpectBadInput(R"({"job": "simulate", "mu": 1, "mu": 2})", {"duplicate key \"mu\""});
}

TEST(BadInput, SineShorthandAndVoltageObjectTogetherAreRejected) {
  ExpectBadInput(R"({"job": "simulate", "v1": 3, "voltage": {"type": "constant", "v0": 6}})",
                 {"\"v1\"", "\"voltage\"", "not both"});
}

// ---- friction models -----------------------------------------------------------

TEST(BadInput, FrictionFieldBreakpointsNotIncreasing) {
  ExpectBadInput(R"({"job": "simulate", "friction_field": {"x": [0.002, 0.001], "mu": [1, 1, 1]}})",
                 {"friction_field.x[1] = 0.001", "strictly increasing", "previous 0.002"});
}

TEST(BadInput, FrictionFieldBreakpointOutsideTheStroke) {
  ExpectBadInput(R"({"job": "simulate", "d": 0.01, "friction_field": {"x": [0.02], "mu": [1, 1]}})",
                 {"friction_field.x[0] = 0.02", "inside (-d, d) = (-0.01, 0.01)"});
}

TEST(BadInput, FrictionFieldWithTooFewValues) {
  ExpectBadInput(R"({"job": "simulate", "friction_field": {"x": [0.002], "mu": [1]}})",
                 {"friction_field.mu has 1 value", "must have 2"});
  ExpectBadInput(R"({"job": "simulate",
      "friction_field": {"x": [0.002], "mu": [1, 1], "mu_static": [1, 1, 1]}})",
                 {"friction_field.mu_static has 3 values", "must have 2"});
}

TEST(BadInput, FrictionFieldWithANegativeValue) {
  ExpectBadInput(R"({"job": "simulate", "friction_field": {"x": [0.002], "mu": [1, -0.5]}})",
                 {"friction_field.mu[1] = -0.5", ">= 0"});
}

TEST(BadInput, FrictionFieldWithoutMuOrWithAMisspeltKey) {
  ExpectBadInput(R"({"job": "simulate", "friction_field": {"x": [0.001]}})",
                 {"\"friction_field.mu\" is required"});
  ExpectBadInput(R"({"job": "simulate", "friction_field": {"muu": [1]}})",
                 {"unknown key \"muu\" in \"friction_field\"", "did you mean \"mu\"?"});
}

TEST(BadInput, FrictionFieldTogetherWithTopLevelMu) {
  ExpectBadInput(R"({"job": "simulate", "mu_static": 1.2, "friction_field": {"mu": [1]}})",
                 {"\"mu_static\"", "\"friction_field\"", "not both"});
}

TEST(BadInput, SweepOverMuOfAFrictionFieldNamesItsSegments) {
  ExpectBadInput(R"({"job": "sweep", "friction_field": {"x": [0], "mu": [1, 2]},
      "sweep": {"parameter": "mu", "values": [1, 2]}})",
                 {"sweep.parameter = \"mu\"", "\"mu_1\" ... \"mu_2\""});
}

TEST(BadInput, NegativeViscousCartFrictionAndZeroStribeckExponent) {
  ExpectBadInput(R"({"job": "simulate", "c_v": -1})", {"c_v = -1", ">= 0 [N s/m]"});
  ExpectBadInput(R"({"job": "simulate", "v_stribeck": 0.01, "stribeck_exponent": 0})",
                 {"stribeck_exponent = 0", "> 0"});
}

TEST(BadInput, CsvWithMissingColumnNamesFileLineAndColumn) {
  ExpectBadInput(kCsvJob, {"data/v.csv:1:", "no column \"voltage\"", "did you mean \"volts\"?"},
                 {{"data/v.csv", "t,volts\n0,1\n1,2\n"}});
}

TEST(BadInput, CsvWithNanNamesFileLineAndColumn) {
  ExpectBadInput(kCsvJob, {"data/v.csv:4:", "column \"voltage\"", "\"nan\""},
                 {{"data/v.csv", "t,voltage\n0,1\n0.5,2\n1,nan\n"}});
}

TEST(BadInput, CsvWithNonNumberNamesFileLineAndColumn) {
  ExpectBadInput(kCsvJob, {"data/v.csv:3:", "column \"voltage\"", "\"x\" is not a finite number"},
                 {{"data/v.csv", "t,voltage\n0,1\n1,x\n"}});
}

TEST(BadInput, CsvWithUnsortedTimeNamesFileLineAndColumn) {
  ExpectBadInput(kCsvJob,
                 {"data/v.csv:4:", "column \"t\"", "time 0.5", "strictly increasing"},
                 {{"data/v.csv", "t,voltage\n0,1\n1,2\n0.5,3\n"}});
}

TEST(BadInput, CsvWithADuplicateColumnNamesItAndBothPositions) {
  // Two columns of the name read would make the data ambiguous (taking the
  // first silently reads a column the user may not mean).
  ExpectBadInput(kCsvJob,
                 {"data/v.csv:1:", "column \"voltage\" appears twice in the header",
                  "(columns 2 and 3)"},
                 {{"data/v.csv", "t,voltage,voltage\n0,1,2\n1,2,3\n"}});
}

TEST(BadInput, CsvThatDoesNotExistIsNamed) {
  ExpectBadInput(kCsvJob, {"voltage.csv = \"data/v.csv\"", "file not found"});
}

// The identify job's sensor and candidate keys, on a small valid trace.
const char* const kTrace = "t,current,angle\n0,13,1.57\n0.001,13.1,1.57\n0.002,13.2,1.57\n"
                           "0.003,13.2,1.58\n0.004,13.3,1.59\n";

std::string IdentifyJob(const std::string& keys) {
  return R"({"job": "identify", "trace": "t.csv", )" + keys + "}";
}

TEST(BadInput, UnknownQuantizerSuggests) {
  ExpectBadInput(IdentifyJob(R"("counts_per_rev": 1000, "quantizer": "flor")"),
                 {"quantizer", "flor", "floor"}, {{"t.csv", kTrace}});
}

TEST(BadInput, NegativeEncoderCountsAreRejected) {
  ExpectBadInput(IdentifyJob(R"("counts_per_rev": -1000)"), {"counts_per_rev", "-1000"},
                 {{"t.csv", kTrace}});
}

TEST(BadInput, DelayLongerThanTheRecordIsRejected) {
  ExpectBadInput(IdentifyJob(R"("delay": 0.5)"),
                 {"t.csv", "delay = 0.5", "shorter than the record"}, {{"t.csv", kTrace}});
}

TEST(BadInput, TraceWithADuplicateChannelColumnNamesItAndBothPositions) {
  ExpectBadInput(IdentifyJob(R"("use_recorded_voltage": true)"),
                 {"t.csv:1:", "column \"current\" appears twice in the header",
                  "(columns 3 and 5)"},
                 {{"t.csv", "t,voltage,current,angle,current\n0,4,13,1.57,13\n"
                            "0.001,4,13.1,1.57,13\n0.002,4,13.2,1.57,13\n"}});
}

TEST(BadInput, MultipleShootingWithASmoothedVoltageIsRejected) {
  ExpectBadInput(IdentifyJob(R"("use_recorded_voltage": true, "voltage_input": "smooth",
                                "fit": {"method": "multiple_shooting"})"),
                 {"t.csv", "voltage_input = \"smooth\"", "multiple shooting"},
                 {{"t.csv", "t,current,angle,voltage\n0,13,1.57,4\n0.001,13.1,1.57,4.1\n"
                            "0.002,13.2,1.57,4.2\n0.003,13.2,1.58,4.3\n0.004,13.3,1.59,4.4\n"}});
}

TEST(BadInput, CandidateNamingAnUnknownTermIsRejected) {
  ExpectBadInput(
      IdentifyJob(R"("fit": {"candidates": [{"name": "coulomb", "add": []},
                                            {"name": "viscous", "add": ["c_vv"]}]})"),
      {"fit.candidates[1].add[0]", "c_vv", "not a fittable parameter"}, {{"t.csv", kTrace}});
}

TEST(BadInput, MissingJobFileIsBadInput) {
  ScratchDir dir("missing");
  const CliResult r = RunCli(dir.path(), "run nothing.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nothing.json"), std::string::npos);
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(BadInput, OutDirThatIsNotAResultIsNeverReplaced) {
  ScratchDir dir("precious");
  WriteFile(dir / "job.json", R"({"job": "simulate", "t_a": 1})");
  WriteFile(dir / "precious/notes.txt", "keep me");
  const auto expect_refused = [&] {
    const CliResult r = RunCli(dir.path(), "run job.json --out precious");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("not a stickslip result directory"), std::string::npos) << r.err;
    EXPECT_EQ(ReadFile(dir / "precious/notes.txt"), "keep me");
    EXPECT_FALSE(fs::exists(dir / "precious.partial"));
  };
  expect_refused();
  // A file named result.json does not make a directory a result of ours:
  // only the stamp a run writes does.
  WriteFile(dir / "precious/result.json", "{}");
  expect_refused();
}

// An ensemble job around one "parameters" object.
std::string EnsembleJob(const std::string& parameters, const std::string& extra = "") {
  return R"({"job": "ensemble", "t_a": 1, "ensemble": {"samples": 16)" + extra +
         R"(, "parameters": )" + parameters + "}}";
}

TEST(BadInput, EnsembleUnknownDistribution) {
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "normall", "mean": 1, "sd": 0.1}})"),
                 {"ensemble.parameters.mu.distribution = \"normall\"", "did you mean \"normal\""});
}

TEST(BadInput, EnsembleLowerAboveUpper) {
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "uniform", "lower": 2, "upper": 1}})"),
                 {"ensemble.parameters.mu.lower = 2 >= upper = 1"});
  ExpectBadInput(
      EnsembleJob(R"({"mu": {"distribution": "truncated_normal", "mean": 1, "sd": 0.1, "lower": 1.5, "upper": 1.2}})"),
      {"ensemble.parameters.mu.lower = 1.5 >= upper = 1.2"});
}

TEST(BadInput, EnsembleNonPositiveSd) {
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "normal", "mean": 1, "sd": 0}})"),
                 {"ensemble.parameters.mu.sd = 0: must be > 0"});
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "lognormal", "median": 1, "sigma_log": -0.2}})"),
                 {"ensemble.parameters.mu.sigma_log = -0.2: must be > 0"});
}

TEST(BadInput, EnsembleUnknownParameterName) {
  ExpectBadInput(EnsembleJob(R"({"muu": {"distribution": "uniform", "lower": 0, "upper": 1}})"),
                 {"ensemble.parameters.muu", "not a scalar parameter", "did you mean \"mu\""});
}

TEST(BadInput, EnsembleDrawsOutsideTheParametersRange) {
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "normal", "mean": 0.4, "sd": 0.1}})"),
                 {"ensemble.parameters.mu: normal(mean 0.4, sd 0.1) draws values down to",
                  "must be >= 0"});
}

TEST(BadInput, EnsembleDrawsOfAnUnsupportedMagnitude) {
  // A drawn value is held to the rule of the job's own numbers (a top-level
  // "mu": 3e100 is refused): 0 or 1e-100 <= |x| <= 1e100. Known before
  // anything runs, from the draws at the extremes and nearest 0.
  const std::string rule = "outside the supported range of numbers (0 or 1e-100 <= |x| <= 1e100)";
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "lognormal", "median": 1e99, "sigma_log": 1}})"),
                 {"ensemble.parameters.mu: lognormal(median 1e+99, sigma_log 1) draws values up to",
                  rule});
  ExpectBadInput(EnsembleJob(R"({"l": {"distribution": "gamma", "mean": 1e99, "cv": 1}})"),
                 {"ensemble.parameters.l: gamma(mean 1e+99, cv 1) draws values up to", rule});
  ExpectBadInput(EnsembleJob(R"({"v1": {"distribution": "normal", "mean": 0, "sd": 2e99}})"),
                 {"ensemble.parameters.v1: normal(mean 0, sd 2e+99) draws values down to", rule});
  // Tiny nonzero draws: a lognormal so wide its lower tail leaves the
  // range, and distributions of a tiny scale across 0.
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "lognormal", "median": 1, "sigma_log": 100}})"),
                 {"ensemble.parameters.mu: lognormal(median 1, sigma_log 100) draws values"});
  ExpectBadInput(EnsembleJob(R"({"omega0": {"distribution": "normal", "mean": 0, "sd": 1e-90}})"),
                 {"ensemble.parameters.omega0: normal(mean 0, sd 1e-90) draws values as near 0 as",
                  rule});
  ExpectBadInput(EnsembleJob(R"({"v0": {"distribution": "uniform", "lower": 0, "upper": 1e-100}})"),
                 {"ensemble.parameters.v0: uniform(lower 0, upper 1e-100) draws values as near 0 as",
                  rule});
  ExpectBadInput(EnsembleJob("{}", R"(, "friction_field": {"rate": 10,
                     "mu": {"distribution": "lognormal", "median": 1e99, "sigma_log": 1}})"),
                 {"ensemble.friction_field.mu: lognormal(median 1e+99, sigma_log 1) draws values up to",
                  rule});
  // Across 0 at an ordinary scale the draws nearest 0 are ~1e-17: accepted.
  ScratchDir dir("draws");
  WriteFile(dir / "job.json",
            EnsembleJob(R"({"omega0": {"distribution": "normal", "mean": 0, "sd": 0.1},
                            "v0": {"distribution": "uniform", "lower": -1, "upper": 1}})"));
  const CliResult r = RunCli(dir.path(), "validate job.json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(BadInput, EnsembleRandomFrictionField) {
  const std::string mu = R"("mu": {"distribution": "uniform", "lower": 0.5, "upper": 1.5})";
  ExpectBadInput(EnsembleJob("{}", R"(, "friction_field": {"rate": -2, )" + mu + "}"),
                 {"ensemble.friction_field.rate = -2: must be a finite number >= 0"});
  ExpectBadInput(
      EnsembleJob("{}", R"(, "friction_field": {"rate": 10, "x_range": [-0.02, 0.005], )" + mu + "}"),
      {"ensemble.friction_field.x_range = [-0.02, 0.005]: must be an interval inside the rail "
       "[-d, d] = [-0.01, 0.01] [m]"});
  ExpectBadInput(EnsembleJob("{}", R"(, "friction_field": {"rate": 10, "mu": {"distribution": "normal", "mean": 1, "sd": 0.3}})"),
                 {"ensemble.friction_field.mu: normal(mean 1, sd 0.3) draws values down to",
                  "must be finite and >= 0"});
  ExpectBadInput(EnsembleJob("{}", R"(, "friction_field": {"mu": {"distribution": "uniform", "lower": 0, "upper": 1}})"),
                 {"ensemble.friction_field.rate", "is required"});
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "uniform", "lower": 0.5, "upper": 1}})",
                             R"(, "friction_field": {"rate": 10, )" + mu + "}"),
                 {"ensemble.parameters.mu: the random friction_field draws the friction coefficients"});
}

TEST(BadInput, EnsembleKeysOfAnotherDistributionAndMissingKeys) {
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "uniform", "lower": 0, "upper": 1, "sd": 1}})"),
                 {"unknown key \"sd\""});
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "gamma", "mean": 1}})"),
                 {"ensemble.parameters.mu.cv", "is required for a gamma distribution"});
  ExpectBadInput(R"({"job": "ensemble", "ensemble": {"parameters": {}}})",
                 {"ensemble.samples", "is required"});
}

TEST(BadInput, EnsembleReplicatesThatDoNotDivideTheSamples) {
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "uniform", "lower": 0, "upper": 1}})",
                             R"(, "method": "qmc", "replicates": 5)"),
                 {"ensemble.samples = 16: must be a multiple of replicates = 5"});
  ExpectBadInput(EnsembleJob(R"({"mu": {"distribution": "uniform", "lower": 0, "upper": 1}})",
                             R"(, "replicates": 4)"),
                 {"ensemble.replicates = 4: only for \"method\": \"qmc\""});
}

TEST(BadInput, SweepConvergenceThresholdIsNamedByTheSweepsKey) {
  // The key is sweep.convergence_threshold (the library's member is
  // converged_threshold); a bad value is bad input whether or not
  // check_convergence uses it.
  for (const std::string check : {"true", "false"}) {
    SCOPED_TRACE(check);
    ExpectBadInput(R"({"job": "sweep", "t_a": 0.2, "sweep": {"parameter": "mu", "values": [1],
                       "check_convergence": )" + check + R"(, "convergence_threshold": -1}})",
                   {"sweep.convergence_threshold = -1: must be > 0 [s]"});
  }
}

TEST(BadInput, TheBoundsParamsPrintsAreTheOnesValidationApplies) {
  // Each row of `stickslip params` with a bound "> x" or ">= x": a job one
  // below it (at it, for ">") is refused naming the parameter; a row with no
  // bound takes -1. So the table never hides a bound that validation applies.
  ScratchDir dir("params");
  const CliResult table = RunCli(dir.path(), "params");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  const std::vector<std::string> lines = Lines(table.out);
  ASSERT_GT(lines.size(), 2u);
  const size_t bounds = lines[0].find("bounds"), description = lines[0].find("description");
  ASSERT_NE(description, std::string::npos) << lines[0];
  int checked = 0;
  for (size_t i = 1; i < lines.size() && !lines[i].empty(); ++i) {
    const std::string name = lines[i].substr(0, lines[i].find(' '));
    std::string bound = lines[i].substr(bounds, description - bounds);
    bound = bound.substr(0, bound.find_last_not_of(' ') + 1);
    SCOPED_TRACE(name + " [" + bound + "]");
    std::string value;
    if (bound.empty()) {
      value = "-1";
    } else if (bound.rfind(">= ", 0) == 0 || bound.rfind("> ", 0) == 0) {
      const bool strict = bound[1] == ' ';
      const double x = std::stod(bound.substr(strict ? 2 : 3));
      value = std::to_string(strict ? x : x - 1.0);
    } else {
      continue;  // friction_field, centripetal: not numbers
    }
    WriteFile(dir / "job.json", R"({"job": "simulate", ")" + name + R"(": )" + value + "}");
    const CliResult r = RunCli(dir.path(), "validate job.json");
    EXPECT_EQ(r.exit_code, bound.empty() ? 0 : 2) << r.err;
    if (!bound.empty()) EXPECT_NE(r.err.find(name + " = "), std::string::npos) << r.err;
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(BadInput, PoincareSweepNeedsAPeriodAndSamples) {
  ExpectBadInput(R"({"job": "sweep", "voltage": {"type": "constant", "v0": 4},
    "sweep": {"parameter": "mu", "values": [1], "poincare": true}})",
                 {"sweep.poincare: the constant voltage has no period",
                  "sweep.poincare.period"});
  ExpectBadInput(R"({"job": "sweep", "t_a": 2,
    "sweep": {"parameter": "mu", "values": [1], "poincare": {"t_skip": 5}}})",
                 {"sweep.poincare.t_skip = 5 >= t_a = 2"});
}

TEST(BadInput, BadCommandLineIsExitCode2) {
  ScratchDir dir("cmdline");
  EXPECT_EQ(RunCli(dir.path(), "").exit_code, 2);
  EXPECT_EQ(RunCli(dir.path(), "run").exit_code, 2);
  EXPECT_EQ(RunCli(dir.path(), "run job.json --threads -1").exit_code, 2);
  EXPECT_EQ(RunCli(dir.path(), "frobnicate").exit_code, 2);
  EXPECT_EQ(RunCli(dir.path(), "--help").exit_code, 0);
}

}  // namespace
}  // namespace stickslip::cli::testing

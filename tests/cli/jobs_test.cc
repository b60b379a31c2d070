// Jobs end to end: results follow the contract, sweeps resume after a kill
// without recomputing or losing points, threads do not change numbers, and
// the shipped configs are valid.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "errors.h"
#include "job.h"
#include "stickslip/hybrid_simulator.h"
#include "json_reader.h"
#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

Json ReadJson(const fs::path& path) { return Json::parse(ReadFile(path)); }

struct InProcess {
  int exit_code{-1};
  RunReport report;
  std::string out, err;
};

InProcess RunJob(const fs::path& job, const fs::path& out_dir,
              std::optional<int> threads = std::nullopt) {
  RunRequest request;
  request.job_file = job;
  request.out_dir = out_dir;
  request.threads = threads;
  std::ostringstream out, err;
  InProcess r;
  r.exit_code = RunCommand(request, out, err, &r.report);
  r.out = out.str();
  r.err = err.str();
  return r;
}

bool GnuplotAvailable() {
  return std::system("command -v gnuplot > /dev/null 2>&1") == 0;
}

// A short run of the paper's set-up with stick and slip (mu = 1.0).
const char* const kSimulateJob = R"({
  "job": "simulate", "mu": 1.0, "t_a": 3,
  "output": {"sample_interval": 0.01}
})";

TEST(SimulateJob, ResultHasTheContractKeysAndFiles) {
  ScratchDir dir("simulate");
  WriteFile(dir / "job.json", kSimulateJob);
  const InProcess r = RunJob(dir / "job.json", dir / "res");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "res.partial"));

  const Json j = ReadJson(dir / "res/result.json");
  for (const char* key : {"job", "ok", "message", "stick_time", "stick_episodes",
                          "reversals", "reversal_times", "energy", "events", "stats",
                          "scenario", "wall_seconds"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["job"], "simulate");
  EXPECT_EQ(j["ok"], true);
  EXPECT_TRUE(j["reversals"].is_number_integer());
  EXPECT_EQ(j["reversals"].get<size_t>(), j["reversal_times"].size());
  ASSERT_FALSE(j["stick_episodes"].empty()) << "mu = 1 sticks within 3 s";
  for (const Json& e : j["stick_episodes"]) {
    EXPECT_TRUE(e.contains("start") && e.contains("end") && e.contains("alpha"));
  }
  for (const char* key : {"input", "resistive", "damping", "friction", "delta_kinetic",
                          "delta_magnetic", "residual", "relative_residual"}) {
    EXPECT_TRUE(j["energy"].contains(key)) << key;
  }
  for (const char* key : {"t", "kind", "from", "to", "alpha", "omega", "c"}) {
    EXPECT_TRUE(j["events"][0].contains(key)) << key;
  }
  for (const char* key : {"steps", "rhs_evaluations", "failed_steps"}) {
    EXPECT_TRUE(j["stats"].contains(key)) << key;
  }
  // The scenario documents every resolved value, defaults included.
  const Json& s = j["scenario"];
  for (const char* key : {"l", "r", "k_e", "j_m", "b_m", "m", "d", "g", "mu",
                          "mu_static", "centripetal", "t_a", "alpha0", "omega0", "c0",
                          "voltage", "solver", "output"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  EXPECT_EQ(s["voltage"]["type"], "sine");
  EXPECT_EQ(s["c0"].get<double>(), 4.0 / 0.307);  // v(0)/r, the paper's c(0)

  const std::vector<std::string> trajectory = Lines(ReadFile(dir / "res/trajectory.csv"));
  EXPECT_EQ(trajectory[0], "t,alpha,omega,c,v,mode");
  EXPECT_EQ(trajectory.size(), 1u + 301u);  // t = 0, 0.01, ..., 3
  EXPECT_EQ(Lines(ReadFile(dir / "res/events.csv"))[0], "t,kind,from,to,alpha,omega,c");
  EXPECT_EQ(Lines(ReadFile(dir / "res/events.csv")).size(), 1u + j["events"].size());
  if (GnuplotAvailable()) EXPECT_TRUE(fs::exists(dir / "res/simulate.png"));
}

TEST(SimulateJob, StickTimeIsTheSumOfEpisodeDurations) {
  ScratchDir dir("identity");
  WriteFile(dir / "job.json", R"({"job": "simulate", "mu": 1.3, "t_a": 5,
                                  "output": {"plot": false}})");
  ASSERT_EQ(RunJob(dir / "job.json", dir / "res").exit_code, 0);
  const Json j = ReadJson(dir / "res/result.json");
  double sum = 0.0;
  for (const Json& e : j["stick_episodes"]) {
    EXPECT_LE(e["start"].get<double>(), e["end"].get<double>());
    sum += e["end"].get<double>() - e["start"].get<double>();
  }
  // An identity, up to the rounding of summing n durations <= t_a in a
  // possibly different order: n * t_a * 2^-52 is far below 1e-12 s here.
  EXPECT_NEAR(j["stick_time"].get<double>(), sum, 1e-12);
  EXPECT_GT(sum, 0.0);
}

TEST(SimulateJob, PlotWindowZoomsThePlotOnly) {
  ScratchDir dir("window");
  WriteFile(dir / "job.json", R"({"job": "simulate", "mu": 1.3, "t_a": 3,
                                  "output": {"plot_window": [1, 1.5]}})");
  ASSERT_EQ(RunJob(dir / "job.json", dir / "res").exit_code, 0);
  const std::string gp = ReadFile(dir / "res/simulate.gp");
  EXPECT_NE(gp.find("set xrange [1:1.5]"), std::string::npos) << gp;
  // The trajectory still covers the whole horizon.
  const std::vector<std::string> rows = Lines(ReadFile(dir / "res/trajectory.csv"));
  EXPECT_EQ(rows.back().rfind("3,", 0), 0u) << rows.back();
  const Json j = ReadJson(dir / "res/result.json");
  EXPECT_EQ(j["scenario"]["output"]["plot_window"], Json::parse("[1, 1.5]"));
}

TEST(SimulateJob, ReversalsAreCountedWhenTheVoltageChangesSign) {
  ScratchDir dir("reversals");
  WriteFile(dir / "job.json", R"({"job": "simulate", "mu": 0.3, "v0": 0, "v1": 6,
                                  "omega_v": 10, "t_a": 3, "output": {"plot": false}})");
  ASSERT_EQ(RunJob(dir / "job.json", dir / "res").exit_code, 0);
  const Json j = ReadJson(dir / "res/result.json");
  EXPECT_GT(j["reversals"].get<long>(), 0);
  EXPECT_EQ(j["reversals"].get<size_t>(), j["reversal_times"].size());
}

TEST(SimulateJob, SensitivityReportsEveryEstimateField) {
  ScratchDir dir("sensitivity");
  WriteFile(dir / "job.json", R"({"job": "simulate", "mu": 1.0, "t_a": 2,
      "sensitivity": {"tight_factor": 100, "lyapunov": true}, "output": {"plot": false}})");
  const InProcess r = RunJob(dir / "job.json", dir / "res");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = ReadJson(dir / "res/result.json");
  ASSERT_TRUE(j.contains("sensitivity"));
  for (const char* key : {"ok", "message", "stick_time", "stick_time_tight",
                          "stick_time_difference", "converged",
                          "leading_episodes_agreeing", "episodes", "lyapunov"}) {
    EXPECT_TRUE(j["sensitivity"].contains(key)) << key;
  }
  for (const char* key : {"ok", "message", "exponent", "std_error", "from", "to", "intervals",
                          "decade_time", "simulations"}) {
    EXPECT_TRUE(j["sensitivity"]["lyapunov"].contains(key)) << key;
  }
  EXPECT_EQ(j["sensitivity"]["stick_time"], j["stick_time"]);
}

TEST(SimulateJob, ResolvedScenarioReadsBackAsTheSameJob) {
  ScratchDir dir("roundtrip");
  WriteFile(dir / "v.csv", "t,v\n0,4\n0.5,8\n1,0\n2,6\n");
  WriteFile(dir / "job.json", R"({"job": "simulate", "mu": 0.9, "mu_static": 1.1,
      "t_a": 2, "voltage": {"type": "piecewise_linear", "csv": "v.csv"},
      "solver": {"preset": "paper", "rtol": 1e-6}, "output": {"plot": false}})");
  ASSERT_EQ(RunJob(dir / "job.json", dir / "res").exit_code, 0);
  const Json scenario = ReadJson(dir / "res/result.json")["scenario"];
  EXPECT_EQ(scenario["solver"]["method"], "dopri54");  // from the preset
  EXPECT_EQ(scenario["solver"]["max_step"], 1e-4);     // from the preset
  EXPECT_EQ(scenario["solver"]["rtol"], 1e-6);         // explicit key wins
  EXPECT_EQ(scenario["voltage"]["values"], Json::parse("[4, 8, 0, 6]"));
  WriteFile(dir / "again.json", scenario.dump());
  std::unique_ptr<Job> again = LoadJob(dir / "again.json");
  EXPECT_EQ(again->Resolved(RunContext{}), scenario);
}

TEST(SimulateJob, FailedSimulationWritesAResultAndExitsWith1) {
  ScratchDir dir("fail");
  WriteFile(dir / "job.json", R"({"job": "simulate", "mu": 1.0, "t_a": 3,
      "solver": {"max_events": 2}, "output": {"plot": false}})");
  const CliResult r = RunCli(dir.path(), "run job.json --out res");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("error: "), std::string::npos);
  const Json j = ReadJson(dir / "res/result.json");
  EXPECT_EQ(j["ok"], false);
  EXPECT_NE(j["message"], "not run");
}

TEST(SimulateJob, RerunReplacesTheResultDirectoryWhole) {
  ScratchDir dir("replace");
  WriteFile(dir / "job.json", R"({"job": "simulate", "t_a": 1, "output": {"plot": false}})");
  ASSERT_EQ(RunCli(dir.path(), "run job.json -q").exit_code, 0);
  WriteFile(dir / "out/job/stale.txt", "from an older run");
  ASSERT_EQ(RunCli(dir.path(), "run job.json -q").exit_code, 0);
  EXPECT_TRUE(fs::exists(dir / "out/job/result.json"));
  EXPECT_FALSE(fs::exists(dir / "out/job/stale.txt"));
  EXPECT_FALSE(fs::exists(dir / "out/job.partial"));
  EXPECT_FALSE(fs::exists(dir / "out/job.old"));
}

TEST(SimulateJob, MissingGnuplotIsAWarningNotAFailure) {
  ScratchDir dir("nognuplot");
  WriteFile(dir / "job.json", R"({"job": "simulate", "t_a": 1})");
  const CliResult r = RunCli(dir.path(), "run job.json -q", "PATH=/nonexistent");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: gnuplot not found"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out/job/result.json"));
  EXPECT_FALSE(fs::exists(dir / "out/job/simulate.png"));
}

// ---- sweeps -----------------------------------------------------------------

// Nine points across the onset of stick, 2 s each: fast, and not all alike.
const char* const kSweepJob = R"({
  "job": "sweep", "t_a": 2,
  "sweep": {"parameter": "mu", "start": 0.4, "stop": 1.2, "step": 0.1, "threads": 2},
  "output": {"plot": false}
})";

// The "points" of a result without anything that depends on timing.
Json Points(const fs::path& result) { return ReadJson(result)["points"]; }

TEST(SweepJob, ResultHasTheContractKeys) {
  ScratchDir dir("sweep");
  WriteFile(dir / "job.json", R"({"job": "sweep", "t_a": 2,
      "sweep": {"parameter": "mu", "values": [0.3, 0.57, 1.0], "check_convergence": true}})");
  const InProcess r = RunJob(dir / "job.json", dir / "res");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = ReadJson(dir / "res/result.json");
  EXPECT_EQ(j["job"], "sweep");
  EXPECT_EQ(j["parameters"], Json::parse(R"(["mu"])"));
  ASSERT_EQ(j["points"].size(), 3u);
  EXPECT_EQ(j["points"][1]["mu"], 0.57);
  for (const Json& p : j["points"]) {
    for (const char* key : {"mu", "stick_time", "ok", "stick_episodes", "reversals",
                            "stick_time_tight", "converged"}) {
      EXPECT_TRUE(p.contains(key)) << key;
    }
  }
  EXPECT_TRUE(j["unconverged_points"].is_number_integer());
  EXPECT_TRUE(j.contains("wall_seconds"));
  EXPECT_TRUE(j["scenario"]["sweep"]["check_convergence"].get<bool>());
  EXPECT_EQ(Lines(ReadFile(dir / "res/sweep.csv")).size(), 4u);
  if (GnuplotAvailable()) EXPECT_TRUE(fs::exists(dir / "res/sweep.png"));
}

TEST(SweepJob, RangeValuesAreTheDecimalsTheUserWrote) {
  ScratchDir dir("decimals");
  WriteFile(dir / "job.json", R"({"job": "sweep", "t_a": 0.5,
      "sweep": {"parameter": "mu", "start": 0.5, "stop": 0.6, "step": 0.01},
      "output": {"plot": false}})");
  ASSERT_EQ(RunJob(dir / "job.json", dir / "res").exit_code, 0);
  const Json points = Points(dir / "res/result.json");
  ASSERT_EQ(points.size(), 11u);
  EXPECT_EQ(points[7]["mu"].get<double>(), 0.57);  // not 0.5700000000000001
  EXPECT_EQ(points[10]["mu"].get<double>(), 0.6);
}

TEST(SweepJob, TwoThreadsGiveTheSameNumbersAsOne) {
  ScratchDir dir("threads");
  WriteFile(dir / "job.json", kSweepJob);
  const InProcess one = RunJob(dir / "job.json", dir / "one", 1);
  const InProcess two = RunJob(dir / "job.json", dir / "two", 2);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(Points(dir / "one/result.json").dump(), Points(dir / "two/result.json").dump());
  EXPECT_EQ(ReadFile(dir / "one/sweep.csv"), ReadFile(dir / "two/sweep.csv"));
  EXPECT_EQ(ReadJson(dir / "two/result.json")["scenario"]["sweep"]["threads"], 2);
}

// Simulates a kill after `keep` finished points: DIR.partial holds the
// header and `keep` lines of points.jsonl plus half of the next line, and
// no DIR exists.
void SimulateKill(const fs::path& finished, const fs::path& final_dir, size_t keep) {
  const std::vector<std::string> lines = Lines(ReadFile(finished / "points.jsonl"));
  ASSERT_GT(lines.size(), keep + 1);
  std::string text;
  for (size_t i = 0; i <= keep; ++i) text += lines[i] + "\n";
  text += lines[keep + 1].substr(0, lines[keep + 1].size() / 2);  // cut mid-write
  fs::path partial = final_dir;
  partial += ".partial";
  const std::string stamp = ReadFile(finished / ".stickslip-dir");  // what a run stamps
  fs::remove_all(final_dir);
  fs::remove_all(partial);
  WriteFile(partial / "points.jsonl", text);
  WriteFile(partial / ".stickslip-dir", stamp);
}

TEST(SweepJob, KilledSweepResumesWithoutRedoingOrLosingPoints) {
  ScratchDir dir("resume");
  WriteFile(dir / "job.json", kSweepJob);
  const InProcess fresh = RunJob(dir / "job.json", dir / "fresh");
  ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
  EXPECT_EQ(fresh.report.units_computed, 9);

  ASSERT_EQ(RunJob(dir / "job.json", dir / "res").exit_code, 0);
  SimulateKill(dir / "res", dir / "res", 3);
  const std::vector<std::string> kept =
      Lines(ReadFile(dir / "res.partial/points.jsonl"));

  const InProcess resumed = RunJob(dir / "job.json", dir / "res");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(resumed.report.units_resumed, 3);
  EXPECT_EQ(resumed.report.units_computed, 6);  // the 3 kept points were skipped
  EXPECT_NE(resumed.err.find("resuming: 3 of 9 points"), std::string::npos) << resumed.err;
  EXPECT_NE(resumed.err.find("ignored 1 incomplete"), std::string::npos) << resumed.err;
  EXPECT_FALSE(fs::exists(dir / "res.partial"));

  // Bit for bit the numbers of an uninterrupted run.
  EXPECT_EQ(Points(dir / "res/result.json").dump(), Points(dir / "fresh/result.json").dump());
  EXPECT_EQ(ReadFile(dir / "res/sweep.csv"), ReadFile(dir / "fresh/sweep.csv"));
  // The kept lines (with their original wall times) are still there, verbatim.
  const std::vector<std::string> now = Lines(ReadFile(dir / "res/points.jsonl"));
  ASSERT_EQ(now.size(), 10u);  // header + 9 points
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(now[i], kept[i]);
}

TEST(SweepJob, PartialResultsOfADifferentJobAreNotReused) {
  ScratchDir dir("fingerprint");
  WriteFile(dir / "job.json", kSweepJob);
  ASSERT_EQ(RunJob(dir / "job.json", dir / "res").exit_code, 0);
  SimulateKill(dir / "res", dir / "res", 4);
  // The same sweep with another horizon: none of the old points apply.
  std::string changed = kSweepJob;
  changed.replace(changed.find("\"t_a\": 2"), 8, "\"t_a\": 1");
  WriteFile(dir / "job.json", changed);
  const InProcess r = RunJob(dir / "job.json", dir / "res");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.report.units_resumed, 0);
  EXPECT_EQ(r.report.units_computed, 9);
  EXPECT_NE(r.err.find("from a different job"), std::string::npos) << r.err;
}

TEST(SweepJob, ThreadCountDoesNotInvalidateResumedPoints) {
  ScratchDir dir("resume_threads");
  WriteFile(dir / "job.json", kSweepJob);
  ASSERT_EQ(RunJob(dir / "job.json", dir / "res", 2).exit_code, 0);
  SimulateKill(dir / "res", dir / "res", 5);
  const InProcess r = RunJob(dir / "job.json", dir / "res", 1);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.report.units_resumed, 5);
  EXPECT_EQ(r.report.units_computed, 4);
}

TEST(SweepJob, ResumeWorksThroughTheCommandLine) {
  ScratchDir dir("resume_cli");
  WriteFile(dir / "job.json", kSweepJob);
  ASSERT_EQ(RunCli(dir.path(), "run job.json -q").exit_code, 0);
  const std::string fresh = Points(dir / "out/job/result.json").dump();
  SimulateKill(dir / "out/job", dir / "out/job", 2);
  const CliResult r = RunCli(dir.path(), "run job.json -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming: 2 of 9 points"), std::string::npos) << r.err;
  EXPECT_EQ(Points(dir / "out/job/result.json").dump(), fresh);
}

TEST(SweepJob, GridSweepNamesBothParametersInEveryPoint) {
  ScratchDir dir("grid");
  WriteFile(dir / "job.json", R"({"job": "sweep", "t_a": 1,
      "sweep": {"grid": [{"parameter": "mu", "values": [0.5, 1.0, 1.5]},
                         {"parameter": "v1", "start": 2, "stop": 4, "step": 2}]}})");
  const InProcess r = RunJob(dir / "job.json", dir / "res");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = ReadJson(dir / "res/result.json");
  EXPECT_EQ(j["parameters"], Json::parse(R"(["mu", "v1"])"));
  EXPECT_EQ(j["shape"], Json::parse("[3, 2]"));
  ASSERT_EQ(j["points"].size(), 6u);
  // Row-major: the last axis varies fastest.
  EXPECT_EQ(j["points"][1]["mu"], 0.5);
  EXPECT_EQ(j["points"][1]["v1"], 4.0);
  if (GnuplotAvailable()) EXPECT_TRUE(fs::exists(dir / "res/sweep.png"));
}

TEST(SweepJob, ProgressIsSilencedByQuiet) {
  ScratchDir dir("quiet");
  WriteFile(dir / "job.json", kSweepJob);
  const CliResult loud = RunCli(dir.path(), "run job.json --out a");
  const CliResult quiet = RunCli(dir.path(), "run job.json --out b --quiet");
  EXPECT_NE(loud.err.find("sweep: 9/9 points"), std::string::npos) << loud.err;
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(quiet.out, "");
}

// ---- shipped configs ----------------------------------------------------------

fs::path Config(const std::string& name) {
  return fs::path(STICKSLIP_SOURCE_DIR) / "configs" / name;
}

TEST(SweepJob, PoincareAndLyapunovOptionsWriteTheStrobeSamplesAndResume) {
  ScratchDir dir("poincare");
  WriteFile(dir / "job.json", R"({"job": "sweep", "t_a": 3,
    "sweep": {"parameter": "mu", "values": [0.8, 1.1, 1.4],
              "poincare": {"t_skip": 1}, "lyapunov": true}, "output": {"plot": false}})");
  const InProcess fresh = RunJob(dir / "job.json", dir / "fresh", 2);
  ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
  // t = 1 + k 2 pi / 30 <= 3: k = 0 .. 9, ten rows per point.
  const std::vector<std::string> rows = Lines(ReadFile(dir / "fresh/poincare.csv"));
  EXPECT_EQ(rows[0], "index,mu,k,t,omega,alpha_mod,c");
  EXPECT_EQ(rows.size(), 1u + 3 * 10);
  EXPECT_NE(Lines(ReadFile(dir / "fresh/sweep.csv"))[0].find(",lyapunov_exponent"),
            std::string::npos);
  const Json r = ReadJson(dir / "fresh/result.json");
  EXPECT_TRUE(r["points"][0].contains("lyapunov_exponent"));
  EXPECT_EQ(r["scenario"]["sweep"]["poincare"]["t_skip"], 1.0);
  // The strobe samples survive the journal: a resumed run writes the same file.
  ASSERT_EQ(RunJob(dir / "job.json", dir / "res", 2).exit_code, 0);
  SimulateKill(dir / "res", dir / "res", 1);
  const InProcess resumed = RunJob(dir / "job.json", dir / "res", 1);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(resumed.report.units_resumed, 1);
  EXPECT_EQ(ReadFile(dir / "res/poincare.csv"), ReadFile(dir / "fresh/poincare.csv"));
  EXPECT_EQ(ReadFile(dir / "res/sweep.csv"), ReadFile(dir / "fresh/sweep.csv"));
}

TEST(ShippedConfigs, PaperSimulateIsTheThirtySecondRunAtMuOne) {
  std::unique_ptr<Job> job = LoadJob(Config("paper_simulate.json"));
  EXPECT_EQ(job->kind(), "simulate");
  const Json j = job->Resolved(RunContext{});
  EXPECT_EQ(j["mu"], 1.0);
  EXPECT_EQ(j["t_a"], 30.0);
  EXPECT_EQ(j["voltage"], Json::parse(R"({"type":"sine","v0":4.0,"v1":4.0,"omega_v":30.0})"));
  EXPECT_EQ(j["l"], 1.880e-4);
  EXPECT_EQ(j["j_m"], 1.210e-4);
  EXPECT_EQ(j["centripetal"], "quadratic");
}

TEST(ShippedConfigs, PaperFig3SweepsMuFromZeroTo3_5InSteps0f0_01) {
  std::unique_ptr<Job> job = LoadJob(Config("paper_fig3.json"));
  EXPECT_EQ(job->kind(), "sweep");
  EXPECT_NE(job->Describe().find("351 points"), std::string::npos) << job->Describe();
  const Json j = job->Resolved(RunContext{});
  EXPECT_EQ(j["sweep"]["parameter"], "mu");
  EXPECT_EQ(j["t_a"], 30.0);
  // libsim's default solver, not the paper's preset.
  EXPECT_EQ(j["solver"]["method"], Json(stickslip::MethodName(stickslip::SimulatorOptions{}.method)));
}

TEST(ShippedConfigs, EveryConfigValidates) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(STICKSLIP_SOURCE_DIR) / "configs")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(LoadJob(entry.path()));
    const CliResult r =
        RunCli(STICKSLIP_SOURCE_DIR, "validate '" + entry.path().string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    ++count;
  }
  EXPECT_GE(count, 2);
}

}  // namespace
}  // namespace stickslip::cli::testing

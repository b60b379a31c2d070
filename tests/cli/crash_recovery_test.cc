// kill -9 at any moment, then the same command again: nothing lost, nothing
// duplicated, no stray directory. Deterministic kills use the crash points
// of cli/fault.h (STICKSLIP_CRASH_AT) at each rename of a commit and after
// journal records; timed kills (SIGKILL after a random delay) cover the
// moments in between. The reference for "nothing lost" is an uninterrupted
// run of the same job: a sweep's points are bit-identical for any split
// into runs (each point is an independent simulation of its own values).
// Also: the job budget ("limits") stops a run with exit code 1 and keeps a
// sweep's journal; the energy-ledger warning.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <random>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "json_reader.h"
#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

Json ReadJson(const fs::path& path) { return Json::parse(ReadFile(path)); }

// Nine 2 s points across the onset of stick (as in jobs_test.cc).
const char* const kSweepJob = R"({
  "job": "sweep", "t_a": 2,
  "sweep": {"parameter": "mu", "start": 0.4, "stop": 1.2, "step": 0.1, "threads": 2},
  "output": {"plot": false}
})";

const char* const kSimulateJob = R"({"job": "simulate", "mu": 1.0, "t_a": 1,
  "output": {"sample_interval": 0.01, "plot": false}})";

// Every directory entry next to the result, sorted: the result directory
// and, after a crash, its .partial and .old companions.
std::set<std::string> Companions(const fs::path& dir) {
  std::set<std::string> names;
  for (const std::string& n : Entries(dir)) {
    if (n.rfind("res", 0) == 0) names.insert(n);
  }
  return names;
}

// What a run computed, without wall times.
std::string Numbers(const fs::path& result_dir) {
  Json j = ReadJson(result_dir / "result.json");
  if (j.contains("points")) {
    for (Json& p : j["points"]) p.erase("wall_seconds");
    return j["points"].dump();
  }
  j.erase("wall_seconds");
  j.erase("scenario");
  return j.dump();
}

// Each index of a finished points.jsonl appears exactly once.
void ExpectEachPointOnce(const fs::path& journal, size_t points) {
  const std::vector<std::string> lines = Lines(ReadFile(journal));
  ASSERT_EQ(lines.size(), points + 1) << "header + one line per point";
  std::set<long> seen;
  for (size_t i = 1; i < lines.size(); ++i) {
    EXPECT_TRUE(seen.insert(Json::parse(lines[i])["index"].get<long>()).second) << lines[i];
  }
}

constexpr int kKilled = 128 + SIGKILL;  // the shell's status for a SIGKILLed command

TEST(CrashRecovery, SimulateKilledAtEachCommitRenameLosesNothing) {
  struct Point {
    const char* name;
    std::set<std::string> left;  // what the kill leaves beside the result
  };
  for (const Point& point : {Point{"commit-marked", {"res", "res.partial"}},
                             Point{"commit-moved-old", {"res.old", "res.partial"}},
                             Point{"commit-moved-new", {"res", "res.old"}}}) {
    SCOPED_TRACE(point.name);
    ScratchDir dir("crash_commit");
    WriteFile(dir / "job.json", kSimulateJob);
    ASSERT_EQ(RunCli(dir.path(), "run job.json --out fresh -q").exit_code, 0);
    ASSERT_EQ(RunCli(dir.path(), "run job.json --out res -q").exit_code, 0);
    const CliResult killed = RunCli(dir.path(), "run job.json --out res -q",
                                    std::string("STICKSLIP_CRASH_AT=") + point.name);
    ASSERT_EQ(killed.exit_code, kKilled) << killed.err;
    EXPECT_EQ(Companions(dir.path()), point.left);
    // Between the renames there is no res: the earlier result is in
    // res.old, the new one complete in res.partial.
    const CliResult again = RunCli(dir.path(), "run job.json --out res -q");
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(Companions(dir.path()), std::set<std::string>{"res"});
    EXPECT_EQ(Numbers(dir / "res"), Numbers(dir / "fresh"));
  }
}

TEST(CrashRecovery, SweepKilledAfterAnyPointResumesToTheSameNumbers) {
  ScratchDir dir("crash_sweep");
  WriteFile(dir / "job.json", kSweepJob);
  ASSERT_EQ(RunCli(dir.path(), "run job.json --out fresh -q").exit_code, 0);
  for (const char* crash : {"journal-record:1", "journal-record:5", "journal-record:9",
                            "commit-marked", "commit-moved-old", "commit-moved-new"}) {
    SCOPED_TRACE(crash);
    // A first kill, then a second one during the resumed run, then a run
    // to the end.
    ASSERT_EQ(RunCli(dir.path(), "run job.json --out res -q",
                     std::string("STICKSLIP_CRASH_AT=") + crash)
                  .exit_code,
              kKilled);
    RunCli(dir.path(), "run job.json --out res -q", "STICKSLIP_CRASH_AT=journal-record:2");
    const CliResult done = RunCli(dir.path(), "run job.json --out res -q");
    ASSERT_EQ(done.exit_code, 0) << done.err;
    EXPECT_EQ(Companions(dir.path()), std::set<std::string>{"res"});
    EXPECT_EQ(Numbers(dir / "res"), Numbers(dir / "fresh"));
    ExpectEachPointOnce(dir / "res/points.jsonl", 9);
  }
}

// Starts the CLI with `args` in `cwd` and SIGKILLs it after `delay`; true if
// it was killed (false: it finished first).
bool RunAndKill(const fs::path& cwd, const std::vector<std::string>& args,
                std::chrono::milliseconds delay) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(cwd.c_str()) != 0) _exit(127);
    std::vector<char*> argv;
    std::string binary = STICKSLIP_CLI_PATH;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  std::this_thread::sleep_for(delay);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFSIGNALED(status);
}

TEST(CrashRecovery, TimedKillsOfSweepIdentifyAndDesign) {
  ScratchDir dir("crash_timed");
  // A small trace to fit, made by the synthesize job.
  WriteFile(dir / "synth.json", R"({"job": "synthesize", "mu": 1.0, "t_a": 0.3,
      "synthesize": {"sample_rate": 200, "sigma_current": 0.01}})");
  ASSERT_EQ(RunCli(dir.path(), "run synth.json --out trace -q").exit_code, 0);
  const std::map<std::string, std::string> jobs = {
      {"sweep", kSweepJob},
      {"identify", R"({"job": "identify", "trace": "trace/trace.csv",
          "fit": {"parameters": {"mu": {"initial": 1.3, "lower": 0.5, "upper": 2}},
                  "starts": 3, "horizon_start": 0}, "output": {"plot": false}})"},
      {"design", R"({"job": "optimize", "mu": 2, "t_a": 1, "family": {"type": "sine"},
          "budget": {"v_peak": 8}, "search": {"global_samples": 8, "local_starts": 1,
          "max_iterations": 2, "robust_candidates": 1}, "output": {"plot": false}})"}};
  std::mt19937 rng(20240501);  // fixed: the same kill moments on every run
  for (const auto& [name, job] : jobs) {
    SCOPED_TRACE(name);
    WriteFile(dir / (name + ".json"), job);
    const std::string file = name + ".json";
    const CliResult fresh = RunCli(dir.path(), "run " + file + " --out fresh_" + name + " -q");
    ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
    // Kill moments spread over the run (of 0.2 - 2 s here), twice over the
    // resumed runs as well.
    for (int k = 0; k < 6; ++k) {
      const auto delay = std::chrono::milliseconds(std::uniform_int_distribution<int>(5, 700)(rng));
      RunAndKill(dir.path(), {"run", file, "--out", "res", "-q"}, delay);
    }
    const CliResult done = RunCli(dir.path(), "run " + file + " --out res -q");
    ASSERT_EQ(done.exit_code, 0) << done.err;
    EXPECT_EQ(Companions(dir.path()), std::set<std::string>{"res"});
    if (name == "sweep") {
      EXPECT_EQ(Numbers(dir / "res"), Numbers(dir / ("fresh_" + name)));
      ExpectEachPointOnce(dir / "res/points.jsonl", 9);
    } else {
      // A fit or design is one computation: same job, same numbers.
      EXPECT_EQ(ReadJson(dir / "res/result.json")["ok"], true);
      const Json a = ReadJson(dir / "res/result.json");
      const Json b = ReadJson(dir / ("fresh_" + name + "/result.json"));
      const char* key = name == "identify" ? "parameters" : "best_parameters";
      EXPECT_EQ(a[key].dump(), b[key].dump());
    }
    fs::remove_all(dir / "res");
  }
}

TEST(JobLimits, StepBudgetStopsASweepThatThenResumes) {
  ScratchDir dir("limits_sweep");
  WriteFile(dir / "job.json", kSweepJob);
  ASSERT_EQ(RunCli(dir.path(), "run job.json --out fresh -q").exit_code, 0);
  // A 2 s point takes about 10^4 steps: a budget of 2 x 10^4 steps ends the
  // run after a few of the nine points.
  std::string limited = kSweepJob;
  limited.insert(limited.rfind('}'), R"(, "limits": {"max_steps": 20000})");
  WriteFile(dir / "limited.json", limited);
  const CliResult stopped = RunCli(dir.path(), "run limited.json --out res -q");
  EXPECT_EQ(stopped.exit_code, 1);
  EXPECT_NE(stopped.err.find("stopped: limits.max_steps = 20000 reached"), std::string::npos)
      << stopped.err;
  EXPECT_NE(stopped.err.find("run the same command again to resume"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "res"));
  ASSERT_TRUE(fs::exists(dir / "res.partial/points.jsonl"));
  const size_t kept = Lines(ReadFile(dir / "res.partial/points.jsonl")).size() - 1;
  EXPECT_LT(kept, 9u);
  // The limits are not part of the points' identity: the unlimited job
  // resumes from them.
  const CliResult resumed = RunCli(dir.path(), "run job.json --out res");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  if (kept > 0) {
    EXPECT_NE(resumed.err.find("resuming: " + std::to_string(kept) + " of 9"), std::string::npos)
        << resumed.err;
  }
  EXPECT_EQ(Numbers(dir / "res"), Numbers(dir / "fresh"));
}

TEST(JobLimits, WallClockBudgetStopsASimulationAndWritesNothing) {
  ScratchDir dir("limits_wall");
  // 10^4 s of the paper's set-up take minutes; the budget is 0.2 s.
  WriteFile(dir / "job.json", R"({"job": "simulate", "t_a": 10000, "limits": {"wall_seconds": 0.2},
      "output": {"sample_interval": 1, "plot": false}})");
  const auto start = std::chrono::steady_clock::now();
  const CliResult r = RunCli(dir.path(), "run job.json --out res");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("stopped: limits.wall_seconds = 0.2 s reached"), std::string::npos) << r.err;
  EXPECT_LT(seconds, 5.0);  // 0.2 s plus start-up, with room for a loaded machine
  EXPECT_TRUE(Companions(dir.path()).empty());
}

TEST(EnergyLedger, AMeaninglessResultIsAWarning) {
  ScratchDir dir("energy");
  // The ledger (input = dissipated + stored) is a conservation law of the
  // model: at rtol = atol = 1e-2 the integration error breaks it by several
  // times the input energy, at the default tolerances by ~1e-10 of it.
  WriteFile(dir / "loose.json", R"({"job": "simulate", "t_a": 2, "output": {"plot": false},
      "solver": {"rtol": 0.01, "atol": 0.01}})");
  WriteFile(dir / "tight.json", R"({"job": "simulate", "t_a": 2, "output": {"plot": false}})");
  const CliResult loose = RunCli(dir.path(), "run loose.json --out loose -q");
  EXPECT_EQ(loose.exit_code, 0);
  EXPECT_NE(loose.err.find("warning: loose.json: the energy ledger misses"), std::string::npos)
      << loose.err;
  EXPECT_EQ(ReadJson(dir / "loose/result.json")["warnings"].size(), 1u);
  const CliResult tight = RunCli(dir.path(), "run tight.json --out tight -q");
  EXPECT_EQ(tight.exit_code, 0);
  EXPECT_EQ(tight.err, "");
  EXPECT_FALSE(ReadJson(dir / "tight/result.json").contains("warnings"));
}

}  // namespace
}  // namespace stickslip::cli::testing

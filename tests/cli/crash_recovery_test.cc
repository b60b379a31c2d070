// kill -9 at any moment, then the same command again: nothing lost, nothing
// duplicated, no stray directory. Deterministic kills use the crash points
// of cli/output_dir.h (STICKSLIP_CRASH_AT) at each rename of a commit and after
// journal records; timed kills (SIGKILL after a random delay) cover the
// moments in between. The reference for "nothing lost" is an uninterrupted
// run of the same job: a sweep's points are bit-identical for any split
// into runs (each point is an independent simulation of its own values).
// Also: the job budget ("limits") stops a run with exit code 1 and keeps a
// sweep's journal; a write beyond the file-size limit; the energy-ledger
// warning.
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

// Twelve 1 s samples, mu uniform across the onset of stick, on two threads.
const char* const kEnsembleJob = R"({
  "job": "ensemble", "t_a": 1,
  "ensemble": {"samples": 12, "seed": 7, "threads": 2,
               "parameters": {"mu": {"distribution": "uniform", "lower": 0.4, "upper": 1.2}}},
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

// What a run computed, without wall times (an ensemble: its statistics and
// every sample's row).
std::string Numbers(const fs::path& result_dir) {
  Json j = ReadJson(result_dir / "result.json");
  if (j["job"] == "ensemble") {
    return j["statistics"].dump() + ReadFile(result_dir / "samples.csv");
  }
  if (j.contains("points")) {
    for (Json& p : j["points"]) p.erase("wall_seconds");
    return j["points"].dump();
  }
  j.erase("wall_seconds");
  j.erase("scenario");
  return j.dump();
}

// Each index of a finished points.jsonl (samples.jsonl) appears exactly once.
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
  // First stamp of a fresh res.partial written but not renamed into place:
  // res.partial holds only ".stickslip-dir.tmp", still known for ours.
  for (const Point& point : {Point{"stamp-written", {"res", "res.partial"}},
                             Point{"commit-marked", {"res", "res.partial"}},
                             Point{"commit-moved-old", {"res.old", "res.partial"}},
                             Point{"commit-moved-new", {"res", "res.old"}},
                             // Removing res.old: one file gone, its stamp kept
                             // (removed last), so the rerun knows it for ours.
                             Point{"remove-entry", {"res", "res.old"}}}) {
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

// Kills `job` at each of `crashes` (STICKSLIP_CRASH_AT), then once more
// during the resumed run, then runs it to the end: the numbers of an
// uninterrupted run, each of its `items` once in res/`journal`, no stray
// directory.
void ExpectKilledRunsResume(const std::string& tag, const std::string& job,
                            const std::vector<std::string>& crashes,
                            const std::string& journal, size_t items) {
  ScratchDir dir(tag);
  WriteFile(dir / "job.json", job);
  ASSERT_EQ(RunCli(dir.path(), "run job.json --out fresh -q").exit_code, 0);
  for (const std::string& crash : crashes) {
    SCOPED_TRACE(crash);
    ASSERT_EQ(RunCli(dir.path(), "run job.json --out res -q", "STICKSLIP_CRASH_AT=" + crash)
                  .exit_code,
              kKilled);
    RunCli(dir.path(), "run job.json --out res -q", "STICKSLIP_CRASH_AT=journal-record:2");
    const CliResult done = RunCli(dir.path(), "run job.json --out res -q");
    ASSERT_EQ(done.exit_code, 0) << done.err;
    EXPECT_EQ(Companions(dir.path()), std::set<std::string>{"res"});
    EXPECT_EQ(Numbers(dir / "res"), Numbers(dir / "fresh"));
    ExpectEachPointOnce(dir / "res" / journal, items);
  }
}

TEST(CrashRecovery, SweepKilledAfterAnyPointResumesToTheSameNumbers) {
  ExpectKilledRunsResume("crash_sweep", kSweepJob,
                         {"journal-record:1", "journal-record:5", "journal-record:9",
                          "commit-marked", "commit-moved-old", "commit-moved-new"},
                         "points.jsonl", 9);
}

TEST(CrashRecovery, EnsembleKilledAfterAnySampleResumesToTheSameNumbers) {
  // Each sample is a pure function of (job, index): the same numbers for
  // any split into runs.
  ExpectKilledRunsResume("crash_ensemble", kEnsembleJob,
                         {"journal-record:1", "journal-record:6", "journal-record:12",
                          "commit-marked", "commit-moved-old", "commit-moved-new"},
                         "samples.jsonl", 12);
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

TEST(CrashRecovery, TimedKillsOfSweepEnsembleIdentifyAndDesign) {
  ScratchDir dir("crash_timed");
  // A small trace to fit, made by the synthesize job.
  WriteFile(dir / "synth.json", R"({"job": "synthesize", "mu": 1.0, "t_a": 0.3,
      "synthesize": {"sample_rate": 200, "sigma_current": 0.01}})");
  ASSERT_EQ(RunCli(dir.path(), "run synth.json --out trace -q").exit_code, 0);
  const std::map<std::string, std::string> jobs = {
      {"sweep", kSweepJob},
      {"ensemble", kEnsembleJob},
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
    } else if (name == "ensemble") {
      EXPECT_EQ(Numbers(dir / "res"), Numbers(dir / ("fresh_" + name)));
      ExpectEachPointOnce(dir / "res/samples.jsonl", 12);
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

// Runs `job` with a steps budget of `max_steps`, which must stop it after
// fewer than all of its `items` (sweep points or ensemble samples) with exit
// code 1, keeping them in res.partial/`journal`; then the job without limits
// (which are not part of the journal's identity) resumes from them to the
// numbers and journal of an uninterrupted run.
void ExpectStepBudgetStopsAndResumes(const std::string& tag, const std::string& job,
                                     long max_steps, const std::string& journal, size_t items) {
  ScratchDir dir(tag);
  WriteFile(dir / "job.json", job);
  ASSERT_EQ(RunCli(dir.path(), "run job.json --out fresh -q").exit_code, 0);
  std::string limited = job;
  limited.insert(limited.rfind('}'),
                 R"(, "limits": {"max_steps": )" + std::to_string(max_steps) + "}");
  WriteFile(dir / "limited.json", limited);
  const CliResult stopped = RunCli(dir.path(), "run limited.json --out res -q");
  EXPECT_EQ(stopped.exit_code, 1);
  EXPECT_NE(stopped.err.find("stopped: limits.max_steps = " + std::to_string(max_steps) +
                             " reached"),
            std::string::npos)
      << stopped.err;
  EXPECT_NE(stopped.err.find("run the same command again to resume"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "res"));
  ASSERT_TRUE(fs::exists(dir / "res.partial" / journal));
  const size_t kept = Lines(ReadFile(dir / "res.partial" / journal)).size() - 1;
  EXPECT_LT(kept, items);
  const CliResult resumed = RunCli(dir.path(), "run job.json --out res");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  if (kept > 0) {
    EXPECT_NE(resumed.err.find("resuming: " + std::to_string(kept) + " of " +
                               std::to_string(items)),
              std::string::npos)
        << resumed.err;
  }
  EXPECT_EQ(Numbers(dir / "res"), Numbers(dir / "fresh"));
  ExpectEachPointOnce(dir / "res" / journal, items);
}

TEST(JobLimits, StepBudgetStopsASweepThatThenResumes) {
  // A 2 s point takes about 10^3 steps of the default (Taylor) method, 10^4
  // of dop853: a budget of 3 x 10^3 steps ends the run after a few of the
  // nine points (the run passing the limit stops within 1024 steps, and no
  // point starts after it).
  ExpectStepBudgetStopsAndResumes("limits_sweep", kSweepJob, 3000, "points.jsonl", 9);
}

TEST(JobLimits, StepBudgetStopsAnEnsembleThatThenResumes) {
  // A 1 s sample takes about 500 steps (Taylor; several thousand with
  // dop853): 1500 steps end the run after a few of the twelve.
  ExpectStepBudgetStopsAndResumes("limits_ensemble", kEnsembleJob, 1500, "samples.jsonl", 12);
}

// RunCli, and the wall time it took [s] in *seconds.
CliResult TimedRun(const fs::path& dir, const std::string& args, double* seconds) {
  const auto start = std::chrono::steady_clock::now();
  CliResult r = RunCli(dir, args);
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

TEST(JobLimits, WallClockBudgetStopsASimulationAndWritesNothing) {
  ScratchDir dir("limits_wall");
  // 10^4 s of the paper's set-up take minutes; the budget is 0.2 s.
  WriteFile(dir / "job.json", R"({"job": "simulate", "t_a": 10000, "limits": {"wall_seconds": 0.2},
      "output": {"sample_interval": 1, "plot": false}})");
  double seconds = 0.0;
  const CliResult r = TimedRun(dir.path(), "run job.json --out res", &seconds);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("stopped: limits.wall_seconds = 0.2 s reached"), std::string::npos) << r.err;
  EXPECT_LT(seconds, 5.0);  // 0.2 s plus start-up, with room for a loaded machine
  EXPECT_TRUE(Companions(dir.path()).empty());
}

TEST(JobLimits, WallClockBudgetStopsADesignWhoseProfilesCostMoreThanItsRuns) {
  ScratchDir dir("limits_design");
  // A 200-knot table of period 0.1 ms over 1 s: each candidate's budget
  // projection measures 2 x 10^6 segments, the whole search minutes; the
  // budget is 1 s, and once it is reached no candidate is measured.
  WriteFile(dir / "job.json", R"({"job": "optimize", "t_a": 1, "budget": {"v_peak": 8},
      "family": {"type": "piecewise_linear", "knots": 200, "bounds": {"period": [1e-4, 1e-4]}},
      "limits": {"wall_seconds": 1}, "output": {"plot": false}})");
  double seconds = 0.0;
  const CliResult r = TimedRun(dir.path(), "run job.json --out res -q", &seconds);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("stopped: limits.wall_seconds = 1 s reached"), std::string::npos) << r.err;
  // 1 s, plus the candidates under way then (about 0.3 s each in a Release
  // build, several times that under a sanitizer), with room for a loaded
  // machine; without the stop the run takes minutes.
  EXPECT_LT(seconds, 20.0);
  EXPECT_TRUE(Companions(dir.path()).empty());
}

TEST(WriteFailures, AFileBeyondTheFileSizeLimitIsAFailedWriteThatLeavesNothing) {
  // Under `ulimit -f` a write past the limit fails as on a full disk: exit
  // code 1, one line naming the file and the reason, no res.partial left
  // (the kernel's SIGXFSZ would end the process silently, exit 153).
  ScratchDir dir("fsize");
  // 30001 trajectory rows: about 2.5 MB, beyond 1024 blocks of either size.
  WriteFile(dir / "x.json", R"({"job": "simulate", "t_a": 3,
      "output": {"plot": false, "sample_interval": 0.0001}})");
  const CliResult r = RunCli(dir.path(), "run x.json --out res", "ulimit -f 1024 &&");
  EXPECT_EQ(r.exit_code, 1);
  const std::vector<std::string> lines = Lines(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0], "error: x.json: cannot write \"res.partial/trajectory.csv\": File too large");
  EXPECT_TRUE(Companions(dir.path()).empty());
  EXPECT_EQ(r.out, "");
}

TEST(EnergyLedger, AMeaninglessResultIsAWarning) {
  ScratchDir dir("energy");
  // The ledger (input = dissipated + stored) is a conservation law of the
  // model: at rtol = atol = 1e-2 DOP853's integration error breaks it by
  // several times the input energy (the default Taylor method's by 4e-4 of
  // it, below the warning), at the default tolerances by ~1e-10 of it.
  WriteFile(dir / "loose.json", R"({"job": "simulate", "t_a": 2, "output": {"plot": false},
      "solver": {"method": "dop853", "rtol": 0.01, "atol": 0.01}})");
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

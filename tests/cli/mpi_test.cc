// Distributed runs under mpirun (registered only when CMake found MPI):
// every job kind that distributes its work gives, on 2 and 3 processes
// (oversubscribed on a 2-core machine), the numbers of the threaded run on
// one process; ranks that read different job files are refused; a
// distributed run resumes from a journal and a killed rank loses no
// finished work.
//
// The reference of each comparison is the threaded run of the same job on
// one process: the same per-item functions and coordinator (executor.h),
// but none of the messages (batches to other ranks, payloads through MPI,
// gathering on rank 0). Results must be identical, not close: each item is
// a pure function of its index, and doubles travel as shortest round-trip
// decimal strings.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <algorithm>
#include <cstdlib>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "json_reader.h"
#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

// result.json without what legitimately differs between two runs of the
// same job: wall-clock times, the thread count in the resolved job and the
// number of resumed items (asserted separately where it matters).
Json Numbers(const fs::path& result) {
  Json j = Json::parse(ReadFile(result));
  std::function<void(Json&)> strip = [&](Json& x) {
    if (x.is_object()) {
      x.erase("wall_seconds");
      for (auto& [key, value] : x.items()) strip(value);
    } else if (x.is_array()) {
      for (Json& v : x) strip(v);
    }
  };
  strip(j);
  for (const char* kind : {"sweep", "ensemble", "fit", "search"}) {
    if (j["scenario"].contains(kind)) j["scenario"][kind].erase("threads");
  }
  j.erase("points_resumed");
  j.erase("samples_resumed");
  return j;
}

// Runs `mpirun --oversubscribe -np <np> stickslip <args>` in `cwd`. Open MPI
// refuses to start as root (CI runs as root) unless both variables are set;
// --oversubscribe lets 3 processes share 2 cores.
CliResult RunMpi(const fs::path& cwd, int np, const std::string& args) {
  return RunCli(cwd, args,
                "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                    std::string(STICKSLIP_MPIEXEC) + " --oversubscribe -np " + std::to_string(np));
}

// Journal lines: the indices of its records (header excluded).
std::multiset<long> JournalIndices(const fs::path& journal) {
  std::multiset<long> indices;
  const std::vector<std::string> lines = Lines(ReadFile(journal));
  for (size_t i = 1; i < lines.size(); ++i) indices.insert(Json::parse(lines[i]).at("index").get<long>());
  return indices;
}

// The paper's Fig. 3 sweep over mu, shortened to t_a = 3 s (351 points).
const char* const kFig3Short = R"({"job": "sweep", "t_a": 3,
  "sweep": {"parameter": "mu", "start": 0, "stop": 3.5, "step": 0.01}})";

TEST(Mpi, Fig3SweepOnTwoAndThreeProcessesEqualsTheThreadedRun) {
  ScratchDir dir("mpi_fig3");
  WriteFile(dir / "job.json", kFig3Short);
  const CliResult threaded = RunCli(dir.path(), "run job.json --out threaded --threads 2");
  ASSERT_EQ(threaded.exit_code, 0) << threaded.err;
  const Json reference = Numbers(dir / "threaded/result.json");
  for (int np : {2, 3}) {
    const std::string out = "np" + std::to_string(np);
    const CliResult r = RunMpi(dir.path(), np, "run job.json --out " + out + " --threads 1");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(Numbers(dir / (out + "/result.json")), reference) << np << " processes";
    EXPECT_EQ(ReadFile(dir / (out + "/sweep.csv")), ReadFile(dir / "threaded/sweep.csv"));
    // One summary line, from rank 0 only.
    EXPECT_EQ(Lines(r.out).size(), 1u) << r.out;
    // Every point journaled exactly once.
    const std::multiset<long> idx = JournalIndices(dir / (out + "/points.jsonl"));
    EXPECT_EQ(idx.size(), 351u);
    EXPECT_EQ(std::set<long>(idx.begin(), idx.end()).size(), 351u);
  }
}

TEST(Mpi, TwoDimensionalGridEqualsTheThreadedRun) {
  ScratchDir dir("mpi_grid");
  WriteFile(dir / "job.json", R"({"job": "sweep", "t_a": 2,
    "sweep": {"grid": [{"parameter": "mu", "start": 0.5, "stop": 2.5, "step": 0.25},
                       {"parameter": "omega_v", "values": [10, 20, 30, 45, 60]}],
              "check_convergence": true}})");
  const CliResult threaded = RunCli(dir.path(), "run job.json --out threaded --threads 2");
  ASSERT_EQ(threaded.exit_code, 0) << threaded.err;
  const CliResult r = RunMpi(dir.path(), 3, "run job.json --out np3 --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Numbers(dir / "np3/result.json"), Numbers(dir / "threaded/result.json"));
}

TEST(Mpi, EnsembleOnTwoAndThreeProcessesEqualsTheThreadedRun) {
  ScratchDir dir("mpi_ensemble");
  // Monte Carlo over two inputs and randomised QMC: both are pure functions
  // of the sample index, so every output file must match.
  WriteFile(dir / "mc.json", R"({"job": "ensemble", "t_a": 2, "output": {"plot": false},
    "ensemble": {"samples": 120, "seed": 7,
                 "parameters": {"mu": {"distribution": "uniform", "lower": 0.5, "upper": 2.5},
                                "omega_v": {"distribution": "normal", "mean": 30, "sd": 3}}}})");
  WriteFile(dir / "qmc.json", R"({"job": "ensemble", "t_a": 2, "output": {"plot": false},
    "ensemble": {"samples": 64, "seed": 3, "method": "qmc", "replicates": 4,
                 "parameters": {"mu": {"distribution": "lognormal", "median": 1.2,
                                       "sigma_log": 0.2}}}})");
  for (const std::string job : {"mc", "qmc"}) {
    const CliResult threaded =
        RunCli(dir.path(), "run " + job + ".json --out " + job + "_threaded --threads 2");
    ASSERT_EQ(threaded.exit_code, 0) << threaded.err;
    for (int np : {2, 3}) {
      const std::string out = job + "_np" + std::to_string(np);
      const CliResult r = RunMpi(dir.path(), np, "run " + job + ".json --out " + out + " --threads 1");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      EXPECT_EQ(Numbers(dir / (out + "/result.json")), Numbers(dir / (job + "_threaded/result.json")))
          << job << " on " << np << " processes";
      for (const char* file : {"samples.csv", "episodes.csv", "convergence.csv"}) {
        EXPECT_EQ(ReadFile(dir / out / file), ReadFile(dir / (job + "_threaded") / file)) << file;
      }
    }
  }
}

// A configs/ job with `changes` merged in (objects key by key) and no plot, in dir/job.json.
void WriteConfig(const ScratchDir& dir, const std::string& config, const Json& changes) {
  Json job = Json::parse(ReadFile(fs::path(STICKSLIP_SOURCE_DIR) / "configs" / config));
  job.update(changes, /*merge_objects=*/true);
  job["output"] = Json{{"plot", false}};
  WriteFile(dir / "job.json", job.dump());
}

// dir/job.json on 2 and 3 processes with `threads` each against one
// process on 2 threads: rank 0's statistics line names `items` spread over
// the processes (not run by rank 0 alone), result.json and `files` equal.
void ExpectProcessesGiveTheThreadedRun(const ScratchDir& dir, int threads, const std::string& items,
                                      const std::vector<std::string>& files) {
  const CliResult threaded = RunCli(dir.path(), "run job.json --out threaded --threads 2");
  ASSERT_EQ(threaded.exit_code, 0) << threaded.err;
  for (int np : {2, 3}) {
    const std::string out = "np" + std::to_string(np);
    const CliResult r = RunMpi(dir.path(), np,
                               "run job.json --out " + out + " --threads " + std::to_string(threads));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("distributed: " + items + " on " + std::to_string(np) + " processes"),
              std::string::npos) << r.err;
    EXPECT_EQ(Numbers(dir / (out + "/result.json")), Numbers(dir / "threaded/result.json"))
        << np << " processes";
    for (const std::string& file : files) {
      EXPECT_EQ(ReadFile(dir / out / file), ReadFile(dir / "threaded" / file)) << file;
    }
  }
}

// The example fit (configs/identify_example.json: 7 parameters from
// guesses a factor 2 off) with 4 starts: one start per work item, so up to
// 4 processes share it. One thread per process: a fit's numbers do not
// depend on its thread count.
TEST(Mpi, MultiStartFitOnTwoAndThreeProcessesEqualsTheThreadedRun) {
  ScratchDir dir("mpi_fit");
  WriteConfig(dir, "identify_example.json",
              Json{{"trace", (fs::path(STICKSLIP_SOURCE_DIR) / "data/trace_mu10_noisy.csv").string()},
                   {"fit", Json{{"starts", 4}}}});
  ExpectProcessesGiveTheThreadedRun(dir, 1, "4 starts", {"fit.csv"});
}

// The same fit by multiple shooting (0.5 s windows) with 2 starts: rank 0
// continues from the best start's windows, fitting that start once more
// if another process fitted it.
TEST(Mpi, MultipleShootingStartsOnTwoAndThreeProcessesEqualTheThreadedRun) {
  ScratchDir dir("mpi_shooting");
  WriteConfig(dir, "identify_example.json",
              Json{{"trace", (fs::path(STICKSLIP_SOURCE_DIR) / "data/trace_mu10_noisy.csv").string()},
                   {"fit", Json{{"starts", 2}, {"method", "multiple_shooting"}, {"window", 0.5}}}});
  ExpectProcessesGiveTheThreadedRun(dir, 1, "2 starts", {"fit.csv"});
}

// configs/design_paper_mu2.json shortened to t_a = 3 s and 24 global
// points, one point per work item. Two threads per process, as the threaded
// run: the robustness stage (rank 0 alone) re-simulates its candidates a
// block of `threads` at a time, which its simulation count shows.
TEST(Mpi, DesignGlobalStageOnTwoAndThreeProcessesEqualsTheThreadedRun) {
  ScratchDir dir("mpi_design");
  WriteConfig(dir, "design_paper_mu2.json",
              Json{{"t_a", 3.0},
                   {"search", Json{{"seed", 1}, {"global_samples", 24}, {"local_starts", 1},
                                   {"max_iterations", 2}, {"max_evaluations", 60}}}});
  ExpectProcessesGiveTheThreadedRun(dir, 2, "24 global points",
                                    {"history.csv", "best_trajectory.csv"});
}

TEST(Mpi, RanksThatReadDifferentJobFilesAreRefused) {
  ScratchDir dir("mpi_mismatch");
  WriteFile(dir / "a.json", R"({"job": "sweep", "t_a": 1, "sweep": {"parameter": "mu", "values": [1, 2]}})");
  WriteFile(dir / "b.json", R"({"job": "sweep", "t_a": 2, "sweep": {"parameter": "mu", "values": [1, 2]}})");
  // MPMD: rank 0 runs a.json, rank 1 b.json, into the same directory.
  const std::string stickslip = std::string("'") + STICKSLIP_CLI_PATH + "'";
  const CliResult r = RunMpi(dir.path(), 1, "run a.json --out res : -np 1 " + stickslip +
                                                " run b.json --out res");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: a.json: the ranks read different job files (rank 1 has job "
                       "file fingerprint"),
            std::string::npos)
      << r.err;
  size_t lines = 0;
  for (const std::string& line : Lines(r.err)) lines += line.rfind("error: ", 0) == 0 ? 1 : 0;
  EXPECT_EQ(lines, 1u) << r.err;
  EXPECT_FALSE(fs::exists(dir / "res"));
  EXPECT_FALSE(fs::exists(dir / "res.partial"));
}

TEST(Mpi, BadJobIsOneLineAndExitTwoOnEveryRank) {
  ScratchDir dir("mpi_bad");
  WriteFile(dir / "job.json", R"({"job": "sweep", "t_a": -1, "sweep": {"parameter": "mu", "values": [1]}})");
  const CliResult r = RunMpi(dir.path(), 3, "run job.json --out res");
  EXPECT_EQ(r.exit_code, 2);
  size_t lines = 0;
  for (const std::string& line : Lines(r.err)) lines += line.rfind("error: ", 0) == 0 ? 1 : 0;
  EXPECT_EQ(lines, 1u) << r.err;
  EXPECT_NE(r.err.find("error: job.json: t_a = -1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "res"));
}

TEST(Mpi, DistributedSweepResumesFromAThreadedRunsJournal) {
  ScratchDir dir("mpi_resume");
  WriteFile(dir / "job.json", R"({"job": "sweep", "t_a": 2,
    "sweep": {"parameter": "mu", "start": 0.5, "stop": 2.5, "step": 0.1}})");
  const CliResult full = RunCli(dir.path(), "run job.json --out full --threads 1");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  // The journal of a run killed after 7 points: its header and 7 records.
  const std::vector<std::string> lines = Lines(ReadFile(dir / "full/points.jsonl"));
  ASSERT_EQ(lines.size(), 22u);  // header + 21 points
  std::string kept;
  for (size_t i = 0; i < 8; ++i) kept += lines[i] + "\n";
  WriteFile(dir / "res.partial/points.jsonl", kept);
  // The stamp a killed run leaves in its staging directory (a directory
  // without one is not stickslip's and is never resumed or removed).
  WriteFile(dir / "res.partial/.stickslip-dir", ReadFile(dir / "full/.stickslip-dir"));
  const CliResult r = RunMpi(dir.path(), 2, "run job.json --out res --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming: 7 of 21 points"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("(7 resumed)"), std::string::npos) << r.out;
  EXPECT_EQ(Numbers(dir / "res/result.json"), Numbers(dir / "full/result.json"));
  const std::multiset<long> idx = JournalIndices(dir / "res/points.jsonl");
  EXPECT_EQ(idx.size(), 21u);  // the 7 kept records were not computed again
  EXPECT_EQ(std::set<long>(idx.begin(), idx.end()).size(), 21u);
}

// A job's budget (limits) under mpirun: `job`, a sweep or an ensemble of 160
// items, with `limits` (a JSON object) stops as on one process: exit 1, the
// one-line "stopped: <reason> after K of 160 <noun>" message, its finished
// items kept in res.partial, at most `most_kept` of them. The same job
// without the limit then resumes from them, here under mpirun again, and
// gives the numbers of the uninterrupted threaded run.
void ExpectLimitStopsAndARerunResumes(const std::string& job, const std::string& limits,
                                      const std::string& reason, const std::string& noun,
                                      size_t most_kept) {
  ScratchDir dir("mpi_limits_" + noun);
  const std::string limited = job.substr(0, job.size() - 1) + R"(, "limits": )" + limits + "}";
  WriteFile(dir / "job.json", job);
  const CliResult threaded = RunCli(dir.path(), "run job.json --out threaded --threads 2");
  ASSERT_EQ(threaded.exit_code, 0) << threaded.err;

  WriteFile(dir / "job.json", limited);
  const CliResult r = RunMpi(dir.path(), 2, "run job.json --out res --threads 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("error: job.json: stopped: " + reason + " after "), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(" of 160 " + noun + " (finished work kept in \"res.partial\"; run the "
                       "same command again to resume)"),
            std::string::npos)
      << r.err;
  ASSERT_FALSE(fs::exists(dir / "res")) << "a stopped job must not commit its results";
  const fs::path journal = dir / ("res.partial/" + noun + ".jsonl");
  const std::multiset<long> kept = JournalIndices(journal);
  ASSERT_LE(kept.size(), most_kept) << "the job ran on past its limit";
  EXPECT_EQ(std::set<long>(kept.begin(), kept.end()).size(), kept.size());

  WriteFile(dir / "job.json", job);
  const CliResult rerun = RunMpi(dir.path(), 2, "run job.json --out res --threads 1");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  if (!kept.empty()) {
    EXPECT_NE(rerun.err.find("resuming: " + std::to_string(kept.size()) + " of 160 " + noun),
              std::string::npos)
        << rerun.err;
  }
  EXPECT_EQ(Numbers(dir / "res/result.json"), Numbers(dir / "threaded/result.json"));
  const std::multiset<long> all = JournalIndices(dir / ("res/" + noun + ".jsonl"));
  EXPECT_EQ(all.size(), 160u) << "an item was computed twice or lost";
  EXPECT_EQ(std::set<long>(all.begin(), all.end()).size(), 160u);
}

TEST(Mpi, SweepWallClockLimitStopsTheJobAndARerunResumes) {
  // 160 points of 200 s runs take about 1.8 s on 2 idle cores (a threaded
  // run), so these 40 s runs about a fifth of that, 0.36 s, and a busy
  // machine only takes longer: a 0.05 s limit (checked every 20 ms) falls
  // well inside the work, so fewer than 160 points are kept.
  ExpectLimitStopsAndARerunResumes(R"({"job": "sweep", "t_a": 40, "output": {"plot": false},
    "sweep": {"parameter": "mu", "start": 0.4, "stop": 2.79, "step": 0.015}})",
                                   R"({"wall_seconds": 0.05})",
                                   "limits.wall_seconds = 0.05 s reached", "points", 159);
}

TEST(Mpi, EnsembleStepLimitStopsTheJobAndARerunResumes) {
  // On one thread this ensemble reaches 200 000 steps after 31 of its 160
  // samples (about 6 500 steps each, `stickslip run` with --threads 1).
  // Under mpirun the workers' steps count as they report each finished
  // sample, and once the total passes the limit rank 0 hands out nothing
  // more: at most the items out then also finish, a batch of at most 4 per
  // worker slot and the one running on rank 0's slot, so at most 31 + 5
  // samples plus a few of the ones finishing while the stop is on its way;
  // 45 leaves that margin and is far below the 60-odd kept when only rank
  // 0's steps count.
  ExpectLimitStopsAndARerunResumes(R"({"job": "ensemble", "t_a": 20, "output": {"plot": false},
    "ensemble": {"samples": 160, "seed": 5,
                 "parameters": {"mu": {"distribution": "uniform", "lower": 0.4, "upper": 2.8}}}})",
                                   R"({"max_steps": 200000})",
                                   "limits.max_steps = 200000 reached", "samples", 45);
}

// The pid of the process whose environment holds both `marker` and
// OMPI_COMM_WORLD_RANK=<rank>, or -1.
pid_t FindRank(const std::string& marker, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string env = ReadFile(e.path() / "environ");
    std::replace(env.begin(), env.end(), '\0', '\n');
    const std::vector<std::string> vars = Lines(env);
    const bool marked = std::find(vars.begin(), vars.end(), marker) != vars.end();
    if (marked && std::find(vars.begin(), vars.end(), want) != vars.end()) return std::stoi(name);
  }
  return -1;
}

long RecordCount(const fs::path& journal) {
  const long lines = static_cast<long>(Lines(ReadFile(journal)).size());
  return lines > 0 ? lines - 1 : 0;
}

// A distributed sweep of 160 points of 100 s runs (about 0.9 s of work on 2
// cores) on 3 processes, and `sig` sent to `rank` once rank 0 has journaled
// 10 points: what the killed job left. Its threaded run is in threaded/.
struct KilledRun {
  int status{0};              // mpirun's wait status
  std::string err;            // mpirun's stderr (every rank's)
  std::multiset<long> kept;   // the indices in res.partial/points.jsonl
};

void KillRankMidSweep(const ScratchDir& dir, int rank, int sig, KilledRun* run) {
  WriteFile(dir / "job.json", R"({"job": "sweep", "t_a": 100, "output": {"plot": false},
    "sweep": {"parameter": "mu", "start": 0.4, "stop": 2.79, "step": 0.015}})");
  const CliResult threaded = RunCli(dir.path(), "run job.json --out threaded --threads 2");
  ASSERT_EQ(threaded.exit_code, 0) << threaded.err;
  ASSERT_EQ(Json::parse(ReadFile(dir / "threaded/result.json")).at("points_total").get<long>(),
            160);

  const std::string marker = "STICKSLIP_KILL_TEST=" + std::to_string(getpid());
  const std::string command =
      "cd '" + dir.path().string() + "' && " + marker +
      " OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 exec " + STICKSLIP_MPIEXEC +
      " --oversubscribe -np 3 '" + STICKSLIP_CLI_PATH +
      "' run job.json --out res --threads 1 > run.out 2> run.err";
  const pid_t mpirun = fork();
  ASSERT_GE(mpirun, 0);
  if (mpirun == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path journal = dir / "res.partial/points.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  pid_t victim = -1;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(journal) && RecordCount(journal) >= 10) {
      victim = FindRank(marker, rank);
      if (victim > 0) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(victim, 0) << "rank " << rank << " not found while the job ran";
  ASSERT_EQ(kill(victim, sig), 0);
  ASSERT_EQ(waitpid(mpirun, &run->status, 0), mpirun);
  run->err = ReadFile(dir / "run.err");
  EXPECT_FALSE(WIFEXITED(run->status) && WEXITSTATUS(run->status) == 0) << run->err;
  ASSERT_FALSE(fs::exists(dir / "res")) << "a killed job must not commit its results";
  run->kept = JournalIndices(journal);
  ASSERT_GE(run->kept.size(), 10u);
  ASSERT_LT(run->kept.size(), 160u) << "the job finished before the kill";
  EXPECT_EQ(std::set<long>(run->kept.begin(), run->kept.end()).size(), run->kept.size());
}

// Rank 0's note after a SIGTERM ("stopped by signal 15; N of 160 points are
// finished and kept in ..."): the N it states, or -1 without the note. N is
// the items rank 0 had received when signalled, each journaled as it is
// received (the signal may fall between the two): within 1 of the journal.
long StatedFinished(const std::string& err) {
  const std::string head = "stopped by signal 15; ";
  const size_t at = err.find(head);
  if (at == std::string::npos) return -1;
  const long stated = std::stol(err.substr(at + head.size()));
  EXPECT_NE(err.find(std::to_string(stated) + " of 160 points are finished and kept in "
                     "res.partial/points.jsonl; run the same command again to resume"),
            std::string::npos)
      << err;
  return stated;
}

// The rerun, here without mpirun, computes exactly the missing points.
void ExpectRerunCompletesTheKilledRun(const ScratchDir& dir, const KilledRun& run) {
  const CliResult rerun = RunCli(dir.path(), "run job.json --out res --threads 2");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  const long resumed = static_cast<long>(run.kept.size());
  EXPECT_NE(rerun.err.find("resuming: " + std::to_string(resumed) + " of 160 points"),
            std::string::npos)
      << rerun.err;
  const std::multiset<long> all = JournalIndices(dir / "res/points.jsonl");
  EXPECT_EQ(all.size(), 160u) << "a point was computed twice or lost";
  EXPECT_EQ(std::set<long>(all.begin(), all.end()).size(), 160u);
  EXPECT_EQ(Numbers(dir / "res/result.json"), Numbers(dir / "threaded/result.json"));
  EXPECT_EQ(Json::parse(ReadFile(dir / "res/result.json")).at("points_resumed").get<long>(),
            resumed);
}

TEST(Mpi, KilledWorkerLosesNoFinishedPointsAndARerunRepeatsNone) {
  ScratchDir dir("mpi_kill");
  KilledRun run;
  KillRankMidSweep(dir, 1, SIGKILL, &run);
  if (HasFatalFailure()) return;
  // mpirun names the dead rank.
  EXPECT_NE(run.err.find("process rank 1"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("exited on signal 9"), std::string::npos) << run.err;
  // Rank 0's note, when Open MPI stops it with SIGTERM, states what is kept.
  // Open MPI does not always give rank 0 that chance: in 2-4 of 30 kills on
  // a loaded 2-core machine rank 0 received the SIGCONT of mpirun's kill
  // sequence and then ended without its SIGTERM handler running, so here
  // the note's absence is not a failure (the next test sends the SIGTERM).
  const long stated = StatedFinished(run.err);
  if (stated >= 0) {
    EXPECT_LE(std::labs(stated - static_cast<long>(run.kept.size())), 1L) << run.err;
  }
  ExpectRerunCompletesTheKilledRun(dir, run);
}

TEST(Mpi, TerminatedCoordinatorSaysWhatIsKeptAndARerunRepeatsNone) {
  // SIGTERM to rank 0 itself (a scheduler's time limit, Ctrl-C): its
  // handler runs before anything else can end it, so the note is there.
  ScratchDir dir("mpi_term");
  KilledRun run;
  KillRankMidSweep(dir, 0, SIGTERM, &run);
  if (HasFatalFailure()) return;
  const long stated = StatedFinished(run.err);
  ASSERT_GE(stated, 0) << "no note from rank 0: " << run.err;
  EXPECT_LE(std::labs(stated - static_cast<long>(run.kept.size())), 1L) << run.err;
  ExpectRerunCompletesTheKilledRun(dir, run);
}

}  // namespace
}  // namespace stickslip::cli::testing

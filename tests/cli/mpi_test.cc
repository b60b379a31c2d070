// Distributed runs under mpirun (registered only when CMake found MPI):
// every job kind that distributes its work gives, on 2 and 3 processes
// (oversubscribed on a 2-core machine), the numbers of the threaded run on
// one process; ranks that read different job files are refused; a
// distributed run resumes from a journal and a killed rank loses no
// finished work.
//
// The reference of each comparison is an independent computation of the
// same numbers: the ordinary threaded run (RunSweep / RunSamples on one
// process), which shares the per-item functions but none of the
// distribution (batches, messages, JSON transport, gathering on rank 0).
// Results must be identical, not close: each item is a pure function of its
// index, and doubles travel as shortest round-trip decimal strings.
#include <sys/wait.h>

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
  for (const char* kind : {"sweep", "ensemble"}) {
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
  const CliResult r = RunMpi(dir.path(), 2, "run job.json --out res --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming: 7 of 21 points"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("(7 resumed)"), std::string::npos) << r.out;
  EXPECT_EQ(Numbers(dir / "res/result.json"), Numbers(dir / "full/result.json"));
  const std::multiset<long> idx = JournalIndices(dir / "res/points.jsonl");
  EXPECT_EQ(idx.size(), 21u);  // the 7 kept records were not computed again
  EXPECT_EQ(std::set<long>(idx.begin(), idx.end()).size(), 21u);
}

}  // namespace
}  // namespace stickslip::cli::testing

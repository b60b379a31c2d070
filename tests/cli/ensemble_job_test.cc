// The ensemble job end to end: the result's contract, statistics that agree
// with an independent computation from samples.csv, closed-form ensembles,
// the same files for one and two threads, and a real kill -9 halfway
// through that resumes without losing or repeating a sample.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "job.h"
#include "json_reader.h"
#include "stickslip/uq/ensemble.h"
#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

Json ReadJson(const fs::path& path) { return Json::parse(ReadFile(path)); }

int RunEnsemble(const fs::path& job, const fs::path& out, int threads, RunReport* report = nullptr,
        std::string* err_text = nullptr) {
  RunRequest request;
  request.job_file = job;
  request.out_dir = out;
  request.threads = threads;
  request.quiet = true;
  std::ostringstream o, e;
  const int code = RunCommand(request, o, e, report);
  if (err_text != nullptr) *err_text = e.str();
  return code;
}

// mu uniform over the stick/slip range, a 2 s horizon.
const char* const kMcJob = R"({"job": "ensemble", "t_a": 2,
  "ensemble": {"samples": 60, "seed": 11,
    "parameters": {"mu": {"distribution": "uniform", "lower": 0.6, "upper": 2.2},
                   "v1": {"distribution": "normal", "mean": 4, "sd": 0.2}}},
  "output": {"plot": false}})";

// A column of samples.csv by name, for the ok rows.
std::vector<double> Column(const fs::path& csv, const std::string& name) {
  const std::vector<std::string> lines = Lines(ReadFile(csv));
  std::vector<std::string> header;
  std::stringstream h(lines.at(0));
  for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  const size_t col = static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  const size_t ok = header.size() - 1;
  std::vector<double> out;
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> cells;
    std::stringstream s(lines[i]);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (cells.at(ok) == "1") out.push_back(std::stod(cells.at(col)));
  }
  return out;
}

TEST(EnsembleJob, ResultFollowsTheContract) {
  ScratchDir dir("ens_contract");
  WriteFile(dir / "job.json", kMcJob);
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "res", 2), 0);
  const Json r = ReadJson(dir / "res/result.json");
  EXPECT_EQ(r["job"], "ensemble");
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(r["samples"], 60);
  EXPECT_EQ(r["failed_samples"], 0);
  EXPECT_EQ(r["parameters"], Json::array({"mu", "v1"}));
  for (const char* out : {"stick_time", "episodes", "reversals"}) {
    SCOPED_TRACE(out);
    const Json& s = r["statistics"][out];
    for (const char* key : {"count", "mean", "std", "mean_ci95", "quantiles", "p_zero"}) {
      EXPECT_TRUE(s.contains(key)) << key;
    }
    for (const char* q : {"0.1", "0.5", "0.9"}) EXPECT_TRUE(s["quantiles"].contains(q)) << q;
  }
  EXPECT_EQ(r["scenario"]["ensemble"]["parameters"]["mu"]["distribution"], "uniform");
  const std::vector<std::string> samples = Lines(ReadFile(dir / "res/samples.csv"));
  ASSERT_EQ(samples.size(), 61u);
  EXPECT_EQ(samples[0], "index,mu,v1,stick_time,episodes,reversals,ok");
  EXPECT_EQ(samples[1].rfind("0,", 0), 0u);
  EXPECT_EQ(Lines(ReadFile(dir / "res/episodes.csv"))[0], "sample,start,end,length,position");
  EXPECT_TRUE(fs::exists(dir / "res/convergence.csv"));
  EXPECT_TRUE(fs::exists(dir / "res/samples.jsonl"));
}

// A random friction field: its summary columns in samples.csv, the field
// echoed in the result, and the breakpoint counts those of the fields
// uq::SampleScenario draws for the same seed (the job adds nothing of its own).
TEST(EnsembleJob, RandomFrictionFieldColumnsAndEcho) {
  ScratchDir dir("ens_field");
  WriteFile(dir / "job.json", R"({"job": "ensemble", "t_a": 1,
    "ensemble": {"samples": 20, "seed": 5,
      "friction_field": {"rate": 150, "mu": {"distribution": "uniform", "lower": 0.8, "upper": 1.6},
                         "x_range": [-0.008, 0.008]}},
    "output": {"plot": false}})");
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "res", 2), 0);
  const Json r = ReadJson(dir / "res/result.json");
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(r["parameters"],
            Json::array({"friction_field.breakpoints", "friction_field.mu_mean"}));
  const Json& f = r["scenario"]["ensemble"]["friction_field"];
  EXPECT_EQ(f["rate"], 150);
  EXPECT_EQ(f["x_range"], Json::array({-0.008, 0.008}));
  EXPECT_EQ(f["mu"]["distribution"], "uniform");
  EXPECT_EQ(Lines(ReadFile(dir / "res/samples.csv"))[0],
            "index,friction_field.breakpoints,friction_field.mu_mean,stick_time,episodes,"
            "reversals,ok");
  const std::vector<double> counts = Column(dir / "res/samples.csv", "friction_field.breakpoints");
  const std::vector<double> means = Column(dir / "res/samples.csv", "friction_field.mu_mean");
  ASSERT_EQ(counts.size(), 20u);
  uq::EnsembleProblem p;
  p.design.samples = 20;
  p.design.seed = 5;
  p.friction_field.active = true;
  p.friction_field.rate = 150;
  p.friction_field.from = -0.008;
  p.friction_field.to = 0.008;
  p.friction_field.mu = uq::Distribution::Uniform(0.8, 1.6);
  for (long k = 0; k < 20; ++k) {
    std::vector<double> values;
    uq::SampleScenario(p, k, &values);
    EXPECT_EQ(counts[static_cast<size_t>(k)], values[0]) << k;
    // mu_mean is written with 17 significant digits: it reads back exactly.
    EXPECT_EQ(means[static_cast<size_t>(k)], values[1]) << k;
    EXPECT_GE(values[1], 0.8);
    EXPECT_LE(values[1], 1.6);
  }
}

TEST(EnsembleJob, StatisticsAgreeWithAnIndependentComputationFromTheCsv) {
  ScratchDir dir("ens_stats");
  WriteFile(dir / "job.json", kMcJob);
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "res", 2), 0);
  const Json s = ReadJson(dir / "res/result.json")["statistics"]["stick_time"];
  std::vector<double> x = Column(dir / "res/samples.csv", "stick_time");
  ASSERT_EQ(x.size(), 60u);
  double mean = 0, zeros = 0;
  for (double v : x) {
    mean += v / x.size();
    zeros += v == 0.0;
  }
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean) / (x.size() - 1);
  // Welford's running mean against a plain sum: a few ulp of ~1 s.
  EXPECT_NEAR(s["mean"].get<double>(), mean, 1e-13);
  EXPECT_NEAR(s["std"].get<double>(), std::sqrt(var), 1e-12);
  // mean +- 1.959964 sd / sqrt(n): the normal 97.5% point to 7 digits.
  const double half = 1.959964 * std::sqrt(var / x.size());
  EXPECT_NEAR(s["mean_ci95"][0].get<double>(), mean - half, 1e-6);
  EXPECT_NEAR(s["mean_ci95"][1].get<double>(), mean + half, 1e-6);
  EXPECT_EQ(s["p_zero"].get<double>(), zeros / x.size());
  std::sort(x.begin(), x.end());
  for (const auto& [key, p] : std::vector<std::pair<std::string, double>>{
           {"0.1", 0.1}, {"0.5", 0.5}, {"0.9", 0.9}}) {
    const double h = (x.size() - 1) * p;
    const size_t lo = static_cast<size_t>(std::floor(h));
    const double expected = x[lo] + (h - lo) * (x[std::min(lo + 1, x.size() - 1)] - x[lo]);
    // Exact order statistics; the interpolation may round differently by an ulp.
    EXPECT_NEAR(s["quantiles"][key].get<double>(), expected, 1e-15 * (1 + expected));
  }
}

TEST(EnsembleJob, ClosedFormEnsemblesAboveTheThresholdAndBelowTheOnset) {
  ScratchDir dir("ens_closed");
  // Above mu_upper = 2.8314 the cart never moves: stick time t_a, always.
  WriteFile(dir / "above.json", R"({"job": "ensemble", "t_a": 3,
    "ensemble": {"samples": 32, "method": "qmc", "replicates": 4,
      "parameters": {"mu": {"distribution": "lognormal", "median": 3.2, "sigma_log": 0.01}}},
    "output": {"plot": false}})");
  ASSERT_EQ(RunEnsemble(dir / "above.json", dir / "above", 2), 0);
  const Json a = ReadJson(dir / "above/result.json")["statistics"]["stick_time"];
  EXPECT_EQ(a["mean"], 3.0);
  EXPECT_EQ(a["std"], 0.0);
  EXPECT_EQ(a["p_zero"], 0.0);
  EXPECT_EQ(a["mean_ci95"], Json::array({3.0, 3.0}));
  for (const auto& [p, q] : a["quantiles"].items()) EXPECT_EQ(q, 3.0) << p;
  // Below the onset (mu < 0.5) it never sticks.
  WriteFile(dir / "below.json", R"({"job": "ensemble", "t_a": 30,
    "ensemble": {"samples": 8,
      "parameters": {"mu": {"distribution": "gamma", "mean": 0.25, "cv": 0.2}}},
    "output": {"plot": false}})");
  ASSERT_EQ(RunEnsemble(dir / "below.json", dir / "below", 2), 0);
  const Json b = ReadJson(dir / "below/result.json")["statistics"]["stick_time"];
  EXPECT_EQ(b["mean"], 0.0);
  EXPECT_EQ(b["p_zero"], 1.0);
  EXPECT_EQ(Lines(ReadFile(dir / "below/episodes.csv")).size(), 1u);  // header only
}

TEST(EnsembleJob, OneAndTwoThreadsWriteTheSameFiles) {
  ScratchDir dir("ens_threads");
  WriteFile(dir / "job.json", kMcJob);
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "one", 1), 0);
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "two", 2), 0);
  for (const char* f : {"samples.csv", "episodes.csv", "convergence.csv"}) {
    EXPECT_EQ(ReadFile(dir / "one" / f), ReadFile(dir / "two" / f)) << f;
  }
  EXPECT_EQ(ReadJson(dir / "one/result.json")["statistics"],
            ReadJson(dir / "two/result.json")["statistics"]);
}

// Starts `stickslip run` as a child process and kills it with SIGKILL once
// its journal holds `records` samples.
void KillWhenJournalHas(const fs::path& cwd, const std::string& job, const fs::path& out,
                        size_t records) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (chdir(cwd.c_str()) != 0) _exit(127);
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    dup2(devnull, STDERR_FILENO);
    execl(STICKSLIP_CLI_PATH, STICKSLIP_CLI_PATH, "run", job.c_str(), "--out", out.c_str(),
          "--threads", "2", static_cast<char*>(nullptr));
    _exit(127);
  }
  fs::path journal = out;
  journal += ".partial/samples.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(journal) && Lines(ReadFile(journal)).size() > records) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
}

TEST(EnsembleJob, KilledHalfwayResumesWithoutLosingOrRepeatingSamples) {
  ScratchDir dir("ens_kill");
  // 200 samples of 2 s: about 1.5 s of work on 2 threads.
  std::string job = kMcJob;
  const std::string from = "\"samples\": 60";
  job.replace(job.find(from), from.size(), "\"samples\": 200");
  WriteFile(dir / "job.json", job);
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "fresh", 2), 0);
  KillWhenJournalHas(dir.path(), "job.json", dir / "res", 80);
  ASSERT_TRUE(fs::exists(dir / "res.partial/samples.jsonl"));
  ASSERT_FALSE(fs::exists(dir / "res"));

  RunReport report;
  std::string err;
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "res", 2, &report, &err), 0) << err;
  EXPECT_GE(report.units_resumed, 80);
  EXPECT_EQ(report.units_resumed + report.units_computed, 200);
  // Every index exactly once in the journal (a line cut by the kill was
  // dropped and its sample computed again).
  std::multiset<long> indices;
  const std::vector<std::string> lines = Lines(ReadFile(dir / "res/samples.jsonl"));
  for (size_t i = 1; i < lines.size(); ++i) indices.insert(Json::parse(lines[i])["index"].get<long>());
  EXPECT_EQ(indices.size(), 200u);
  EXPECT_EQ(std::set<long>(indices.begin(), indices.end()).size(), 200u);
  // And the very numbers of the uninterrupted run.
  for (const char* f : {"samples.csv", "episodes.csv", "convergence.csv"}) {
    EXPECT_EQ(ReadFile(dir / "res" / f), ReadFile(dir / "fresh" / f)) << f;
  }
  EXPECT_EQ(ReadJson(dir / "res/result.json")["statistics"],
            ReadJson(dir / "fresh/result.json")["statistics"]);
}

TEST(EnsembleJob, AChangedJobDoesNotReuseTheJournal) {
  ScratchDir dir("ens_fingerprint");
  WriteFile(dir / "job.json", kMcJob);
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "res", 2), 0);
  fs::rename(dir / "res", dir / "res.partial");  // as if killed after the last sample
  std::string changed = kMcJob;
  const std::string from = "\"seed\": 11";
  changed.replace(changed.find(from), from.size(), "\"seed\": 12");
  WriteFile(dir / "job.json", changed);
  RunReport report;
  std::string err;
  ASSERT_EQ(RunEnsemble(dir / "job.json", dir / "res", 2, &report, &err), 0);
  EXPECT_EQ(report.units_resumed, 0);
  EXPECT_NE(err.find("is from a different job"), std::string::npos) << err;
}

}  // namespace
}  // namespace stickslip::cli::testing

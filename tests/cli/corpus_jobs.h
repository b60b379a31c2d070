// The independent reference corpus (tests/reference/README.md) as the CLI
// tests read it: its manifest, the recordings of one case, the identify job
// a lab user writes for a recording (only what the user knows: the manifest's
// "known" sensors and the voltage they commanded; guesses mu 1.2, b_m
// 1.2e-4, k_e 0.065), a fit of it through the real binary, and the truth.
// Needs STICKSLIP_REFERENCE_CORPUS_DIR (the corpus fixture) and test_util.h.
#ifndef STICKSLIP_TESTS_CLI_CORPUS_JOBS_H_
#define STICKSLIP_TESTS_CLI_CORPUS_JOBS_H_

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace stickslip::cli::testing {

inline const fs::path& CorpusDir() {
  static const fs::path dir = STICKSLIP_REFERENCE_CORPUS_DIR;
  return dir;
}

inline const nlohmann::json& Manifest() {
  static const nlohmann::json m = nlohmann::json::parse(ReadFile(CorpusDir() / "manifest.json"));
  return m;
}

// The manifest's recordings of `case_name`, in its order (seed 1 first).
inline std::vector<nlohmann::json> Recordings(const std::string& case_name) {
  std::vector<nlohmann::json> out;
  for (const nlohmann::json& r : Manifest()["recordings"]) {
    if (r["case"] == case_name) out.push_back(r);
  }
  return out;
}

// The default identify job for recording r, `extra` merged in (the keys of
// its "fit" into the job's "fit", the others at the top).
inline nlohmann::json CorpusJob(const nlohmann::json& r, const nlohmann::json& extra) {
  const nlohmann::json& known = r["known"];
  nlohmann::json job = {{"job", "identify"},
                        {"trace", (CorpusDir() / r["file"].get<std::string>()).string()},
                        {"mu", 1.2},
                        {"b_m", 1.2e-4},
                        {"k_e", 0.065},
                        {"voltage", r["truth"]["voltage_from_first_sample"]},
                        {"sigma_current", known["sigma_current"]},
                        {"output", {{"plot", false}}}};
  const nlohmann::json& a = known["angle"];
  if (a["sensor"] == "encoder") {
    job["counts_per_rev"] = a["counts_per_rev"];
    job["quantizer"] = a["quantizer"];
  } else if (a["sensor"] == "gaussian") {
    job["sigma_angle"] = a["sigma"];
  }
  for (auto it = extra.begin(); it != extra.end(); ++it) {
    if (it.key() == "fit") {
      for (auto f = it->begin(); f != it->end(); ++f) job["fit"][f.key()] = f.value();
    } else {
      job[it.key()] = it.value();
    }
  }
  return job;
}

// `stickslip run` of CorpusJob(r, extra) in a scratch directory: its
// result.json, or an empty object (and a test failure) if it did not exit 0.
inline nlohmann::json RunCorpusFit(const nlohmann::json& r, const nlohmann::json& extra) {
  ScratchDir dir("corpus_fit");
  WriteFile(dir / "job.json", CorpusJob(r, extra).dump());
  const CliResult c = RunCli(dir.path(), "run -q job.json --out out");
  EXPECT_EQ(c.exit_code, 0) << r["name"] << ": " << c.err;
  if (c.exit_code != 0) return nlohmann::json::object();
  return nlohmann::json::parse(ReadFile(dir / "out/result.json"));
}

// The recording's true value of a fitted parameter (mu, mu_static or a
// model parameter).
inline double CorpusTruth(const nlohmann::json& r, const std::string& name) {
  const nlohmann::json& model = r["truth"]["model"];
  if (name == "mu") return model["friction"]["mu"].get<double>();
  if (name == "mu_static") return model["friction"]["mu_s"].get<double>();
  return model["params"][name].get<double>();
}

}  // namespace stickslip::cli::testing

#endif  // STICKSLIP_TESTS_CLI_CORPUS_JOBS_H_

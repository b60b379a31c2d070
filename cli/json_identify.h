// cli/json_identify.h — the identify library's structs and JSON.
//
// The field tables of the keys of the synthesize and identify jobs
// (cli/SCHEMA.md): SynthesisOptions, an Experiment with its trace file,
// FitOptions (multiple shooting, profile likelihood and the start search
// included), and the writers of a FitReport. As in json_libsim.h, readers
// take a strict JsonObject and throw InputError naming the field; writers
// produce the schema's keys, so a resolved job reads back as the same job.
#ifndef STICKSLIP_CLI_JSON_IDENTIFY_H_
#define STICKSLIP_CLI_JSON_IDENTIFY_H_

#include <filesystem>
#include <string>
#include <vector>

#include "fields.h"
#include "json_reader.h"
#include "stickslip/identify/compare.h"
#include "stickslip/identify/fit.h"
#include "stickslip/identify/synthesize.h"
#include "stickslip/scenario.h"

namespace stickslip::cli {

// An experiment as the job file gave it.
struct ExperimentSpec {
  identify::Experiment experiment;    // the trace read and its settings
  std::string trace_path;             // "trace" as written in the job
  std::filesystem::path resolved_path;  // where the trace was read
};

// Reads one experiment: an element of "experiments", or the top level of a
// single-"trace" job (`top_level`), whose model and solver come from `base`.
// An element may override the voltage and the initial state (alpha0,
// omega0, c0) and give a "name"; model parameters, t_a and "solver" there
// are errors. Then: "trace" (required; looked up with ResolveDataFile),
// use_recorded_voltage, channels, sigma_current and sigma_angle (> 0 or
// "estimate"), and the trace CSV itself (trace_csv.h). Does not check for
// unknown keys (the caller does, for the object it owns).
ExperimentSpec ReadExperiment(JsonObject& obj, const Scenario& base, bool top_level,
                              const std::filesystem::path& job_dir);
// The resolved experiment: name (if any), trace, channels,
// use_recorded_voltage, sigma_current and sigma_angle (number or
// "estimate"), alpha0, omega0, c0 (if set) and voltage (unless recorded).
Json ExperimentToJson(const ExperimentSpec& e);

// The keys of a synthesize job's "synthesize" object (absent: the
// defaults): sample_rate, sigma_current, sigma_angle, counts_per_rev, seed,
// channels, voltage, then the lab effects (written when not the default).
// Range checks are SynthesisOptions::IsValid, the caller's.
FieldTable<identify::SynthesisOptions> SynthesisTable();
// An experiment's own keys: name when an `element` of "experiments", trace,
// channels, sensors, start, sigmas.
FieldTable<ExperimentSpec> ExperimentTable(bool element);
// The keys of "fit" (absent: identify's defaults, with
// DefaultFitParameters). Parameter names must be scalar names of `scenario`
// other than t_a. Range checks are FitOptions::IsValid, the caller's;
// `simulator` is not a key. `candidates` (null: "candidates" is an unknown
// key) receives fit.candidates: each {"name", "add": [terms], "remove":
// [terms]}, a term any fittable name (an unknown one is an InputError
// naming it); written from *candidates when not empty.
FieldTable<identify::FitOptions> FitTable(const Scenario& scenario,
                                          std::vector<identify::Candidate>* candidates);

// Adds a fit's outcome to `out` (an object), from "parameters" to
// "start_search" (cli/SCHEMA.md, identify's result.json), "profile_ci95" in
// each profiled parameter. `experiments` is the number of experiments: with
// one, "rmse" is keyed by channel ("current"); with more, by channel and
// experiment ("current[1]").
void WriteFitReport(const identify::FitReport& r, size_t experiments, Json* out);
// The "comparison" object of a model comparison (cli/SCHEMA.md).
Json ComparisonToJson(const identify::Comparison& c);

// The file name of parameter `name`'s profile plot, without extension:
// "profile_mu", "profile_c0_1" for "c0[1]".
std::string ProfilePlotName(const std::string& name);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_IDENTIFY_H_

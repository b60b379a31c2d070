// cli/json_identify.h — the identify library's structs and JSON.
//
// Readers and writers of the keys of the synthesize and identify jobs
// (cli/SCHEMA.md): SynthesisOptions, an Experiment with its trace file,
// FitOptions and FitReport; json_shooting.cc has those of multiple
// shooting, profile likelihood and the start search. As in json_libsim.h,
// readers take a strict JsonObject and throw InputError naming the field;
// writers produce the schema's keys, so a resolved job reads back as the
// same job.
#ifndef STICKSLIP_CLI_JSON_IDENTIFY_H_
#define STICKSLIP_CLI_JSON_IDENTIFY_H_

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "fields.h"
#include "json_reader.h"
#include "stickslip/identify/compare.h"
#include "stickslip/identify/fit.h"
#include "stickslip/identify/synthesize.h"
#include "stickslip/scenario.h"

namespace stickslip::cli {

// ---- Channels ---------------------------------------------------------------

// Reads `key` of `o` ("channels"): a non-empty array of "current" and
// "angle", each optional. When present sets *current and *angle to whether
// each is listed and returns true; when absent leaves them and returns false.
bool ReadChannels(JsonObject& o, const std::string& key, bool* current, bool* angle);
// The listed channels in schema order: "current", then "angle".
std::vector<std::string> ChannelNames(bool current, bool angle);

// ---- synthesize ---------------------------------------------------------------

// The "synthesize" object of a synthesize job (absent: the defaults):
// sample_rate, sigma_current, sigma_angle, counts_per_rev, seed, channels,
// voltage. Checks for unknown keys; range checks are the caller's
// (SynthesisOptions::IsValid), after the rest of the job is read.
identify::SynthesisOptions ReadSynthesisOptions(JsonObject& top);
Json SynthesisOptionsToJson(const identify::SynthesisOptions& o);

// ---- identify: experiments ----------------------------------------------------

// An experiment as the job file gave it.
struct ExperimentSpec {
  identify::Experiment experiment;    // the trace read and its settings
  std::string trace_path;             // "trace" as written in the job
  std::filesystem::path resolved_path;  // where the trace was read
  std::vector<std::string> channels;  // the fitted channels (ChannelNames)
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

// ---- identify: the fit ----------------------------------------------------------

// The tables of a synthesize job's "synthesize" object, of an experiment's
// own keys (name when an `element` of "experiments", trace, channels,
// sensors, start, sigmas) and of "fit"; FitTable checks names
// against `scenario` and reads "candidates" into *candidates (null: no
// such key).
FieldTable<identify::SynthesisOptions> SynthesisTable();
FieldTable<ExperimentSpec> ExperimentTable(bool element);
FieldTable<identify::FitOptions> FitTable(const Scenario& scenario,
                                          std::vector<identify::Candidate>* candidates);

// The "fit" object (absent: identify's defaults). Parameter names must be
// scalar names of `scenario` other than t_a. Checks for unknown keys; range
// checks are FitOptions::IsValid, the caller's. `simulator` is left as is.
// `candidates` (may be null: then "candidates" is an unknown key) receives
// fit.candidates: each {"name", "add": [terms], "remove": [terms]}, a term
// any fittable name (an unknown one is an InputError naming it).
identify::FitOptions ReadFitOptions(JsonObject& top, const Scenario& scenario,
                                    std::vector<identify::Candidate>* candidates = nullptr);
// The resolved "fit" object, every field (non-finite bounds as null).
Json FitOptionsToJson(const identify::FitOptions& o);

// Adds a fit's outcome to `out` (an object), from "parameters" to "starts"
// (cli/SCHEMA.md, identify's result.json). `experiments` is the number of
// experiments: with one, "rmse" is keyed by channel ("current"); with more,
// by channel and experiment ("current[1]").
void WriteFitReport(const identify::FitReport& r, size_t experiments, Json* out);
// The "comparison" object of a model comparison (cli/SCHEMA.md).
Json ComparisonToJson(const identify::Comparison& c);
Json CandidatesToJson(const std::vector<identify::Candidate>& c);

// {names[k]: values[k]} for the first min(sizes) names.
Json Named(const std::vector<std::string>& names, const std::vector<double>& values);

// ---- identify: multiple shooting, profiles, start search (json_shooting.cc)

// Appends the "fit" keys "method", "max_growth", "window", "shooting",
// "profile" and "start_search" to `table`; reading them needs
// o->parameters read already (profile names are checked against them).
void AddShootingFields(FieldTable<identify::FitOptions>* table);

// Adds "method", "shooting", "profiles" and "start_search" of a
// fit's report to `out`, and "profile_ci95" to each profiled entry of
// out["parameters"] (written already).
void WriteShootingReport(const identify::FitReport& r, Json* out);

// The file name of parameter `name`'s profile plot, without extension:
// "profile_mu", "profile_c0_1" for "c0[1]".
std::string ProfilePlotName(const std::string& name);

// The profile-likelihood figures (profile_plot.cc), for each profile of
// `r`: profile_<name>.dat (value, (C_p - C_min) / s^2 of each re-optimised
// point), profile_<name>.gp and, through gnuplot, profile_<name>.png: the
// profile, the quadratic the covariance implies, the threshold 1.92 and
// both 95% intervals. Returns the files written (a failing gnuplot is a
// warning on `warn`, as for every plot).
std::vector<std::string> WriteProfilePlots(const std::filesystem::path& dir,
                                           const identify::FitReport& r, bool plot,
                                           std::ostream& warn);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_IDENTIFY_H_

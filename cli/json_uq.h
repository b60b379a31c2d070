// cli/json_uq.h — the uq library's structs (stickslip/uq/) and JSON.
//
// The "ensemble" object of an ensemble job (cli/SCHEMA.md) in both
// directions, a sample's journal record (samples.jsonl), and the statistics
// of result.json.
#ifndef STICKSLIP_CLI_JSON_UQ_H_
#define STICKSLIP_CLI_JSON_UQ_H_

#include <string>
#include <vector>

#include "json_reader.h"
#include "stickslip/uq/ensemble.h"
#include "stickslip/uq/statistics.h"

namespace stickslip::cli {

// The "ensemble" object `e` of a job whose other keys gave `base` and
// `solver`: samples (required), seed, method, sequence, replicates, threads
// (to *threads), parameters (an object name -> distribution object) and
// friction_field (a random friction field: rate, mu, mu_static, x_range).
// Validated with EnsembleProblem::IsValid; errors name the field
// ("ensemble.parameters.mu.sd = 0: must be > 0"). Throws InputError.
uq::EnsembleProblem ReadEnsemble(JsonObject& e, const Scenario& base,
                                 const SimulatorOptions& solver, int* threads);

// One distribution object: "distribution" and the keys of its kind.
uq::Distribution ReadDistribution(JsonObject& o);
// The JSON Schema of a distribution object: one branch per kind.
Json DistributionSchema();
Json DistributionToJson(const uq::Distribution& d);

// The resolved "ensemble" object (defaults filled in, threads as used),
// and the JSON Schema of the object ReadEnsemble reads.
Json EnsembleToJson(const uq::EnsembleProblem& p, int threads);
Json EnsembleSchema();

// A sample as the payload of its journal record (keyed by index): replicate,
// inputs, ok, message, stick_time, episodes, reversals, steps,
// stick_episodes ([[start, end, position], ...]); doubles round-trip.
// SampleRecordFromJson reads it back for `index`; false for anything that is
// not a complete payload.
Json SampleRecordToJson(const uq::SampleRecord& r);
bool SampleRecordFromJson(long index, const Json& payload, uq::SampleRecord* r);

// The statistics of one output: count, mean, std, mean_ci95 ([low, high],
// null when it cannot be estimated), quantiles ({"0.1": ..., ...}), p_zero,
// min, max.
struct OutputSummary {
  uq::RunningMoments moments;
  uq::MeanInterval interval;
  std::vector<double> probabilities, quantiles;
  bool has_interval{true};
};
Json OutputSummaryToJson(const OutputSummary& s);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_UQ_H_

// cli/json_uq.h — the uq library's structs (stickslip/uq/) and JSON.
//
// The "ensemble" object of an ensemble job (cli/SCHEMA.md) in both
// directions, and a sample's journal record (samples.jsonl).
#ifndef STICKSLIP_CLI_JSON_UQ_H_
#define STICKSLIP_CLI_JSON_UQ_H_

#include <string>
#include <vector>

#include "json_reader.h"
#include "stickslip/uq/ensemble.h"

namespace stickslip::cli {

// The "ensemble" object `e` of a job whose other keys gave `base` and
// `solver`: samples (required), seed, method, sequence, replicates, threads
// (to *threads), parameters (an object name -> distribution object) and
// friction_field (a random friction field: rate, mu, mu_static, x_range).
// Validated with EnsembleProblem::IsValid; errors name the field
// ("ensemble.parameters.mu.sd = 0: must be > 0"). Throws InputError.
uq::EnsembleProblem ReadEnsemble(JsonObject& e, const Scenario& base,
                                 const SimulatorOptions& solver, int* threads);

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

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_UQ_H_

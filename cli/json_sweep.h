// cli/json_sweep.h — libsim's sweep structs (stickslip/sweep.h) and JSON.
//
// The "sweep" object of a sweep job (cli/SCHEMA.md) in both directions, and a
// SweepPoint in its two written forms: the row of result.json and the
// journal record of points.jsonl from which an interrupted sweep resumes.
#ifndef STICKSLIP_CLI_JSON_SWEEP_H_
#define STICKSLIP_CLI_JSON_SWEEP_H_

#include <vector>

#include "fields.h"
#include "json_reader.h"
#include "stickslip/scenario.h"
#include "stickslip/sweep.h"

namespace stickslip::cli {

// The "sweep" object: one axis or a two-axis "grid", and the options.
struct SweepSpec {
  std::vector<SweepAxis> axes;
  // Each axis object as the user wrote it ({"parameter", "start", "stop",
  // "step"} or {"parameter", "values"}), which the resolved job repeats.
  std::vector<Json> axis_specs;
  SweepOptions options;  // threads as in the job (0 = all cores)
};

// Reads the "sweep" object `s` of a job whose other keys gave `base`: a
// single axis in `s` itself or "grid" (exactly two axes of different
// parameters), and threads, check_convergence, convergence_threshold,
// tight_factor. Every value of an axis is checked against `base`
// (Scenario::Set and IsValid); a range's values are start + i step rounded
// to the shortest decimal within 1e-10 step (0.57, not 0.5700000000000001);
// at most kMaxSweepPoints (input_limits.h) points in all, a grid's axes
// multiplied. Checks for unknown keys. Throws InputError.
SweepSpec ReadSweep(JsonObject& s, const Scenario& base);
// The JSON Schema of the "sweep" object.
Json SweepSchema();

// The resolved "sweep" object: the axis (or "grid"), then threads (as
// used), check_convergence, convergence_threshold, tight_factor.
Json SweepToJson(const SweepSpec& spec, int threads);

// A point as a result.json row: index, each swept parameter by name,
// stick_time, ok, stick_episodes, reversals, steps; stick_time_tight and
// converged if checked; message if not ok.
Json SweepPointResultJson(const SweepPoint& p, const std::vector<SweepAxis>& axes);

// A point as the payload of its journal record (Journal keys it by index):
// every other field, doubles round-trip exactly, non-finite ones as null.
// SweepPointFromJson reads it back for `index`; false for anything that is
// not a complete payload.
Json SweepPointToJson(const SweepPoint& p);
bool SweepPointFromJson(long index, const Json& payload, SweepPoint* p);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_SWEEP_H_

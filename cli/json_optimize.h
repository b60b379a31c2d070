// cli/json_optimize.h — the optimize library's structs and JSON.
//
// Readers and writers of the keys of the optimize job (cli/SCHEMA.md): the
// design problem (scenario, solver, budget, family, objective), the search
// options, and the design result. As in json_libsim.h, readers take a
// strict JsonObject and throw InputError naming the field; writers produce
// the schema's keys, so a resolved job reads back as the same job.
#ifndef STICKSLIP_CLI_JSON_OPTIMIZE_H_
#define STICKSLIP_CLI_JSON_OPTIMIZE_H_

#include <filesystem>

#include "fields.h"
#include "json_reader.h"
#include "stickslip/optimize/design.h"

namespace stickslip::cli {

// ---- Readers ------------------------------------------------------------------

// The design problem from the top level of an optimize job: the scenario
// and "solver" (json_libsim.h), "budget" (required, at least one limit),
// "family" (required; default bounds from the budget's peak voltage, or
// twice its RMS voltage, or 24 V) and "objective" (default: least stick
// time). The whole problem is not yet checked (DesignProblem::IsValid and
// CheckBudgetReachable are the caller's, after the rest of the job).
optimize::DesignProblem ReadDesignProblem(JsonObject& top,
                                          const std::filesystem::path& job_dir);

// The keys of "search" and "budget" (an infinite limit of the budget is
// left out when written).
FieldTable<optimize::SearchOptions> SearchTable();
FieldTable<optimize::SupplyBudget> BudgetTable();
// The schemas of "family" and "objective": one of their types.
Json FamilySchema();
Json ObjectiveSchema();

// The "search" object (absent: optimize's defaults). Validated.
optimize::SearchOptions ReadSearchOptions(JsonObject& top);

// ---- Writers ------------------------------------------------------------------

// type, harmonics or knots where they apply, and bounds by parameter name.
Json FamilyToJson(const optimize::ProfileFamily& f);
// type and the settings of that objective.
Json ObjectiveToJson(const optimize::DesignProblem& p);

// Adds a design's outcome to `out` (an object): when r.ok, profile,
// best_parameters, objective (with value, baseline and, for stick time,
// reduction), best, constraints (with limits), baseline (with its profile),
// robustness; always evaluations, simulations, wall_seconds, threads,
// local_runs, history. `search` is what the search ran with.
void WriteDesignResult(const optimize::DesignProblem& problem,
                       const optimize::SearchOptions& search,
                       const optimize::DesignResult& r, Json* out);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_OPTIMIZE_H_

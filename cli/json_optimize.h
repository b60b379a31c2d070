// cli/json_optimize.h — the keys of the optimize job's objects
// (cli/SCHEMA.md), for its reader and writer (optimize_job.cc) and the job
// schema. As in json_libsim.h, readers throw InputError naming the field and
// writers produce the schema's keys, so a resolved job reads back as the
// same job.
#ifndef STICKSLIP_CLI_JSON_OPTIMIZE_H_
#define STICKSLIP_CLI_JSON_OPTIMIZE_H_

#include "fields.h"
#include "stickslip/optimize/design.h"

namespace stickslip::cli {

// The keys of "search" and "budget" (an infinite limit of the budget is
// left out when written).
FieldTable<optimize::SearchOptions> SearchTable();
FieldTable<optimize::SupplyBudget> BudgetTable();
// The schemas of "family" and "objective": one of their types.
Json FamilySchema();
Json ObjectiveSchema();

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_OPTIMIZE_H_

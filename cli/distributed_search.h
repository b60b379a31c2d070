// cli/distributed_search.h — identify's multi-start and optimize's global
// stage over the processes of an MPI run (executor.h).
//
// The libraries expose a runner seam (identify::FitOptions::run_starts,
// optimize::SearchOptions::run_global); these runners implement it with one
// RunWorkItems stage: one start, or one global point, per work item. Every
// rank runs the same Fit() or Optimize() with the runner set, so every rank
// reaches the stage at the same moment; rank 0 gathers the outcomes by
// index and its Fit()/Optimize() continues exactly as the threaded run,
// while a worker's runner returns false after the stage (its Fit() or
// Optimize() then stops at once and its result is discarded).
//
// Payloads carry every double exactly: finite values as JSON numbers
// (shortest round-trip decimal), NaN and infinities as the strings "nan",
// "inf", "-inf".
#ifndef STICKSLIP_CLI_DISTRIBUTED_SEARCH_H_
#define STICKSLIP_CLI_DISTRIBUTED_SEARCH_H_

#include <string>

#include "executor.h"
#include "job.h"
#include "json_reader.h"
#include "stickslip/identify/fit.h"
#include "stickslip/optimize/design.h"

namespace stickslip::cli {

// The runners of the job file `label` run with `ctx` (on its processes, the
// stage's statistics on ctx.err unless quiet), each process on `threads`
// threads (0 = all processors).
//
// The starts of a fit as work items, one start each, run one at a time per
// process on `threads` threads (the fit's Jacobian columns in parallel).
identify::StartRunner DistributedStarts(const RunContext& ctx, const std::string& label,
                                        int threads);
// The global points of a design as work items, one point each, `threads`
// points at once per process.
optimize::PointRunner DistributedPoints(const RunContext& ctx, const std::string& label,
                                        int threads);

// Lossless JSON of the outcomes (the payloads of the two stages).
Json StartOutcomeToJson(const identify::StartOutcome& o);
identify::StartOutcome StartOutcomeFromJson(const Json& j);
Json PointEvaluationToJson(const optimize::PointEvaluation& e);
optimize::PointEvaluation PointEvaluationFromJson(const Json& j);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_DISTRIBUTED_SEARCH_H_

// cli/distributed_run.h — `stickslip run` on the processes of an MPI run.
#ifndef STICKSLIP_CLI_DISTRIBUTED_RUN_H_
#define STICKSLIP_CLI_DISTRIBUTED_RUN_H_

#include <ostream>

#include "executor.h"
#include "job.h"

namespace stickslip::cli {

// RunCommand on one of several processes (RunRequest::processes): every
// rank reads the job file and compares its bytes' fingerprint with rank
// 0's (a difference: one line from rank 0 naming both, exit 2 on every
// rank), then parses it (an error: the line from rank 0, or from the
// failing rank if only a worker fails, exit 2 on every rank). Rank 0 then
// runs RunHere; the others serve its distributed stages (Job::Serve). Every
// rank returns rank 0's exit code. A worker whose Serve throws prints one
// line and ends the whole job (Processes::Abort, exit 1).
int RunOnProcesses(const RunRequest& request, Processes& processes, std::ostream& out,
                   std::ostream& err, RunReport* report);

// RunCommand on this process: loads the job, runs it into its output
// directory, with RunContext::processes = request.processes.
int RunHere(const RunRequest& request, std::ostream& out, std::ostream& err,
            RunReport* report);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_DISTRIBUTED_RUN_H_

// cli/executor.h — parallel maps over item indices, on the threads of one
// process or on the processes of an MPI run (mpi_transport.h), through one
// interface.
//
// A stage (RunWorkItems) is a set of work items with indices [0, items)
// whose results are pure functions of their index: the points of a sweep,
// the samples of an ensemble, the starts of a multi-start fit, the
// candidates of a design's global stage. Rank 0 hands out the indices still
// to compute in batches of at most four per slot (an item running at once),
// fewer towards the end so that the last items spread over all processes. A
// process asks for its next batch when no more than two items per slot are
// left in its queue, so a process whose items are cheap simply asks more
// often (dynamic load balancing, for run costs that differ 10x between
// stick-heavy and slip-heavy points). Each finished item's JSON payload is
// handed to the job's on_result on rank 0's main thread, in completion
// order; the job stores it by index, so the numbers are the same whatever
// the number of processes and threads. A worker's payloads come to rank 0 as
// JSON text, rank 0's own as they are. On one process the same coordinator
// runs with no one to send to.
//
// Messages (their layout: executor.cc) are sent and received by the main threads only.
// A process waiting for a message sleeps between polls so that idle ranks
// do not take cores from busy ones on an oversubscribed machine: 50 us after
// a message, twice as long after each empty poll, up to 10 ms until an item
// has finished, then up to half the mean time of an item so far clamped to
// [200 us, 10 ms]. A worker with work queued and no request unanswered
// wakes when its queue falls to the low-water mark (two items per slot), and
// every 50 ms to read what rank 0 sent. Rank 0 answers every request for
// work exactly once: with a batch, or (when none is left) with the end of
// the stage once every item handed out has come back. Jobs call
// RunWorkItems in the same order on every rank.
//
// A rank that dies (kill -9, a node lost) ends the job: mpirun names the
// rank and stops the others. Rank 0 then says, as its last line, how many
// items are finished and kept in the journal:
//   error: <label>: stopped by signal S; K of N <noun> are finished and kept
//   in <journal>; run the same command again to resume (if a rank died,
//   mpirun names it)
// after which the signal's default action ends the process; the next run of
// the same command, with or without mpirun, resumes from them. The same line
// ends a stage stopped by a scheduler's time limit or Ctrl-C (SIGTERM,
// SIGINT, SIGHUP).
#ifndef STICKSLIP_CLI_EXECUTOR_H_
#define STICKSLIP_CLI_EXECUTOR_H_

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "job.h"
#include "job_common.h"
#include "journal.h"
#include "json_reader.h"
#include "mpi_transport.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip::cli {

// One stage: what to compute, and on rank 0 what to do with it.
struct WorkItems {
  // Plural noun for messages ("points", "samples", "starts").
  std::string noun{"items"};
  // Number of items; indices run from 0 to items - 1. >= 0.
  long items{0};
  // Threads of this process, as SimulatorPool takes them (0 = one per
  // processor). With items_in_parallel, that many items run at once, one
  // simulator each; else one item at a time, and compute uses the threads
  // itself (a fit whose Jacobian columns run in parallel).
  int threads{1};
  bool items_in_parallel{true};
  // Computes item `index` (a pure function of the index: the same payload on
  // any rank, thread or simulator). Called from compute threads, several at
  // once with items_in_parallel, each with its own simulator. An exception
  // fails the stage (rank 0 throws RuntimeError naming the rank and item).
  std::function<Json(long index, HybridSimulator& simulator)> compute;
  // The budget the computes run under (they are made with it), or nullptr.
  // On rank 0, once its `stop` is set no further item is handed out, every
  // worker is told, and the workers' steps are added to its `steps` (which
  // then sets `stop` at max_steps > 0). On a worker, rank 0's word sets its
  // `stop`, and its `steps` go to rank 0 with every report and, while its
  // items run, at most every 50 ms.
  RunBudget* budget{nullptr};

  // Rank 0 only (ignored elsewhere):
  // The indices to compute, in the order they are handed out, each in
  // [0, items) and listed once.
  std::vector<long> todo;
  // Called once per finished item with its payload, on the calling thread,
  // in completion order. Returns false to stop handing out items: items
  // already out still come back and are passed here, then RunWorkItems
  // returns false. An exception has the same effect and is rethrown once
  // the stage has ended.
  std::function<bool(long index, const Json& payload)> on_result;
  // If not empty, the journal that keeps the finished items: while the stage
  // runs, rank 0 handles the stop signals (above).
  std::filesystem::path journal;
  std::string label{"stickslip"};  // the job file, for that line
  // If set, rank 0 writes one line here at the end of a stage that computed
  // something: "distributed: N <noun> on P processes, T threads in all,
  // W s: the items took C s, messaging M s of CPU (U us per item, X% of the
  // items' time), threads waited Y% of their time for work" (messaging: the
  // main threads of all processes, which send, receive, parse and journal,
  // plus turning payloads into JSON).
  std::ostream* stats{nullptr};
};

// Runs one stage (collective: every rank calls it, in the same order). Rank
// 0 returns true when every item of `todo` has come back and on_result
// accepted it; false if on_result asked to stop or the budget stopped the
// stage. A worker returns true at the end of the stage, false if the job
// ended instead (rank 0 failed before or during the stage). Throws
// RuntimeError if an item's compute failed.
bool RunWorkItems(Processes& processes, const WorkItems& work);

// The end of the job, on every rank; returns rank 0's `code` on every rank.
// Rank 0 sends it to every worker and waits until each has received it, so
// no message is left in flight; a worker waits for it. Call once, after the
// job.
int FinishJob(Processes& processes, int code);

// A job's resumable map over its items with a journal, progress lines and
// the job's budget, as sweeps and ensembles run it.
struct JournaledItems {
  std::string kind;  // the progress line's label: "sweep"
  JobLimits limits;  // the job's "limits"
  // The stage, its computes running under `budget` (nullptr: no budget).
  // Its budget, todo, on_result, journal and stats are set by RunJournaled
  // and ServeJournaled.
  std::function<WorkItems(RunBudget* budget)> work;
};

struct JournaledRun {
  long resumed{0};   // items taken from the journal
  long computed{0};  // items computed in this run
};

// Rank 0, or a single process (ctx.processes nullptr or one process): clears
// the staging directory of `journal` but the journal and OutputDirectory's
// bookkeeping, opens the journal (Journal::OpenStreaming with `accept`; its
// notes on ctx.err) and runs the items it does not hold, with progress lines
// (executor.cc) under a BudgetWatch of items.limits and ctx.stop. Every
// finished item's payload is appended to the journal and passed to `keep`,
// except one whose "ok" is false that finishes once the budget is spent (it
// may have been cut short). A failed append stops handing out items. Once
// the budget is spent with items missing, closes the journal (whose records
// the next run resumes from) and throws RuntimeError "stopped:
// <BudgetWatch::Reason> after K of N <noun>"; other items missing: "the
// <kind> returned without M of its <noun>". Throws what Journal::Close,
// `keep` and RunWorkItems throw. Under MPI, prints the statistics line of
// WorkItems::stats on ctx.err unless ctx.quiet.
JournaledRun RunJournaled(const RunContext& ctx, const JournaledItems& items,
                          const std::filesystem::path& journal,
                          const Journal::Identity& identity, const Journal::Accept& accept,
                          const std::function<void(long index, const Json& payload)>& keep);
// Every other rank: the counterpart of RunJournaled (Job::Serve).
void ServeJournaled(const RunContext& ctx, const JournaledItems& items);

// Whether this process can start the threads a job asks for. OpenMP
// (libgomp) ends the whole process with its own message when it cannot
// create a team's thread (exit 1, a staging directory left behind), and
// Ceres's thread pool throws from inside a solve. A process under an
// address-space limit (`ulimit -v`: each thread reserves a stack of
// RLIMIT_STACK, 8 MiB by default) or a process-count limit can start far
// fewer threads than the 4096 `--threads` accepts, so a run checks first,
// before its output directory exists: throws InputError "<what> =
// <threads>: this process can start only K more threads ..." when fewer
// than threads + 1 threads can be started (the job's workers and one
// helper: a budget watcher, a progress thread). threads = 0 stands for all
// cores (std::thread::hardware_concurrency()). `what` names the setting
// ("--threads" or the job's field).
void CheckThreadsCanStart(int threads, const char* what);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_EXECUTOR_H_

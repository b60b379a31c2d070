// cli/distributed.h — the processes of an MPI run, and the coordinator/worker
// loop that spreads a job's independent work items over them.
//
//   mpirun -np K stickslip run JOB.json --out DIR [--threads T]
//
// starts K copies of stickslip. Rank 0 is the coordinator: it alone touches
// the result directory (the resume journal, result.json, CSV files, plots)
// and prints progress, and it computes like every other rank. Ranks 1 .. K-1
// are workers: they read and parse the same job file, take part in the job's
// distributed stages and write nothing. Every process computes on its own T
// threads (--threads or the job's "threads"; 0 = all processors it may use).
//
// A stage (RunWorkItems) is a set of work items with indices [0, items)
// whose results are pure functions of their index: the points of a sweep or
// a 2-D grid, the samples of an ensemble, the starts of a multi-start fit,
// the candidates of a design's global stage. Rank 0 hands the indices still
// to compute out in batches, on request: a process asks for more when no
// more than one item per thread is left in its queue, so a process whose
// items are cheap simply asks more often (dynamic load balancing, for run
// costs that differ 10x between stick-heavy and slip-heavy points). Each
// finished item comes back to rank 0 as a JSON payload and is handed to the
// job's on_result there, on rank 0's main thread, in completion order; the
// job stores it by index and journals it, so the numbers are those of a
// threaded run whatever the number of processes and threads.
//
// Messages are point-to-point byte strings on MPI_COMM_WORLD, sent and
// polled only by each process's main thread (MPI_THREAD_FUNNELED); compute
// threads never call MPI. A waiting process sleeps between polls (50 us
// after a message, doubling up to 1-2 ms; distributed.cc, Backoff) so that
// idle ranks do not take cores from busy ones on an oversubscribed machine. Protocol of one stage, s = the stage's number (every rank counts
// its stages; jobs call RunWorkItems in the same order on every rank):
//   worker -> 0  kTagRequest  {s, slots, 4 times, want_more, n, n x (index, ok, bytes)}
//   0 -> worker  kTagWork     {s, n, n x index}; n = 0: the stage is over
// Rank 0 answers every request with want_more exactly once: with a batch, or
// (when none is left) with the end of the stage once every item handed out
// has come back. End of the job: rank 0 sends kTagFinish {exit code} to every
// worker, each answers kTagAck, so no message is left in flight.
//
// A rank that dies (kill -9, a node lost) ends the job: mpirun names the
// rank and stops the others. Rank 0 then says, as its last line, how many
// items are finished and kept in the journal; the next run of the same
// command, with or without mpirun, resumes from them.
//
// Without an MPI launcher (none of OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_SIZE
// in the environment), with one process, or in a binary built without MPI
// (CMake option STICKSLIP_MPI off or MPI not found), Processes is a single
// process, MPI is never initialised and every job runs as it does without
// this file.
#ifndef STICKSLIP_CLI_DISTRIBUTED_H_
#define STICKSLIP_CLI_DISTRIBUTED_H_

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "json_reader.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip::cli {

class Processes {
 public:
  // Initialises MPI (MPI_THREAD_FUNNELED) if the binary has MPI and an MPI
  // launcher started this process; else a single process (rank 0 of 1).
  Processes(int* argc, char*** argv);
  // Finalises MPI if it was initialised.
  ~Processes();
  Processes(const Processes&) = delete;
  Processes& operator=(const Processes&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  // More than one process: jobs distribute their stages.
  bool distributed() const { return size_ > 1; }
  // True if this binary was built with MPI.
  static bool Available();

  // Collective. True if every rank passes the same `text`; else false and
  // *differs (on every rank) names the first rank whose text differs from
  // rank 0's and both texts: "rank 2 has X, rank 0 has Y".
  bool Agree(const std::string& text, std::string* differs) const;
  // Collective. The logical AND of `ok` over the ranks.
  bool AllOk(bool ok) const;
  // Collective. Rank 0's `value`, on every rank.
  bool RootValue(bool value) const;
  // The end of the job, on every rank. Rank 0 sends `code` to every worker
  // and waits until each has received it; a worker waits for rank 0's code
  // (sleeping between polls) and returns it. Call once, after the job.
  int Finish(int code);
  // Ends every process of the job now with `code` (MPI_Abort): for an
  // error that leaves the ranks out of step. Without MPI: std::exit.
  [[noreturn]] void Abort(int code) const;

  // Internal to RunWorkItems: the number of the next stage; rank 0's
  // messages of later stages that arrived early; set once a worker has
  // received the end of the job.
  long NextStage() { return ++stage_; }
  std::vector<std::pair<int, std::string>>& early_requests() { return early_; }
  void SetFinished(int code) {
    finished_ = true;
    finish_code_ = code;
  }

 private:
  int rank_{0};
  int size_{1};
  bool mpi_{false};
  long stage_{0};
  bool finished_{false};
  int finish_code_{0};
  std::vector<std::pair<int, std::string>> early_;
};

// One distributed stage: what to compute, and on rank 0 what to do with it.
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

  // Rank 0 only (ignored elsewhere):
  // The indices to compute, in the order they are handed out (the items not
  // taken from a journal), each in [0, items) and listed once.
  std::vector<long> todo;
  // Called once per finished item with its payload, on the calling thread,
  // in completion order. Returns false to stop handing out items (a failed
  // journal append): items already out still come back and are passed here,
  // then RunWorkItems returns false. An exception has the same effect and is
  // rethrown once the stage has ended.
  std::function<bool(long index, const Json& payload)> on_result;
  // The journal that keeps the finished items. If a signal (mpirun stopping
  // the job after a rank died, Ctrl-C) ends rank 0 during the stage, its
  // last line is "error: <label>: stopped by signal S; K of N <noun> are
  // finished and kept in <journal>; run the same command again to resume".
  // Empty: no such line.
  std::filesystem::path journal;
  std::string label{"stickslip"};  // the job file, for that line
  // If set, rank 0 writes one line here at the end of a stage that computed
  // something: the items, processes and threads, the wall time, the time
  // the items took (summed over threads), the CPU time of messaging (the
  // main threads of all processes, which send, receive, parse and journal,
  // plus turning payloads into JSON) per item and as a share of the items'
  // time, and the share of time the compute threads waited for work.
  std::ostream* stats{nullptr};
};

// Runs one stage over the processes (collective: every rank calls it, in the
// same order). Rank 0 returns true when every item of `todo` has come back
// and on_result accepted it; false if on_result asked to stop. A worker
// returns true at the end of the stage, false if the job ended instead
// (rank 0 failed before or during the stage; Finish then returns its code).
// With a single process: runs `todo` on this process's threads, the same
// way. Throws RuntimeError if an item's compute failed.
bool RunWorkItems(Processes& processes, const WorkItems& work);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_DISTRIBUTED_H_

// cli/job.h — JSON jobs: parse a job file into a Job, run it into a result
// directory.
//
// A job file is a JSON object whose "job" key names its kind. Kinds live in
// a JobRegistry (name -> parser); each kind is one source file that knows its
// own keys and outputs (simulate_job.cc, sweep_job.cc, ...). Adding a kind
// means a new file, its declaration in job_kinds.h and one line in
// BuiltinJobs(); nothing else changes.
//
// Error channels (errors.h): anything wrong with the job file, its data files
// or the command line throws InputError before anything is written (exit 2);
// a run that fails writes a complete result with "ok": false (exit 1).
#ifndef STICKSLIP_CLI_JOB_H_
#define STICKSLIP_CLI_JOB_H_

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "json_reader.h"
#include "output_dir.h"

namespace stickslip::cli {

class Processes;  // mpi_transport.h

// What a parser needs to know about where the job came from.
struct ParseContext {
  std::filesystem::path job_file;  // as given on the command line
  std::filesystem::path job_dir;   // its directory (data paths resolve here)
  std::string description;         // the job's optional "description"
};

// Settings of one `stickslip run`.
struct RunContext {
  std::optional<int> threads;  // --threads: overrides the job's thread count
  bool quiet{false};           // --quiet: no progress, no summary
  std::ostream* out{nullptr};  // summary lines
  std::ostream* err{nullptr};  // progress, warnings, errors
  // The processes of an MPI run (mpi_transport.h); nullptr or a single
  // process: the job runs on this process alone. Run is called on rank 0
  // only, Serve on every other rank.
  Processes* processes{nullptr};
  // A stop request from the program that runs the job (the Python module
  // sets it on KeyboardInterrupt), or nullptr. Once it is set, the job's
  // simulations stop as when a limit is reached (BudgetWatch, job_common.h:
  // running ones within 1024 steps, new ones before their first) and Run
  // throws RuntimeError "stopped: interrupted ..." (a sweep or ensemble
  // keeps its journal).
  const std::atomic<bool>* stop{nullptr};
  // Called with (items done, items in all) at every progress update of a
  // job made of many items (sweep points, ensemble samples; executor.h),
  // on the thread that runs the job, whatever `quiet` says; empty: none.
  std::function<void(long done, long total)> on_progress;
};

// What a run did, for the summary line and for tests.
struct RunReport {
  bool ok{false};            // every simulation succeeded
  std::string message;       // one line: what was written / what failed
  long units_total{0};       // simulations (sweep points) in the job
  long units_computed{0};    // run in this invocation
  long units_resumed{0};     // taken from an interrupted earlier run
};

class Job {
 public:
  virtual ~Job() = default;
  // The job kind ("simulate", ...).
  virtual std::string kind() const = 0;
  // One line for `stickslip validate`: what would run.
  virtual std::string Describe() const = 0;
  // The fully resolved job in job-schema form (defaults filled in); written
  // as "scenario" into the result so the result documents exactly what ran.
  virtual Json Resolved(const RunContext& ctx) const = 0;
  // True if the staging directory of an interrupted run may hold reusable
  // work (a Journal, journal.h, such as a sweep's points.jsonl); then it is
  // kept, not cleared.
  virtual bool ResumesFromStaging() const { return false; }
  // Runs the job, writing every result file into `staging` (which exists).
  // Throws RuntimeError if it cannot finish writing.
  virtual RunReport Run(const std::filesystem::path& staging,
                        const RunContext& ctx) = 0;
  // Under mpirun, on every rank but 0: takes part in the distributed stages
  // (RunWorkItems, executor.h) that Run makes on rank 0, in the same
  // order, then returns; writes nothing. Default: a job without distributed
  // stages (the other ranks wait while rank 0 runs it).
  virtual void Serve(const RunContext& ctx) { (void)ctx; }
  // The job's own thread count (its field, e.g. "sweep.threads", and value,
  // 0 = all cores), or nullopt for a job that runs on one thread whatever
  // --threads says (the default).
  struct ThreadSetting {
    std::string field;
    int threads;
  };
  virtual std::optional<ThreadSetting> OwnThreads() const { return std::nullopt; }
  // The most worker threads the run starts on this process at once (0: all
  // cores): --threads when given, else the job's own setting; 1 without
  // one. The run checks that the process can start them before anything is
  // written (executor.h).
  int Threads(const RunContext& ctx) const {
    const std::optional<ThreadSetting> own = OwnThreads();
    if (!own) return 1;
    return ctx.threads ? *ctx.threads : own->threads;
  }
};

// True if `ctx` runs on several processes (Run must then distribute its
// stages through RunWorkItems, and Serve mirror them).
bool IsDistributed(const RunContext& ctx);

using JobParser = std::function<std::unique_ptr<Job>(JsonObject& top,
                                                     const ParseContext& ctx)>;

struct JobKind {
  std::string name;         // value of "job"
  std::string description;  // one line, for --help
  JobParser parse;          // reads every key of its kind, validates
};

// The job kinds by name.
class JobRegistry {
 public:
  explicit JobRegistry(std::vector<JobKind> kinds);
  std::vector<std::string> Names() const;  // in name order
  const std::map<std::string, JobKind>& kinds() const { return kinds_; }

 private:
  std::map<std::string, JobKind> kinds_;
};

// The built-in kinds: simulate, sweep, ensemble, synthesize, identify, optimize.
const JobRegistry& BuiltinJobs();

// Reads (at most kMaxJobFileBytes), parses and validates a job file. Throws
// InputError, whose location() names the job file when the error has no
// other location.
std::unique_ptr<Job> LoadJob(const std::filesystem::path& job_file,
                             const JobRegistry& registry = BuiltinJobs());
// The same from text already read (display_name stands for the file).
std::unique_ptr<Job> ParseJob(const std::string& text,
                              const ParseContext& ctx,
                              const JobRegistry& registry = BuiltinJobs());

// The two steps of `stickslip run` after the job is parsed, shared by
// RunCommand and by programs that report errors their own way (the Python
// module):
//   PrepareRun checks `out_dir` as a result directory (OutputDirectory) and
//   that the process can start the job's threads; throws InputError, having
//   written nothing.
//   RunPrepared completes an interrupted commit in it, runs the job into the
//   staging directory and commits it. If anything throws, the staging
//   directory is removed, except a resumable job's after a failure that is
//   not bad input (it keeps the journal to resume from), and the exception
//   propagates; *kept_staging (if given) says which.
OutputDirectory PrepareRun(const Job& job, const std::filesystem::path& out_dir,
                           const RunContext& ctx);
RunReport RunPrepared(Job& job, const OutputDirectory& dir, const RunContext& ctx,
                      bool* kept_staging = nullptr);

// "error: <location>: <message>" for an InputError from LoadJob (for any
// other exception, "error: <job_file>: <what>"), as one printable line of at
// most kMessageBytes (message.h).
std::string FormatInputError(const std::string& job_file, const std::exception& e);

// The commands, as main() runs them. Each returns an exit code (errors.h)
// and writes messages to the given streams. Nothing escapes them: any
// exception while loading the job or checking --out (parsing, file access,
// allocation) is one line and exit code 2; while running, an InputError is
// exit code 2 and any other exception exit code 1.
struct RunRequest {
  std::filesystem::path job_file;
  std::optional<std::filesystem::path> out_dir;  // default: out/<job file stem>
  std::optional<int> threads;
  bool quiet{false};
  // The processes of an MPI run (mpi_transport.h), or nullptr. With several,
  // every rank runs RunCommand: all check that they read the same job file
  // (else exit 2 on every rank, one line from rank 0) and parse it; rank 0
  // runs the job and writes the results, the others serve its stages; every
  // rank returns rank 0's exit code.
  Processes* processes{nullptr};
};
int RunCommand(const RunRequest& request, std::ostream& out, std::ostream& err,
               RunReport* report = nullptr);
int ValidateCommand(const std::filesystem::path& job_file, std::ostream& out,
                    std::ostream& err);
// Prints the parameter table (ParameterRows, json_libsim.h: name, unit,
// default, bounds, description).
void PrintParameterTable(std::ostream& out);

// Stable 64-bit FNV-1a hash of `text`, as 16 hex digits.
std::string Fingerprint(const std::string& text);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JOB_H_

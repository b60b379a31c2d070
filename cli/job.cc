#include "job.h"

#include <array>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>

#include "csv.h"
#include "executor.h"
#include "errors.h"
#include "input_limits.h"
#include "job_kinds.h"
#include "json_libsim.h"
#include "message.h"
#include "output_dir.h"
#include "stickslip/hybrid_simulator.h"
#include "stickslip/model.h"
#include "suggest.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

JobRegistry::JobRegistry(std::vector<JobKind> kinds) {
  for (JobKind& k : kinds) {
    const std::string name = k.name;
    if (!kinds_.emplace(name, std::move(k)).second) {
      throw std::logic_error("job kind registered twice: " + name);
    }
  }
}

std::vector<std::string> JobRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, kind] : kinds_) names.push_back(name);
  return names;
}

const JobRegistry& BuiltinJobs() {
  static const JobRegistry registry({SimulateJobKind(), SweepJobKind(), EnsembleJobKind(),
                                     OptimizeJobKind(), SynthesizeJobKind(), IdentifyJobKind()});
  return registry;
}

std::unique_ptr<Job> ParseJob(const std::string& text, const ParseContext& ctx,
                              const JobRegistry& registry) {
  const Json doc = ParseJsonText(text, ctx.job_file.string());
  JsonObject top(doc, "");
  std::string kind_name;
  const std::vector<std::string> names = registry.Names();
  if (!top.Has("job")) {
    throw InputError("missing key \"job\" (one of " + QuotedList(names) + ")");
  }
  if (!top.ReadString("job", &kind_name)) {
    throw std::logic_error("job key vanished");
  }
  const auto kind = registry.kinds().find(kind_name);
  if (kind == registry.kinds().end()) {
    throw InputError("job = " + Quoted(kind_name) + ": unknown job kind" +
                     SuggestionSuffix(kind_name, names));
  }
  ParseContext with_description = ctx;
  top.ReadString("description", &with_description.description);
  std::string schema;
  top.ReadString("$schema", &schema);  // for editors; not used
  return kind->second.parse(top, with_description);
}

std::unique_ptr<Job> LoadJob(const fs::path& job_file,
                             const JobRegistry& registry) {
  const std::string text = ReadInputFile(job_file, kMaxJobFileBytes, job_file.string());
  ParseContext ctx;
  ctx.job_file = job_file;
  ctx.job_dir = job_file.parent_path();
  return ParseJob(text, ctx, registry);
}

std::string FormatInputError(const std::string& job_file,
                             const std::exception& e) {
  const auto* input = dynamic_cast<const InputError*>(&e);
  const std::string where =
      input != nullptr && !input->location().empty() ? input->location() : job_file;
  // One short printable line, always: a value quoted from a file might hold
  // anything.
  return MessageLine("error: " + Printable(where, 3 * kQuotedChars) + ": " + e.what());
}

namespace {

// The one line for the exception in flight (call only inside a catch).
// Nothing escapes: allocation failures, filesystem errors, JSON library
// errors and unknown exceptions are all described.
std::string DescribeCurrentException(const std::string& job_file) {
  try {
    throw;
  } catch (const std::bad_alloc&) {
    return FormatInputError(job_file, std::runtime_error("out of memory"));
  } catch (const std::exception& e) {
    return FormatInputError(job_file, e);
  } catch (...) {
    return FormatInputError(job_file, std::runtime_error("unknown failure"));
  }
}

bool CurrentExceptionIsInputError() {
  try {
    throw;
  } catch (const InputError&) {
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace

bool IsDistributed(const RunContext& ctx) {
  return ctx.processes != nullptr && ctx.processes->distributed();
}

OutputDirectory PrepareRun(const Job& job, const fs::path& out_dir, const RunContext& ctx) {
  OutputDirectory dir(out_dir);
  if (const std::optional<Job::ThreadSetting> own = job.OwnThreads()) {
    CheckThreadsCanStart(job.Threads(ctx), ctx.threads ? "--threads" : own->field.c_str());
  }
  return dir;
}

RunReport RunPrepared(Job& job, const OutputDirectory& dir, const RunContext& ctx,
                      bool* kept_staging) {
  if (kept_staging != nullptr) *kept_staging = false;
  try {
    dir.Recover(ctx.err);
    if (job.ResumesFromStaging()) {
      dir.CreateOrKeep();
    } else {
      dir.CreateFresh();
    }
    RunReport result = job.Run(dir.staging_dir(), ctx);
    dir.Commit();
    return result;
  } catch (...) {
    std::error_code ec;
    if (!CurrentExceptionIsInputError() && job.ResumesFromStaging() &&
        fs::exists(dir.staging_dir(), ec)) {
      if (kept_staging != nullptr) *kept_staging = true;
    } else {
      dir.Discard();
    }
    throw;
  }
}

namespace {

// RunCommand on this process: loads the job, runs it into its output
// directory, with RunContext::processes = request.processes.
int RunHere(const RunRequest& request, std::ostream& out, std::ostream& err,
            RunReport* report) {
  const std::string job_name = request.job_file.string();
  std::unique_ptr<Job> job;
  std::optional<OutputDirectory> dir;
  // Everything before the run is the input's fault: the job file, its data
  // files, the --out path and a thread count the process cannot start.
  RunContext ctx;
  ctx.threads = request.threads;
  ctx.quiet = request.quiet;
  ctx.out = &out;
  ctx.err = &err;
  ctx.processes = request.processes;
  try {
    job = LoadJob(request.job_file);
    dir.emplace(PrepareRun(*job,
                           request.out_dir ? *request.out_dir
                                           : fs::path("out") / request.job_file.stem(),
                           ctx));
  } catch (...) {
    err << DescribeCurrentException(job_name) << "\n";
    return kExitBadInput;
  }
  RunReport result;
  bool kept = false;
  try {
    result = RunPrepared(*job, *dir, ctx, &kept);
  } catch (...) {
    const bool input = CurrentExceptionIsInputError();
    std::string line = DescribeCurrentException(job_name);
    if (kept) {
      line = MessageLine(line + " (finished work kept in " +
                         Quoted(dir->staging_dir().string(), 2 * kQuotedChars) +
                         "; run the same command again to resume)");
    }
    err << line << "\n";
    return input ? kExitBadInput : kExitRuntimeFailure;
  }
  if (report != nullptr) *report = result;
  if (!result.ok) {
    err << MessageLine("error: " + Printable(job_name, 3 * kQuotedChars) + ": " +
                       result.message + " (results in " + dir->final_dir().string() + ")")
        << "\n";
    return kExitRuntimeFailure;
  }
  if (!request.quiet) {
    out << result.message << " -> " << dir->final_dir().string() << "\n";
  }
  return kExitOk;
}

// What every rank must agree on: the fingerprint and size of the job
// file's bytes, or that it cannot be read.
std::string JobFileIdentity(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in || std::filesystem::is_directory(file)) return "no readable job file";
  std::ostringstream text;
  text << in.rdbuf();
  return "job file fingerprint " + Fingerprint(text.str()) + " (" +
         std::to_string(text.str().size()) + " bytes)";
}

// RunCommand on several processes: every rank reads the job file and compares
// its fingerprint with rank 0's, then parses it (an error: one line, exit 2 on
// every rank). Rank 0 runs RunHere; the others serve its distributed stages
// (Job::Serve); a worker whose Serve throws prints one line and ends the job
// (Processes::Abort, exit 1). Every rank returns rank 0's exit code.
int RunOnProcesses(const RunRequest& request, Processes& processes, std::ostream& out,
                   std::ostream& err, RunReport* report) {
  const std::string name = request.job_file.string();
  const std::string rank = "rank " + std::to_string(processes.rank());
  std::string differs;
  if (!processes.Agree(JobFileIdentity(request.job_file), &differs)) {
    if (processes.root()) {
      err << "error: " << name << ": the ranks read different job files (" << differs
          << "); every rank must read the same file\n";
    }
    return kExitBadInput;
  }
  std::unique_ptr<Job> job;
  std::string problem;
  try {
    job = LoadJob(request.job_file);
  } catch (const std::exception& e) {
    problem = FormatInputError(name, e);  // "error: <where>: <message>"
    if (!processes.root()) problem.insert(7, rank + ": ");
  }
  if (!processes.AllOk(problem.empty())) {
    // The same bytes fail the same way on every rank: rank 0 speaks for
    // them. A worker speaks only when rank 0 could load the job (a data
    // file that worker cannot read).
    const bool root_ok = processes.RootValue(problem.empty());
    if (!problem.empty() && (processes.root() || root_ok)) err << problem << "\n";
    if (processes.root() && root_ok) {
      err << "error: " << name << ": another rank cannot load the job (its line above)\n";
    }
    return kExitBadInput;
  }
  if (processes.root()) return FinishJob(processes, RunHere(request, out, err, report));

  RunContext ctx;
  ctx.threads = request.threads;
  ctx.quiet = true;
  std::ostringstream ignored;
  ctx.out = &ignored;
  ctx.err = &err;
  ctx.processes = &processes;
  try {
    job->Serve(ctx);
  } catch (const std::exception& e) {
    err << "error: " << rank << ": " << name << ": " << e.what() << "\n";
    processes.Abort(kExitRuntimeFailure);
  }
  return FinishJob(processes, kExitOk);
}

}  // namespace

int RunCommand(const RunRequest& request, std::ostream& out, std::ostream& err,
               RunReport* report) {
  if (request.processes != nullptr && request.processes->distributed()) {
    return RunOnProcesses(request, *request.processes, out, err, report);
  }
  return RunHere(request, out, err, report);
}

int ValidateCommand(const fs::path& job_file, std::ostream& out,
                    std::ostream& err) {
  try {
    std::unique_ptr<Job> job = LoadJob(job_file);
    out << "ok: " << job_file.string() << ": " << job->Describe() << "\n";
    return kExitOk;
  } catch (...) {
    err << DescribeCurrentException(job_file.string()) << "\n";
    return kExitBadInput;
  }
}


void PrintParameterTable(std::ostream& out) {
  // Every column but the last padded to its widest cell and two spaces.
  std::vector<std::array<std::string, 5>> rows = {
      {"name", "unit", "default", "bounds", "description"}};
  for (const ParameterRow& r : ParameterRows()) {
    rows.push_back({r.name, r.unit, r.fallback, r.bounds, r.description});
  }
  size_t width[4] = {};
  for (const auto& row : rows) {
    for (size_t c = 0; c < 4; ++c) width[c] = std::max(width[c], row[c].size() + 2);
  }
  for (const auto& row : rows) {
    for (size_t c = 0; c < 4; ++c) {
      out << std::left << std::setw(static_cast<int>(width[c])) << row[c];
    }
    out << row[4] << "\n";
  }
  out << "\nAll of these are top-level keys of a job file, and any of them can be "
         "swept\n(plus a1..aK, b1..bK of a fourier voltage); see cli/SCHEMA.md.\n";
}

std::string Fingerprint(const std::string& text) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a 64-bit offset basis
  for (unsigned char ch : text) {
    hash ^= ch;
    hash *= 1099511628211ull;  // FNV prime
  }
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << hash;
  return os.str();
}

}  // namespace stickslip::cli

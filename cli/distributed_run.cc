#include "distributed_run.h"

#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "errors.h"

namespace stickslip::cli {

namespace {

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

}  // namespace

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

}  // namespace stickslip::cli

// stickslip — command-line runner of JSON jobs (simulate, sweep, ...), on one
// process or, under mpirun, on several (mpi_transport.h, executor.h).
//
//   stickslip run JOB.json [--out DIR] [--threads N] [--quiet]
//   stickslip validate JOB.json
//   stickslip params
//   stickslip schema
//
// Exit codes: 0 ok, 1 the run failed, 2 bad input (job file, data, options).
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mpi_transport.h"
#include "errors.h"
#include "job.h"
#include "message.h"
#include "output_dir.h"
#include "schema.h"

namespace {

constexpr const char* kFooter = R"(Examples:
  stickslip run configs/paper_simulate.json          # writes out/paper_simulate/
  stickslip run configs/paper_fig3.json --threads 2  # the paper's Fig. 3 sweep
  stickslip validate my_job.json                     # check a job, run nothing
  stickslip params                                   # model parameters and units
  stickslip schema > stickslip.schema.json           # JSON Schema of job files
  mpirun -np 8 stickslip run configs/paper_fig3.json --threads 1
                                                     # over 8 MPI processes (docs/cluster.md)

A job is a JSON object: {"job": "simulate", "mu": 0.8, "t_a": 10}. Keys are
documented in cli/SCHEMA.md; unknown keys are errors.
Exit codes: 0 ok, 1 the run failed, 2 bad input.)";

namespace cli = stickslip::cli;

// Writes "error: <what>" as one line to stderr and returns `code`.
int Fail(const std::string& what, int code) {
  std::cerr << cli::MessageLine("error: " + what) << "\n";
  return code;
}

int Main(int argc, char** argv) {
  using cli::kExitBadInput;
  // Under mpirun: the processes of the run (MPI initialised); else one.
  cli::Processes processes(&argc, &argv);
  const bool speak = processes.root();  // one rank prints help and usage errors
  CLI::App app{
      "stickslip: simulate a DC motor driving a cart through a scotch yoke with "
      "Coulomb (stick/slip) friction, from JSON job files."};
  app.footer(kFooter);
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(STICKSLIP_VERSION));

  std::string job_file;
  std::string out_dir;  // given (even as "") when --out was on the line
  int threads = -1;
  bool quiet = false;
  CLI::App* run = app.add_subcommand(
      "run", "Run a job; results go to DIR/ (written atomically via DIR.partial/).");
  run->add_option("job", job_file, "Job file (JSON)")->required();
  CLI::Option* out_option = run->add_option(
      "--out,-o", out_dir, "Result directory (default: out/<job file stem>)");
  run->add_option("--threads,-j", threads,
                  "Worker threads for sweeps and ensembles, 0 = all cores "
                  "(overrides \"sweep.threads\", \"ensemble.threads\")")
      ->check(CLI::Range(0, 4096));
  run->add_flag("--quiet,-q", quiet, "No progress or summary (warnings stay)");
  run->footer(
      "Example: stickslip run configs/paper_fig3.json --out out/fig3 --threads 2\n"
      "Writes result.json, CSV files and a PNG plot (if gnuplot is installed).\n"
      "A sweep or ensemble that is interrupted resumes when the same command is run again.");

  CLI::App* validate =
      app.add_subcommand("validate", "Parse and check a job file; run nothing.");
  validate->add_option("job", job_file, "Job file (JSON)")->required();

  CLI::App* params = app.add_subcommand(
      "params", "Print the model parameters: name, unit, default, bounds.");

  CLI::App* schema = app.add_subcommand(
      "schema", "Print the JSON Schema (draft 2020-12) of job files, for editors and validators.");
  std::string markdown;
  schema->add_option("--markdown", markdown,
                     "Print the Markdown table of one object instead, KIND.KEY "
                     "(identify.fit, simulate.solver): the tables of cli/SCHEMA.md");
  schema->footer(
      "Example: stickslip schema > stickslip.schema.json; a job file may name it in \"$schema\".");

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return speak ? app.exit(e) : 0;
  } catch (const CLI::ParseError& e) {
    return speak ? Fail(e.what() + std::string(" (see stickslip --help)"), kExitBadInput)
                 : kExitBadInput;
  } catch (const std::exception& e) {
    return speak ? Fail(e.what(), kExitBadInput) : kExitBadInput;
  }

  // The commands catch everything about a job themselves; this is the last
  // net, so that no exception ever ends the program with abort().
  try {
    if (*run) {
      cli::RunRequest request;
      request.job_file = job_file;
      if (out_option->count() > 0) request.out_dir = out_dir;  // "" is an error
      if (threads >= 0) request.threads = threads;
      request.quiet = quiet;
      request.processes = &processes;
      return cli::RunCommand(request, std::cout, std::cerr);
    }
    if (!speak) return 0;  // validate and params: rank 0 answers for all
    if (*validate) return cli::ValidateCommand(job_file, std::cout, std::cerr);
    if (*params) {
      cli::PrintParameterTable(std::cout);
      return 0;
    }
    if (*schema) {
      std::cout << (markdown.empty() ? cli::JobSchema().dump(2) + "\n"
                                     : cli::MarkdownTableAt(markdown));
      return 0;
    }
  } catch (const cli::InputError& e) {
    // schema --markdown naming no table (the other commands report their own)
    return Fail(e.what(), kExitBadInput);
  } catch (const std::exception& e) {
    return Fail(e.what(), cli::kExitRuntimeFailure);
  } catch (...) {
    return Fail("unknown failure", cli::kExitRuntimeFailure);
  }
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  cli::FailOversizeWrites();
  return cli::CheckStandardOutput(Main(argc, argv), std::cerr);
}

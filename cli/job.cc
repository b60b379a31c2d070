#include "job.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "csv.h"
#include "distributed.h"
#include "distributed_run.h"
#include "ensemble_job.h"
#include "errors.h"
#include "optimize_job.h"
#include "output_dir.h"
#include "simulate_job.h"
#include "stickslip/hybrid_simulator.h"
#include "stickslip/model.h"
#include "suggest.h"
#include "sweep_job.h"
#include "synthesize_job.h"
#include "identify_job.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

void JobRegistry::Add(JobKind kind) {
  const std::string name = kind.name;
  if (!kinds_.emplace(name, std::move(kind)).second) {
    throw std::logic_error("job kind registered twice: " + name);
  }
}

const JobKind* JobRegistry::Find(const std::string& name) const {
  const auto it = kinds_.find(name);
  return it == kinds_.end() ? nullptr : &it->second;
}

std::vector<std::string> JobRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, kind] : kinds_) names.push_back(name);
  return names;
}

const JobRegistry& BuiltinJobs() {
  static const JobRegistry registry = [] {
    JobRegistry r;
    r.Add(SimulateJobKind());
    r.Add(SweepJobKind());
    r.Add(EnsembleJobKind());
    r.Add(OptimizeJobKind());
    r.Add(SynthesizeJobKind());
    r.Add(IdentifyJobKind());
    return r;
  }();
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
  const JobKind* kind = registry.Find(kind_name);
  if (kind == nullptr) {
    throw InputError("job = \"" + kind_name + "\": unknown job kind" +
                     SuggestionSuffix(kind_name, names));
  }
  ParseContext with_description = ctx;
  top.ReadString("description", &with_description.description);
  return kind->parse(top, with_description);
}

std::unique_ptr<Job> LoadJob(const fs::path& job_file,
                             const JobRegistry& registry) {
  std::ifstream in(job_file, std::ios::binary);
  if (!in || fs::is_directory(job_file)) {
    throw InputError("cannot read job file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  ParseContext ctx;
  ctx.job_file = job_file;
  ctx.job_dir = job_file.parent_path();
  return ParseJob(text.str(), ctx, registry);
}

std::string FormatInputError(const std::string& job_file,
                             const std::exception& e) {
  const auto* input = dynamic_cast<const InputError*>(&e);
  const std::string where =
      input != nullptr && !input->location().empty() ? input->location() : job_file;
  // One line, always: messages never contain newlines, but a value quoted
  // from a file might.
  std::string message = "error: " + where + ": " + e.what();
  for (char& ch : message) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  return message;
}

fs::path DefaultOutputDir(const fs::path& job_file) {
  return fs::path("out") / job_file.stem();
}

bool IsDistributed(const RunContext& ctx) {
  return ctx.processes != nullptr && ctx.processes->distributed();
}

int RunCommand(const RunRequest& request, std::ostream& out, std::ostream& err,
               RunReport* report) {
  if (request.processes != nullptr && request.processes->distributed()) {
    return RunOnProcesses(request, *request.processes, out, err, report);
  }
  return RunHere(request, out, err, report);
}

int RunHere(const RunRequest& request, std::ostream& out, std::ostream& err,
            RunReport* report) {
  const std::string job_name = request.job_file.string();
  std::unique_ptr<Job> job;
  std::optional<OutputDirectory> dir;
  try {
    job = LoadJob(request.job_file);
    dir.emplace(request.out_dir ? *request.out_dir
                                : DefaultOutputDir(request.job_file));
  } catch (const InputError& e) {
    err << FormatInputError(job_name, e) << "\n";
    return kExitBadInput;
  }
  RunContext ctx;
  ctx.threads = request.threads;
  ctx.quiet = request.quiet;
  ctx.out = &out;
  ctx.err = &err;
  ctx.processes = request.processes;
  RunReport result;
  try {
    if (job->ResumesFromStaging()) {
      dir->CreateOrKeep();
    } else {
      dir->CreateFresh();
    }
    result = job->Run(dir->staging_dir(), ctx);
    dir->Commit();
  } catch (const InputError& e) {
    dir->Discard();
    err << FormatInputError(job_name, e) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "error: " << job_name << ": " << e.what();
    if (job->ResumesFromStaging() && fs::exists(dir->staging_dir())) {
      err << " (finished work kept in " << dir->staging_dir().string()
          << "; run the same command again to resume)";
    } else {
      dir->Discard();
    }
    err << "\n";
    return kExitRuntimeFailure;
  }
  if (report != nullptr) *report = result;
  if (!result.ok) {
    err << "error: " << job_name << ": " << result.message << " (results in "
        << dir->final_dir().string() << ")\n";
    return kExitRuntimeFailure;
  }
  if (!request.quiet) {
    out << result.message << " -> " << dir->final_dir().string() << "\n";
  }
  return kExitOk;
}

int ValidateCommand(const fs::path& job_file, std::ostream& out,
                    std::ostream& err) {
  try {
    std::unique_ptr<Job> job = LoadJob(job_file);
    out << "ok: " << job_file.string() << ": " << job->Describe() << "\n";
    return kExitOk;
  } catch (const InputError& e) {
    err << FormatInputError(job_file.string(), e) << "\n";
    return kExitBadInput;
  }
}

namespace {


}  // namespace

void PrintParameterTable(std::ostream& out) {
  struct Row {
    std::string name, unit, fallback, bounds, description;
  };
  std::vector<Row> rows;
  const ModelParameters defaults;
  for (const ParameterInfo& info : ModelParameterTable()) {
    Row row;
    row.name = info.name;
    row.unit = info.unit;
    if (row.name == "mu_static" && !defaults.mu_static) {
      row.fallback = "= mu";
    } else {
      double value = 0.0;
      GetModelParameter(defaults, info.name, &value);
      row.fallback = FormatNumber(value);
    }
    row.bounds = (info.strictly_positive ? "> " : ">= ") + FormatNumber(info.lower);
    row.description = info.description;
    rows.push_back(row);
  }
  const Scenario scenario;
  rows.push_back({"friction_field", "-", "none", "x, mu[, mu_static]",
                  "mu(x), mu_s(x) piecewise constant in x = d cos(alpha); replaces mu, mu_static"});
  rows.push_back({"centripetal", "-", "quadratic", "quadratic|as_printed",
                  "centripetal term of Eq. (10): physical or as printed"});
  rows.push_back({"v0", "V", FormatNumber(scenario.voltage.v0), "",
                  "voltage offset (sine shorthand; also constant, fourier)"});
  rows.push_back({"v1", "V", FormatNumber(scenario.voltage.v1), "",
                  "sine amplitude: v = v0 + v1 sin(omega_v t)"});
  rows.push_back({"omega_v", "rad/s", FormatNumber(scenario.voltage.omega_v), "",
                  "voltage angular frequency (sine, fourier)"});
  rows.push_back({"alpha0", "rad", FormatNumber(scenario.initial.alpha0), "",
                  "initial motor angle (the paper's pi/2)"});
  rows.push_back({"omega0", "rad/s", FormatNumber(scenario.initial.omega0), "",
                  "initial angular speed"});
  rows.push_back({"c0", "A", "v(0)/r", "", "initial armature current"});
  rows.push_back({"t_a", "s", FormatNumber(scenario.t_a), "> 0", "analysis horizon"});

  const std::vector<std::string> headings = {"name", "unit", "default", "bounds",
                                             "description"};
  size_t width[4] = {headings[0].size(), headings[1].size(), headings[2].size(),
                     headings[3].size()};
  for (const Row& r : rows) {
    width[0] = std::max(width[0], r.name.size());
    width[1] = std::max(width[1], r.unit.size());
    width[2] = std::max(width[2], r.fallback.size());
    width[3] = std::max(width[3], r.bounds.size());
  }
  auto line = [&](const std::string& a, const std::string& b,
                  const std::string& c, const std::string& d,
                  const std::string& e) {
    out << std::left << std::setw(static_cast<int>(width[0]) + 2) << a
        << std::setw(static_cast<int>(width[1]) + 2) << b
        << std::setw(static_cast<int>(width[2]) + 2) << c
        << std::setw(static_cast<int>(width[3]) + 2) << d << e << "\n";
  };
  line(headings[0], headings[1], headings[2], headings[3], headings[4]);
  for (const Row& r : rows) line(r.name, r.unit, r.fallback, r.bounds, r.description);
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

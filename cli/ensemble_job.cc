#include "ensemble_job.h"

#include <algorithm>
#include <iomanip>
#include <memory>
#include <sstream>

#include "ensemble_output.h"
#include "errors.h"
#include "executor.h"
#include "job_common.h"
#include "journal.h"
#include "json_libsim.h"
#include "json_uq.h"
#include "output_dir.h"
#include "stickslip/format.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSamplesFile = "samples.jsonl";
// Changes whenever the meaning of a samples.jsonl line changes.
constexpr const char* kSamplesFormat = "stickslip-ensemble-samples-1";

FieldTable<EnsembleOutputOptions> EnsembleOutputTable() {
  using O = EnsembleOutputOptions;
  Field<O> quantiles = Numbers("quantiles", &O::quantiles, "", "the probabilities of the quantiles in result.json");
  quantiles.schema["items"] = Json{{"type", "number"}, {"minimum", 0}, {"maximum", 1}};
  quantiles.read = [read = quantiles.read, k = quantiles.key](JsonObject& o, O* out) {
    read(o, out);
    for (size_t i = 0; i < out->quantiles.size(); ++i) {
      const double q = out->quantiles[i];
      if (!(q >= 0.0 && q <= 1.0)) {
        throw InputError(o.FieldName(k) + "[" + std::to_string(i) + "] = " + FormatNumber(q) +
                         ": must be in [0, 1]");
      }
    }
  };
  return {Bool("plot", &O::plot, "draw the plots"), Bool("episodes", &O::episodes_csv, "write episodes.csv"),
          quantiles};
}

class EnsembleJob : public Job {
 public:
  EnsembleJob(ParseContext context, uq::EnsembleProblem problem, int threads,
              EnsembleOutputOptions output, JobLimits limits)
      : context_(std::move(context)),
        problem_(std::move(problem)),
        threads_(threads),
        output_(std::move(output)),
        limits_(limits) {}

  std::string kind() const override { return "ensemble"; }
  bool ResumesFromStaging() const override { return true; }

  std::string Describe() const override {
    std::ostringstream os;
    const uq::EnsembleDesign& d = problem_.design;
    os << "ensemble of " << d.samples << " samples ("
       << (d.method == uq::SamplingMethod::kQuasiMonteCarlo
               ? std::string("randomised QMC, ") + uq::QmcSequenceName(d.sequence) + ", " +
                     std::to_string(d.replicates) + " replicates"
               : std::string("Monte Carlo"))
       << ", seed " << d.seed << ") over ";
    for (size_t i = 0; i < problem_.parameters.size(); ++i) {
      os << (i ? ", " : "") << problem_.parameters[i].name << " ~ "
         << problem_.parameters[i].distribution.Describe();
    }
    if (problem_.friction_field.active) {
      os << (problem_.parameters.empty() ? "" : ", ") << "a random friction field ("
         << FormatNumber(problem_.friction_field.rate) << " breakpoints/m, mu ~ "
         << problem_.friction_field.mu.Describe() << ")";
    } else if (problem_.parameters.empty()) {
      os << "no random parameter";
    }
    os << "; t_a = " << FormatNumber(problem_.base.t_a) << " s";
    return os.str();
  }

  Json Resolved(const RunContext& ctx) const override {
    Json j = ResolvedBase(kind(), context_.description, problem_.base,
                          /*resolve_defaults=*/false, problem_.solver);
    j["ensemble"] = EnsembleToJson(problem_, Threads(ctx));
    j["output"] = FieldsToJson(EnsembleOutputTable(), output_);
    if (limits_.any()) j["limits"] = LimitsToJson(limits_);
    return j;
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;
  void Serve(const RunContext& ctx) override { ServeJournaled(ctx, Items(ctx)); }
  std::optional<ThreadSetting> OwnThreads() const override {
    return ThreadSetting{"ensemble.threads", threads_};
  }

 private:
  // The resolved job without what cannot change a sample (threads, output,
  // description): the identity of a samples.jsonl file.
  Journal::Identity SamplesIdentity() const {
    Json j = Resolved(RunContext{});
    j.erase("description");
    j.erase("output");
    j.erase("limits");  // a budget does not change a sample
    j["ensemble"].erase("threads");
    j["format"] = kSamplesFormat;
    Journal::Identity id;
    id.format = kSamplesFormat;
    id.fingerprint = Fingerprint(j.dump());
    id.header = Json{{"samples", problem_.design.samples}, {"parameters", InputNames(problem_)}};
    id.items = problem_.design.samples;
    id.noun = "samples";
    return id;
  }
  // The samples as journaled items: payload = the samples.jsonl record.
  JournaledItems Items(const RunContext& ctx) const {
    JournaledItems items{kind(), limits_, {}};
    items.work = [this, &ctx](RunBudget* budget) {
      WorkItems work;
      work.noun = "samples";
      work.items = problem_.design.samples;
      work.threads = Threads(ctx);
      work.label = context_.job_file.string();
      auto problem = std::make_shared<uq::EnsembleProblem>(problem_);
      problem->solver.budget = budget;
      work.compute = [problem](long index, HybridSimulator& simulator) {
        return SampleRecordToJson(uq::RunSample(*problem, index, simulator));
      };
      return work;
    };
    return items;
  }
  Json Result(const EnsembleSummary& s, long resumed, double wall, const RunContext& ctx) const;

  ParseContext context_;
  uq::EnsembleProblem problem_;
  int threads_;
  EnsembleOutputOptions output_;
  JobLimits limits_;
};

RunReport EnsembleJob::Run(const fs::path& staging, const RunContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const long n = problem_.design.samples;
  // A record is reused if it is a whole sample with this problem's inputs.
  auto accept = [&](const Journal::Record& r) {
    uq::SampleRecord rec;
    return SampleRecordFromJson(r.index, r.payload, &rec) &&
           rec.replicate == problem_.Replicate(r.index) &&
           rec.inputs.size() == InputNames(problem_).size();
  };
  const auto [resumed, computed] = RunJournaled(ctx, Items(ctx), staging / kSamplesFile,
                                                SamplesIdentity(), accept, [](long, const Json&) {});
  const EnsembleSummary summary =
      WriteEnsembleOutputs(staging, staging / kSamplesFile, problem_, output_, *ctx.err);
  const double wall = SecondsSince(start);
  WriteTextFile(staging / "result.json", DumpJson(Result(summary, resumed, wall, ctx)));

  RunReport report;
  report.units_total = n;
  report.units_computed = computed;
  report.units_resumed = resumed;
  report.ok = summary.failed == 0;
  std::ostringstream msg;
  if (summary.failed == 0) {
    msg << "ensemble: " << n << " samples";
    if (resumed > 0) msg << " (" << resumed << " resumed)";
    msg << ", mean stick time " << FormatNumber(summary.stick_time_mean, 6) << " +- "
        << FormatNumber(summary.stick_time_half_width, 2) << " s (95%); " << std::fixed
        << std::setprecision(2) << wall << " s";
  } else {
    msg << summary.failed << " of " << n << " ensemble samples failed";
  }
  report.message = msg.str();
  return report;
}

Json EnsembleJob::Result(const EnsembleSummary& s, long resumed, double wall,
                         const RunContext& ctx) const {
  Json r = Json::object();
  r["job"] = kind();
  r["ok"] = s.failed == 0;
  r["message"] = std::to_string(s.samples) + " samples, " + std::to_string(s.failed) + " failed";
  r["samples"] = s.samples;
  r["samples_resumed"] = resumed;
  r["failed_samples"] = s.failed;
  if (!s.failures.empty()) r["failures"] = s.failures;
  r["method"] = uq::SamplingMethodName(problem_.design.method);
  if (problem_.design.method == uq::SamplingMethod::kQuasiMonteCarlo) {
    r["replicates"] = problem_.design.replicates;
  }
  r["parameters"] = InputNames(problem_);
  r["statistics"] = s.statistics;
  r["files"] = s.files;
  r["wall_seconds"] = wall;
  r["scenario"] = Resolved(ctx);
  return r;
}

EnsembleOutputOptions ReadOutput(JsonObject& top) {
  EnsembleOutputOptions out;
  ReadObjectFields(top, "output", EnsembleOutputTable(), &out);
  return out;
}

std::unique_ptr<Job> ParseEnsemble(JsonObject& top, const ParseContext& ctx) {
  Scenario scenario = ReadScenario(top, ctx.job_dir);
  SimulatorOptions options = ReadSolverOptions(top);
  EnsembleOutputOptions output = ReadOutput(top);
  const JobLimits limits = ReadLimits(top);
  std::optional<JsonObject> e = top.ReadObject("ensemble");
  if (!e) {
    top.CheckNoUnknownKeys();  // "ensemle" is a typo, not a missing key
    throw InputError("missing key \"ensemble\" (e.g. \"ensemble\": {\"samples\": 1000, "
                     "\"parameters\": {\"mu\": {\"distribution\": \"uniform\", \"lower\": 0.5, "
                     "\"upper\": 1.5}}})");
  }
  int threads = 0;
  uq::EnsembleProblem problem = ReadEnsemble(*e, scenario, options, &threads);
  top.CheckNoUnknownKeys();
  return std::make_unique<EnsembleJob>(ctx, std::move(problem), threads, std::move(output),
                                       limits);
}

}  // namespace

Json EnsembleOutputSchema() { return SchemaOf(EnsembleOutputTable()); }

JobKind EnsembleJobKind() {
  return {"ensemble", "statistics of the stick time when inputs are random (MC, QMC)",
          ParseEnsemble};
}

}  // namespace stickslip::cli

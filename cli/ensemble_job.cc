#include "job_kinds.h"

#include <algorithm>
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

class EnsembleJob : public JobBase {
 public:
  using JobBase::JobBase;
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
    Json j = ResolvedHead(problem_.base, /*resolve_defaults=*/false, problem_.solver);
    j["ensemble"] = EnsembleToJson(problem_, Threads(ctx));
    j["output"] = FieldsToJson(EnsembleOutputTable(), output_);
    return WithLimits(std::move(j));
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;
  void Serve(const RunContext& ctx) override { ServeJournaled(ctx, Items(ctx)); }
  std::optional<ThreadSetting> OwnThreads() const override {
    return ThreadSetting{"ensemble.threads", threads_};
  }

  // samples.jsonl: one record per finished sample.
  Journal::Identity SamplesIdentity() const {
    return JournalIdentity(
        "ensemble", kSamplesFormat,
        Json{{"samples", problem_.design.samples}, {"parameters", InputNames(problem_)}},
        problem_.design.samples, "samples");
  }
  // The samples as journaled items: payload = the samples.jsonl record.
  JournaledItems Items(const RunContext& ctx) const {
    return {kind(), limits_, [this, &ctx](RunBudget* budget) {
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
            }};
  }
  Json Result(const EnsembleSummary& s, long resumed, double wall, const RunContext& ctx) const;

  uq::EnsembleProblem problem_;
  int threads_{0};
  EnsembleOutputOptions output_;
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

  std::ostringstream msg;
  if (summary.failed == 0) {
    msg << "ensemble: " << n << " samples";
    if (resumed > 0) msg << " (" << resumed << " resumed)";
    msg << ", mean stick time " << FormatNumber(summary.stick_time_mean, 6) << " +- "
        << FormatNumber(summary.stick_time_half_width, 2) << " s (95%); "
        << FixedSeconds(wall);
  } else {
    msg << summary.failed << " of " << n << " ensemble samples failed";
  }
  return {summary.failed == 0, msg.str(), n, computed, resumed};
}

Json EnsembleJob::Result(const EnsembleSummary& s, long resumed, double wall,
                         const RunContext& ctx) const {
  Json r = ResultHead(s.failed == 0, std::to_string(s.samples) + " samples, " +
                                         std::to_string(s.failed) + " failed");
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

std::unique_ptr<Job> ParseEnsemble(JsonObject& top, const ParseContext& ctx) {
  auto job = std::make_unique<EnsembleJob>(ctx);
  const Scenario scenario = ReadScenario(top, ctx.job_dir);
  const SimulatorOptions options = ReadSolverOptions(top);
  ReadObjectFields(top, "output", EnsembleOutputTable(), &job->output_);
  job->limits_ = ReadLimits(top);
  std::optional<JsonObject> e = top.ReadObject("ensemble");
  if (!e) {
    top.CheckNoUnknownKeys();  // "ensemle" is a typo, not a missing key
    throw InputError("missing key \"ensemble\" (e.g. \"ensemble\": {\"samples\": 1000, \"parameters\": {\"mu\": {\"distribution\": \"uniform\", \"lower\": 0.5, \"upper\": 1.5}}})");
  }
  job->problem_ = ReadEnsemble(*e, scenario, options, &job->threads_);
  top.CheckNoUnknownKeys();
  return job;
}

}  // namespace

Json EnsembleOutputSchema() { return SchemaOf(EnsembleOutputTable()); }

JobKind EnsembleJobKind() {
  return {"ensemble", "statistics of the stick time when inputs are random (MC, QMC)",
          ParseEnsemble};
}

}  // namespace stickslip::cli

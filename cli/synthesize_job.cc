#include "job_kinds.h"

#include <sstream>

#include "errors.h"
#include "job_common.h"
#include "json_identify.h"
#include "json_libsim.h"
#include "input_limits.h"
#include "output_dir.h"
#include "stickslip/format.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/synthesize.h"
#include "trace_csv.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRecipeFormat = "stickslip-trace-recipe-1";

class SynthesizeJob : public JobBase {
 public:
  using JobBase::JobBase;
  std::string kind() const override { return "synthesize"; }

  std::string Describe() const override {
    std::ostringstream os;
    os << "synthesize, t_a = " << FormatNumber(scenario_.t_a) << " s at "
       << FormatNumber(synthesis_.sample_rate) << " Hz, "
       << DescribeFriction(scenario_.model) << ", " << DescribeVoltage(scenario_.voltage)
       << ", noise " << FormatNumber(synthesis_.sigma_current) << " A / "
       << FormatNumber(synthesis_.sigma_angle) << " rad, "
       << synthesis_.sensors.counts_per_rev << " counts/rev, seed " << synthesis_.seed;
    return os.str();
  }

  Json Resolved(const RunContext&) const override {
    Json j = ResolvedHead(scenario_, /*resolve_defaults=*/true, options_);
    j["synthesize"] = FieldsToJson(SynthesisTable(), synthesis_);
    return j;
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override {
    const auto start = std::chrono::steady_clock::now();
    // No limits of its own: the watch passes an interrupt on (ctx.stop).
    BudgetWatch watch(JobLimits{}, ctx.stop);
    SimulatorOptions options = options_;
    options.budget = watch.budget();
    const identify::SynthesisResult r = identify::Synthesize(scenario_, options, synthesis_);
    const double wall = SecondsSince(start);
    watch.ThrowIfExhausted("during the simulation");
    Json recipe{{"format", kRecipeFormat},
                {"made_by", "stickslip synthesize job"},
                {"file", "trace.csv"},
                {"samples", r.trace.size()}};
    recipe["noise"] = Json{
        {"generator",
         "std::mt19937_64(seed), top 53 bits -> u in (0, 1], Box-Muller z = sqrt(-2 ln u1) (cos, sin)(2 pi u2) (stickslip::identify::NormalGenerator)"},
        {"draw_order", "current_0, angle_0, current_1, angle_1, ... (a channel with sigma 0 draws nothing)"},
        {"quantisation",
         synthesis_.sensors.counts_per_rev > 0
             ? std::string("angle = q ") + identify::QuantizerName(synthesis_.sensors.quantizer) +
                   "((alpha + noise) / q), q = 2 pi / counts_per_rev"
             : std::string("angle = alpha + noise (no encoder)")}};
    recipe["job"] = Resolved(ctx);

    Json j = ResultHead(r.ok, r.message);
    j.update(Json{{"samples", r.trace.size()},
                  {"stick_time", r.simulation.stick_time},
                  {"stick_episodes", r.simulation.stick_episodes.size()},
                  {"files", {{"trace", "trace.csv"}, {"recipe", "trace.json"}}},
                  {"wall_seconds", wall},
                  {"scenario", Resolved(ctx)}});
    if (r.ok) {
      WriteTextFile(staging / "trace.csv", TraceToCsv(r.trace));
      WriteTextFile(staging / "trace.json", DumpJson(recipe));
    }
    WriteTextFile(staging / "result.json", DumpJson(j));
    return {r.ok,
            r.ok ? "synthesize: " + r.message + " in trace.csv (recipe trace.json); " +
                       FixedSeconds(wall)
                 : "synthesize failed: " + r.message,
            1, 1};
  }

  Scenario scenario_;
  SimulatorOptions options_;
  identify::SynthesisOptions synthesis_;
};

std::unique_ptr<Job> ParseSynthesize(JsonObject& top, const ParseContext& ctx) {
  auto job = std::make_unique<SynthesizeJob>(ctx);
  const Scenario& scenario = job->scenario_ = ReadScenario(top, ctx.job_dir);
  job->options_ = ReadSolverOptions(top);
  const identify::SynthesisOptions& synthesis = job->synthesis_;
  ReadObjectFields(top, "synthesize", SynthesisTable(), &job->synthesis_);
  top.CheckNoUnknownKeys();
  Validate(synthesis, "synthesize.");
  if (!(scenario.t_a * synthesis.sample_rate <= kMaxOutputRows)) {
    throw InputError("synthesize.sample_rate = " + FormatNumber(synthesis.sample_rate) +
                     ": more than " + FormatNumber(kMaxOutputRows) + " samples for t_a = " +
                     FormatNumber(scenario.t_a) + " s");
  }
  if (!(synthesis.record_start < scenario.t_a)) {
    throw InputError("synthesize.record_start = " + FormatNumber(synthesis.record_start) +
                     ": must be before t_a = " + FormatNumber(scenario.t_a) + " s");
  }
  return job;
}

}  // namespace

JobKind SynthesizeJobKind() {
  return {"synthesize", "a trace as the rig records it: simulation, noise, encoder",
          ParseSynthesize};
}

}  // namespace stickslip::cli

#include "json_uq.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>

#include "errors.h"
#include "input_limits.h"
#include "stickslip/format.h"
#include "suggest.h"

namespace stickslip::cli {

namespace {

// The keys of each kind, in the order they are written.
std::vector<std::string> KindKeys(uq::DistributionKind kind) {
  switch (kind) {
    case uq::DistributionKind::kUniform: return {"lower", "upper"};
    case uq::DistributionKind::kNormal: return {"mean", "sd"};
    case uq::DistributionKind::kLognormal: return {"median", "sigma_log"};
    case uq::DistributionKind::kGamma: return {"mean", "cv"};
    case uq::DistributionKind::kTruncatedNormal: return {"mean", "sd", "lower", "upper"};
  }
  return {};
}

double* Field(uq::Distribution* d, const std::string& key) {
  if (key == "lower") return &d->lower;
  if (key == "upper") return &d->upper;
  if (key == "mean") return &d->mean;
  if (key == "sd") return &d->sd;
  if (key == "median") return &d->median;
  if (key == "sigma_log") return &d->sigma_log;
  return &d->cv;
}

const std::vector<uq::DistributionKind>& AllKinds() {
  static const std::vector<uq::DistributionKind> kinds = {
      uq::DistributionKind::kUniform, uq::DistributionKind::kNormal,
      uq::DistributionKind::kLognormal, uq::DistributionKind::kGamma,
      uq::DistributionKind::kTruncatedNormal};
  return kinds;
}

// Every value `d` can draw must be a supported number (input_limits.h), as
// the job's own numbers must. Refused here, before anything runs, for every
// kind rather than failing the samples that draw such a value: a draw is
// Quantile(u), monotone in u, so the extreme draws bound every magnitude
// from above and the draws nearest 0 (for lognormal and gamma, positive,
// the lowest draw; for uniform, normal and truncated normal across 0, the
// two either side of it) from below. Whether a job can draw an unsupported
// value is a property of the job, not luck of its seed.
void CheckDrawsSupported(const uq::Distribution& d, const std::string& where) {
  const std::string rule =
      ": outside the supported range of numbers (" + std::string(kMagnitudeRule) + ")";
  for (auto [u, bound] : std::initializer_list<std::pair<double, const char*>>{
           {uq::kSmallestU, " down to "}, {uq::kLargestU, " up to "}}) {
    const double x = d.Quantile(u);
    if (!(std::fabs(x) <= kMaxMagnitude)) {
      throw InputError(where + ": " + d.Describe() + " draws values" + bound + FormatNumber(x) +
                       rule);
    }
  }
  for (double x : {d.LargestNegativeDraw(), d.SmallestPositiveDraw()}) {
    if (!std::isnan(x) && !InSupportedMagnitude(x)) {
      throw InputError(where + ": " + d.Describe() + " draws values as near 0 as " +
                       FormatNumber(x) + rule);
    }
  }
}

// "friction_field": {"rate": .., "mu": {..}, "mu_static": {..}, "x_range": [lo, hi]}.
uq::RandomFrictionField ReadRandomField(JsonObject& o) {
  uq::RandomFrictionField f;
  f.active = true;
  for (const char* key : {"mu", "mu_static", "x_range"}) o.Has(key);
  if (!o.ReadNumber("rate", &f.rate)) {
    o.CheckNoUnknownKeys();
    throw InputError("field \"" + o.FieldName("rate") +
                     "\" is required (breakpoints per metre of rail, e.g. 100)");
  }
  std::optional<JsonObject> mu = o.ReadObject("mu");
  if (!mu) {
    throw InputError("field \"" + o.FieldName("mu") +
                     "\" is required (the distribution of each segment's mu)");
  }
  f.mu = ReadDistribution(*mu);
  if (std::optional<JsonObject> ms = o.ReadObject("mu_static")) {
    f.has_mu_static = true;
    f.mu_static = ReadDistribution(*ms);
  }
  std::vector<double> range;
  if (o.ReadNumberArray("x_range", &range)) {
    if (range.size() != 2) {
      throw InputError(o.FieldName("x_range") + " has " + std::to_string(range.size()) +
                       " values: must be [from, to] [m]");
    }
    f.from = range[0];
    f.to = range[1];
  }
  o.CheckNoUnknownKeys();
  return f;
}

Json RandomFieldToJson(const uq::RandomFrictionField& f) {
  Json j = Json{{"rate", f.rate}, {"mu", DistributionToJson(f.mu)}};
  if (f.has_mu_static) j["mu_static"] = DistributionToJson(f.mu_static);
  if (!std::isnan(f.from)) j["x_range"] = Json::array({f.from, f.to});
  return j;
}

}  // namespace

Json DistributionSchema() {
  Json kinds = Json::array();
  for (uq::DistributionKind k : AllKinds()) {
    Json props{{"distribution", Json{{"const", uq::DistributionKindName(k)}}}};
    for (const std::string& key : KindKeys(k)) props[key] = Json{{"type", "number"}};
    std::vector<std::string> required = KindKeys(k);
    required.insert(required.begin(), "distribution");
    kinds.push_back(Json{{"type", "object"}, {"properties", props}, {"required", required},
                         {"additionalProperties", false}});
  }
  return Json{{"oneOf", kinds}};
}

uq::Distribution ReadDistribution(JsonObject& o) {
  std::vector<std::string> names;
  for (uq::DistributionKind k : AllKinds()) names.push_back(uq::DistributionKindName(k));
  uq::Distribution d;
  std::string name;
  if (!o.ReadChoice("distribution", names, &name)) {
    throw InputError("field \"" + o.FieldName("distribution") + "\" is required (one of " +
                     QuotedList(names) + ")");
  }
  uq::ParseDistributionKind(name, &d.kind);
  for (const std::string& key : KindKeys(d.kind)) {
    if (!o.ReadNumber(key, Field(&d, key))) {
      o.CheckNoUnknownKeys();  // a misspelt key is reported as such
      throw InputError("field \"" + o.FieldName(key) + "\" is required for a " + name +
                       " distribution (its keys: " + QuotedList(KindKeys(d.kind)) + ")");
    }
  }
  o.CheckNoUnknownKeys();
  std::string error;
  if (!d.IsValid(&error)) throw InputError(o.path() + "." + error);
  CheckDrawsSupported(d, o.path());
  return d;
}

Json DistributionToJson(const uq::Distribution& d) {
  uq::Distribution copy = d;
  Json j = Json{{"distribution", uq::DistributionKindName(d.kind)}};
  for (const std::string& key : KindKeys(d.kind)) j[key] = *Field(&copy, key);
  return j;
}

uq::EnsembleProblem ReadEnsemble(JsonObject& e, const Scenario& base,
                                 const SimulatorOptions& solver, int* threads) {
  uq::EnsembleProblem p;
  p.base = base;
  p.solver = solver;
  uq::EnsembleDesign& d = p.design;
  for (const char* key :
       {"seed", "method", "sequence", "replicates", "threads", "parameters", "friction_field"}) {
    e.Has(key);
  }
  if (!e.ReadInteger("samples", &d.samples, 1, kMaxEnsembleSamples)) {
    e.CheckNoUnknownKeys();
    throw InputError("field \"" + e.FieldName("samples") +
                     "\" is required (the number of simulations, e.g. 10000)");
  }
  long seed = 1;
  e.ReadInteger("seed", &seed, 0, 9007199254740992L);  // integers JSON holds exactly
  d.seed = static_cast<std::uint64_t>(seed);
  std::string method = "mc";
  e.ReadChoice("method", {"mc", "qmc"}, &method);
  uq::ParseSamplingMethod(method, &d.method);
  const bool qmc = d.method == uq::SamplingMethod::kQuasiMonteCarlo;
  std::string sequence = "sobol";
  if (e.ReadChoice("sequence", {"sobol", "halton"}, &sequence) && !qmc) {
    throw InputError(e.FieldName("sequence") + " = \"" + sequence +
                     "\": only for \"method\": \"qmc\"");
  }
  uq::ParseQmcSequence(sequence, &d.sequence);
  long replicates = qmc ? 16 : 1;
  if (e.ReadInteger("replicates", &replicates, 1, 100000) && !qmc) {
    throw InputError(e.FieldName("replicates") + " = " + std::to_string(replicates) +
                     ": only for \"method\": \"qmc\" (Monte Carlo error bars need no replicates)");
  }
  d.replicates = static_cast<int>(replicates);
  long t = 0;
  if (e.ReadInteger("threads", &t, 0, 4096)) *threads = static_cast<int>(t);
  const std::vector<std::string> names = base.ScalarNames();
  if (std::optional<JsonObject> params = e.ReadObject("parameters")) {
    for (const std::string& name : params->Keys()) {
      if (std::find(names.begin(), names.end(), name) == names.end()) {
        throw InputError(params->FieldName(name) + ": \"" + name +
                         "\" is not a scalar parameter of this scenario" +
                         SuggestionSuffix(name, names));
      }
      std::optional<JsonObject> o = params->ReadObject(name);
      p.parameters.push_back({name, ReadDistribution(*o)});
    }
  }
  if (std::optional<JsonObject> f = e.ReadObject("friction_field")) {
    p.friction_field = ReadRandomField(*f);
  }
  e.CheckNoUnknownKeys();
  std::string error;
  if (!p.IsValid(&error)) throw InputError(e.path() + "." + error);
  return p;
}

Json EnsembleToJson(const uq::EnsembleProblem& p, int threads) {
  const uq::EnsembleDesign& d = p.design;
  Json j = Json::object();
  j["samples"] = d.samples;
  j["seed"] = d.seed;
  j["method"] = uq::SamplingMethodName(d.method);
  if (d.method == uq::SamplingMethod::kQuasiMonteCarlo) {
    j["sequence"] = uq::QmcSequenceName(d.sequence);
    j["replicates"] = d.replicates;
  }
  j["threads"] = threads;
  Json params = Json::object();
  for (const uq::RandomParameter& r : p.parameters) params[r.name] = DistributionToJson(r.distribution);
  j["parameters"] = std::move(params);
  if (p.friction_field.active) j["friction_field"] = RandomFieldToJson(p.friction_field);
  return j;
}

Json SampleRecordToJson(const uq::SampleRecord& r) {
  Json episodes = Json::array();
  for (const uq::EpisodeRecord& e : r.episode_list) {
    episodes.push_back(Json::array({e.start, e.end, e.position}));
  }
  return Json{{"replicate", r.replicate},
              {"inputs", r.inputs},
              {"ok", r.ok},
              {"message", r.message},
              {"stick_time", NumberOrNull(r.stick_time)},
              {"episodes", r.episodes},
              {"reversals", r.reversals},
              {"steps", r.steps},
              {"stick_episodes", std::move(episodes)}};
}

bool SampleRecordFromJson(long index, const Json& j, uq::SampleRecord* r) {
  if (!j.is_object()) return false;
  try {
    uq::SampleRecord q;
    q.index = index;
    q.replicate = j.at("replicate").get<int>();
    q.inputs = j.at("inputs").get<std::vector<double>>();
    q.ok = j.at("ok").get<bool>();
    q.message = j.at("message").get<std::string>();
    q.stick_time = NumberOrNaN(j.at("stick_time"));
    q.episodes = j.at("episodes").get<int>();
    q.reversals = j.at("reversals").get<int>();
    q.steps = j.at("steps").get<long>();
    for (const Json& e : j.at("stick_episodes")) {
      if (!e.is_array() || e.size() != 3) return false;
      q.episode_list.push_back({e[0].get<double>(), e[1].get<double>(), e[2].get<double>()});
    }
    if (static_cast<int>(q.episode_list.size()) != q.episodes) return false;
    *r = std::move(q);
    return true;
  } catch (const Json::exception&) {
    return false;
  }
}

Json OutputSummaryToJson(const OutputSummary& s) {
  const uq::RunningMoments& m = s.moments;
  Json j = Json::object();
  j["count"] = m.count();
  if (m.count() == 0) return j;
  j["mean"] = m.mean();
  j["std"] = m.sd();
  if (s.has_interval) {
    j["mean_ci95"] = std::isnan(s.interval.half_width)
                         ? Json(nullptr)
                         : Json::array({s.interval.low(), s.interval.high()});
  }
  Json q = Json::object();
  for (size_t i = 0; i < s.probabilities.size() && i < s.quantiles.size(); ++i) {
    q[FormatNumber(s.probabilities[i])] = s.quantiles[i];
  }
  j["quantiles"] = std::move(q);
  j["p_zero"] = static_cast<double>(m.zeros()) / static_cast<double>(m.count());
  j["min"] = m.min();
  j["max"] = m.max();
  return j;
}

}  // namespace stickslip::cli

#include "json_uq.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <map>
#include <utility>

#include "errors.h"
#include "fields.h"
#include "input_limits.h"
#include "stickslip/format.h"
#include "suggest.h"

namespace stickslip::cli {

namespace {

// Each kind of distribution with its keys, in the order they are written,
// and their members; the kinds in DistributionKind order, which is the
// order of the schema's "oneOf" and of the names listed in messages.
using KindKeys = std::vector<std::pair<std::string, double uq::Distribution::*>>;
const std::map<uq::DistributionKind, KindKeys>& Kinds() {
  using D = uq::Distribution;
  using K = uq::DistributionKind;
  static const std::map<K, KindKeys> kinds = {
      {K::kUniform, {{"lower", &D::lower}, {"upper", &D::upper}}},
      {K::kNormal, {{"mean", &D::mean}, {"sd", &D::sd}}},
      {K::kLognormal, {{"median", &D::median}, {"sigma_log", &D::sigma_log}}},
      {K::kGamma, {{"mean", &D::mean}, {"cv", &D::cv}}},
      {K::kTruncatedNormal,
       {{"mean", &D::mean}, {"sd", &D::sd}, {"lower", &D::lower}, {"upper", &D::upper}}}};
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

// The JSON Schema of a distribution object: one branch per kind.
Json DistributionSchema() {
  Json kinds = Json::array();
  for (const auto& [kind, keys] : Kinds()) {
    Json props{{"distribution", Json{{"const", uq::DistributionKindName(kind)}}}};
    std::vector<std::string> required = {"distribution"};
    for (const auto& key : keys) {
      props[key.first] = Json{{"type", "number"}};
      required.push_back(key.first);
    }
    kinds.push_back(Json{{"type", "object"}, {"properties", props}, {"required", required},
                         {"additionalProperties", false}});
  }
  return Json{{"oneOf", kinds}};
}

// One distribution object: "distribution" and the keys of its kind.
uq::Distribution ReadDistribution(JsonObject& o) {
  std::vector<std::string> names;
  for (const auto& kind : Kinds()) names.push_back(uq::DistributionKindName(kind.first));
  uq::Distribution d;
  std::string name;
  if (!o.ReadChoice("distribution", names, &name)) {
    throw InputError("field \"" + o.FieldName("distribution") + "\" is required (one of " +
                     QuotedList(names) + ")");
  }
  uq::ParseDistributionKind(name, &d.kind);
  for (const auto& [key, m] : Kinds().at(d.kind)) {
    if (!o.ReadNumber(key, &(d.*m))) {
      o.CheckNoUnknownKeys();  // a misspelt key is reported as such
      std::vector<std::string> keys;
      for (const auto& k : Kinds().at(d.kind)) keys.push_back(k.first);
      throw InputError("field \"" + o.FieldName(key) + "\" is required for a " + name +
                       " distribution (its keys: " + QuotedList(keys) + ")");
    }
  }
  o.CheckNoUnknownKeys();
  Validate(d, o.path() + ".");
  CheckDrawsSupported(d, o.path());
  return d;
}

Json DistributionToJson(const uq::Distribution& d) {
  Json j = Json{{"distribution", uq::DistributionKindName(d.kind)}};
  for (const auto& [key, m] : Kinds().at(d.kind)) j[key] = d.*m;
  return j;
}

FieldTable<uq::RandomFrictionField> RandomFieldTable() {
  using F = uq::RandomFrictionField;
  const std::string x_range = "x_range";
  return {Required(Number("rate", &F::rate, "1/m", Ge(0), "breakpoints per metre of rail; 0: one segment"),
                   "breakpoints per metre of rail, e.g. 100"),
          Required(Nested<F>("mu", DistributionSchema(), "the distribution of each segment's kinetic coefficient",
                             [](JsonObject& o, F* f) { f->mu = ReadDistribution(o); },
                             [](const F& f) { return DistributionToJson(f.mu); }),
                   "the distribution of each segment's mu"),
          Nested<F>("mu_static", DistributionSchema(),
                    "the distribution of each segment's static coefficient (default: its mu)",
                    [](JsonObject& o, F* f) {
                      f->has_mu_static = true;
                      f->mu_static = ReadDistribution(o);
                    },
                    [](const F& f) { return f.has_mu_static ? DistributionToJson(f.mu_static) : Json(); }),
          Custom<F>(x_range,
                    Json{{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2}},
                    "the span [from, to] of the breakpoints [m], inside [-d, d] (default: the whole rail)",
                    [x_range](JsonObject& o, F* f) {
                      std::vector<double> range;
                      if (!o.ReadNumberArray(x_range, &range)) return;
                      if (range.size() != 2) {
                        throw InputError(o.FieldName(x_range) + " has " + std::to_string(range.size()) +
                                         " values: must be [from, to] [m]");
                      }
                      f->from = range[0];
                      f->to = range[1];
                    },
                    [x_range](const F& f, Json* j) {
                      if (!std::isnan(f.from)) (*j)[x_range] = Json::array({f.from, f.to});
                    })};
}

// The keys of an "ensemble" object: the problem and the threads.
struct EnsembleKeys : uq::EnsembleProblem {
  int threads{0};
};

bool IsQmc(const EnsembleKeys& k) { return k.design.method == uq::SamplingMethod::kQuasiMonteCarlo; }

// The key `f` of qmc only: written under qmc only, refused under mc
// ("<key> = <value>: only for "method": "qmc"<why>").
Field<EnsembleKeys> QmcOnly(Field<EnsembleKeys> f, const std::string& why) {
  f.read = [f, why](JsonObject& o, EnsembleKeys* k) {
    f.read(o, k);
    if (o.Get(f.key) == nullptr || IsQmc(*k)) return;
    Json j = Json::object();
    f.write(*k, &j);
    throw InputError(o.FieldName(f.key) + " = " + j[f.key].dump() + ": only for \"method\": \"qmc\"" + why);
  };
  f.write = [write = f.write](const EnsembleKeys& k, Json* j) {
    if (IsQmc(k)) write(k, j);
  };
  return f;
}

FieldTable<EnsembleKeys> EnsembleTable() {
  using K = EnsembleKeys;
  using D = uq::EnsembleDesign;
  auto design = [](Field<D> f) { return Lift<K, D>(&K::design, std::move(f)); };
  Field<K> replicates = QmcOnly(
      design(Integer("replicates", &D::replicates, 1, 100000,
                     "qmc only: R independently randomised replicates, N a multiple of R (default 16)")),
      " (Monte Carlo error bars need no replicates)");
  replicates.read = [read = replicates.read](JsonObject& o, K* k) {
    k->design.replicates = IsQmc(*k) ? 16 : 1;
    read(o, k);
  };
  replicates.no_schema_default = true;
  return {Required(design(Integer("samples", &D::samples, 1, kMaxEnsembleSamples, "N: samples 0 … N − 1")),
                   "the number of simulations, e.g. 10000"),
          design(Integer("seed", &D::seed, 0, 9007199254740992L,  // integers JSON holds exactly
                         "the same seed gives every sample the same inputs")),
          design(Choice("method", &D::method, {uq::SamplingMethod::kMonteCarlo, uq::SamplingMethod::kQuasiMonteCarlo},
                        uq::SamplingMethodName, "plain Monte Carlo, or randomised quasi-Monte Carlo")),
          QmcOnly(design(Choice("sequence", &D::sequence, {uq::QmcSequence::kSobol, uq::QmcSequence::kHalton},
                                uq::QmcSequenceName, "qmc only: Sobol' or Halton points, randomised per replicate (default \"sobol\")")),
                  ""),
          replicates,
          Integer("threads", &K::threads, 0, 4096, "worker threads, 0 = all cores (`--threads` overrides)"),
          Nested<K>("parameters", Json{{"type", "object"}, {"additionalProperties", DistributionSchema()}},
                    "the random inputs: scalar name -> distribution",
                    [](JsonObject& params, K* k) {
                      const std::vector<std::string> names = k->base.ScalarNames();
                      for (const std::string& name : params.Keys()) {
                        if (std::find(names.begin(), names.end(), name) == names.end()) {
                          throw InputError(params.FieldName(name) + ": \"" + name +
                                           "\" is not a scalar parameter of this scenario" +
                                           SuggestionSuffix(name, names));
                        }
                        std::optional<JsonObject> o = params.ReadObject(name);
                        k->parameters.push_back({name, ReadDistribution(*o)});
                      }
                    },
                    [](const K& k) {
                      Json params = Json::object();
                      for (const uq::RandomParameter& r : k.parameters) {
                        params[r.name] = DistributionToJson(r.distribution);
                      }
                      return params;
                    }),
          Nested<K>("friction_field", SchemaOf(RandomFieldTable()),
                    "a random friction field: segments between random breakpoints, each with random coefficients",
                    [](JsonObject& o, K* k) {
                      k->friction_field.active = true;
                      ReadFields(o, RandomFieldTable(), &k->friction_field);
                    },
                    [](const K& k) {
                      return k.friction_field.active ? FieldsToJson(RandomFieldTable(), k.friction_field)
                                                     : Json();
                    })};
}

}  // namespace

uq::EnsembleProblem ReadEnsemble(JsonObject& e, const Scenario& base,
                                 const SimulatorOptions& solver, int* threads) {
  EnsembleKeys k;
  k.base = base;
  k.solver = solver;
  ReadFields(e, EnsembleTable(), &k);
  e.CheckNoUnknownKeys();
  Validate(k, e.path() + ".");
  *threads = k.threads;
  return std::move(k);
}

Json EnsembleToJson(const uq::EnsembleProblem& p, int threads) {
  return FieldsToJson(EnsembleTable(), EnsembleKeys{p, threads});
}

Json EnsembleSchema() { return SchemaOf(EnsembleTable()); }

Json SampleRecordToJson(const uq::SampleRecord& r) {
  Json episodes = Json::array();
  for (const uq::EpisodeRecord& e : r.episode_list) {
    episodes.push_back(Json::array({e.start, e.end, e.position}));
  }
  const uq::SampleRecord& x = r;
  return Json{STICKSLIP_MEMBERS(replicate, inputs, ok, message) {"stick_time", NumberOrNull(x.stick_time)},
              STICKSLIP_MEMBERS(episodes, reversals, steps) {"stick_episodes", std::move(episodes)}};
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

}  // namespace stickslip::cli

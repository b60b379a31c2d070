#include "stickslip/uq/ensemble.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <set>

#include "stickslip/format.h"
#include "stickslip/uq/random_stream.h"

namespace stickslip::uq {

namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// Whether scalar `name` is a friction coefficient a field replaces: mu,
// mu_static, or a base field's mu_K, mu_static_K.
bool ReplacedByField(const std::string& name) {
  for (const char* prefix : {"mu_static", "mu"}) {
    const std::string p = prefix;
    if (name == p) return true;
    if (name.rfind(p + "_", 0) == 0 && name.size() > p.size() + 1 &&
        name.find_first_not_of("0123456789", p.size() + 1) == std::string::npos) {
      return true;
    }
  }
  return false;
}

// A draw of `p` at its extremes must be a valid scenario.
bool CheckRange(const Scenario& base, const RandomParameter& p, std::string* error) {
  for (double u : {kSmallestU, kLargestU}) {
    const double x = p.distribution.Quantile(u);
    Scenario s = base;
    std::string why;
    if (!std::isfinite(x) || !s.Set(p.name, x) || !s.IsValid(&why)) {
      return Fail(error, "parameters." + p.name + ": " + p.distribution.Describe() +
                             " draws values down to " +
                             FormatNumber(p.distribution.Quantile(kSmallestU)) + " and up to " +
                             FormatNumber(p.distribution.Quantile(kLargestU)) + ", and " +
                             (why.empty() ? p.name + " = " + FormatNumber(x) + " is rejected"
                                          : why));
    }
  }
  return true;
}

}  // namespace

const char* SamplingMethodName(SamplingMethod m) {
  return m == SamplingMethod::kMonteCarlo ? "mc" : "qmc";
}

bool ParseSamplingMethod(const std::string& name, SamplingMethod* m) {
  if (name == "mc") {
    *m = SamplingMethod::kMonteCarlo;
  } else if (name == "qmc") {
    *m = SamplingMethod::kQuasiMonteCarlo;
  } else {
    return false;
  }
  return true;
}

bool EnsembleProblem::IsValid(std::string* error) const {
  if (!base.IsValid(error) || !solver.IsValid(error)) return false;
  const EnsembleDesign& d = design;
  if (d.samples < 1) {
    return Fail(error, "samples = " + std::to_string(d.samples) + ": must be >= 1");
  }
  if (d.method == SamplingMethod::kQuasiMonteCarlo) {
    if (d.replicates < 2) {
      return Fail(error, "replicates = " + std::to_string(d.replicates) +
                             ": must be >= 2 (the error bar is the spread of the replicates)");
    }
    if (d.samples % d.replicates != 0) {
      return Fail(error, "samples = " + std::to_string(d.samples) +
                             ": must be a multiple of replicates = " +
                             std::to_string(d.replicates));
    }
    if (static_cast<int>(parameters.size()) > MaxQmcDimension(d.sequence)) {
      return Fail(error, "parameters: " + std::to_string(parameters.size()) +
                             " random parameters, more than the " +
                             std::to_string(MaxQmcDimension(d.sequence)) + " dimensions of " +
                             QmcSequenceName(d.sequence));
    }
  } else if (d.replicates != 1) {
    return Fail(error, "replicates = " + std::to_string(d.replicates) +
                           ": only for method qmc (a Monte Carlo ensemble has 1)");
  }
  const std::vector<std::string> names = base.ScalarNames();
  std::set<std::string> seen;
  double d_min = base.model.d;
  for (const RandomParameter& p : parameters) {
    if (std::find(names.begin(), names.end(), p.name) == names.end()) {
      return Fail(error, "parameters." + p.name + ": not a scalar parameter of this scenario");
    }
    if (friction_field.active && ReplacedByField(p.name)) {
      return Fail(error, "parameters." + p.name +
                             ": the random friction_field draws the friction coefficients");
    }
    if (p.name == "d") d_min = std::min(d_min, p.distribution.Quantile(kSmallestU));
    if (!seen.insert(p.name).second) {
      return Fail(error, "parameters." + p.name + ": listed twice");
    }
    std::string why;
    if (!p.distribution.IsValid(&why)) return Fail(error, "parameters." + p.name + "." + why);
    if (!CheckRange(base, p, error)) return false;
  }
  std::string why;
  if (friction_field.active && !friction_field.IsValid(d_min, &why)) {
    return Fail(error, "friction_field." + why);
  }
  return true;
}

std::vector<std::string> InputNames(const EnsembleProblem& problem) {
  std::vector<std::string> names;
  for (const RandomParameter& p : problem.parameters) names.push_back(p.name);
  if (problem.friction_field.active) {
    names.push_back("friction_field.breakpoints");
    names.push_back("friction_field.mu_mean");
  }
  return names;
}

int EnsembleProblem::Replicate(long index) const {
  return design.method == SamplingMethod::kQuasiMonteCarlo
             ? static_cast<int>(index % design.replicates)
             : 0;
}

Scenario SampleScenario(const EnsembleProblem& problem, long index,
                        std::vector<double>* values) {
  const EnsembleDesign& d = problem.design;
  const int dims = static_cast<int>(problem.parameters.size());
  std::vector<double> u(static_cast<size_t>(dims));
  if (d.method == SamplingMethod::kQuasiMonteCarlo) {
    const RandomizedQmc qmc(d.sequence, dims, d.seed,
                            static_cast<std::uint64_t>(problem.Replicate(index)));
    u = qmc.Point(static_cast<std::uint64_t>(index / d.replicates));
  } else {
    CounterStream stream(d.seed, static_cast<std::uint64_t>(index), kInputStream);
    for (double& x : u) x = stream.NextUniform();
  }
  Scenario s = problem.base;
  values->assign(u.size(), 0.0);
  for (size_t j = 0; j < u.size(); ++j) {
    (*values)[j] = problem.parameters[j].distribution.Quantile(u[j]);
    s.Set(problem.parameters[j].name, (*values)[j]);
  }
  if (problem.friction_field.active) {
    s.model.friction_field =
        problem.friction_field.Draw(d.seed, static_cast<std::uint64_t>(index), s.model.d);
    values->push_back(static_cast<double>(s.model.friction_field.x.size()));
    values->push_back(MeanKinetic(s.model.friction_field, s.model.d));
  }
  return s;
}

SampleRecord RunSample(const EnsembleProblem& problem, long index, HybridSimulator& simulator) {
  SampleRecord rec;
  rec.index = index;
  rec.replicate = problem.Replicate(index);
  const Scenario s = SampleScenario(problem, index, &rec.inputs);
  const SimulationResult r = simulator.Run(s, problem.solver, RecordOptions::None());
  rec.ok = r.ok;
  rec.message = r.message;
  rec.stick_time = r.stick_time;
  rec.episodes = static_cast<int>(r.stick_episodes.size());
  rec.reversals = static_cast<int>(r.reversal_times.size());
  rec.steps = r.stats.steps;
  rec.episode_list.reserve(r.stick_episodes.size());
  for (const StickEpisode& e : r.stick_episodes) {
    rec.episode_list.push_back({e.start, e.end, s.model.d * std::cos(e.alpha)});
  }
  return rec;
}

void RunSamples(const EnsembleProblem& problem, long begin, long end,
                const std::function<bool(long)>& skip, SimulatorPool& pool,
                const std::function<void(const SampleRecord&)>& on_record,
                const std::atomic<bool>* cancel) {
  std::mutex record_mutex;
  pool.ForEach(end - begin, [&](long i, HybridSimulator& simulator) {
    const long index = begin + i;
    if ((cancel != nullptr && cancel->load()) || (skip && skip(index))) return;
    const SampleRecord rec = RunSample(problem, index, simulator);
    std::lock_guard<std::mutex> lock(record_mutex);
    on_record(rec);
  });
}

}  // namespace stickslip::uq

// Model comparison (compare.h).
#include "stickslip/identify/compare.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "adequacy.h"
#include "stickslip/format.h"

namespace stickslip::identify {

bool IsCandidateTerm(const std::string& term) {
  if (FindParameterInfo(term) != nullptr) return true;  // also a friction field's mu_K
  const std::vector<std::string>& s = SensorParameterNames();
  return std::find(s.begin(), s.end(), term) != s.end() || term == "alpha0" ||
         term == "omega0" || term == "c0";
}

namespace {

// Gaussian log-likelihood (compare.h) and the effective samples.
double LogLikelihood(const FitReport& r, double* samples) {
  double ll = 0.0;
  *samples = 0.0;
  for (const ChannelFit& ch : r.channels) {
    *samples += ch.effective_samples;
    if (ch.sigma_estimated) {
      ll -= 0.5 * ch.effective_samples * std::log(std::max(ch.rmse * ch.rmse, 1e-300));
    } else {
      ll -= 0.5 * ch.chi2;
    }
  }
  return ll;
}

std::set<std::string> FittedNames(const FitReport& r) {
  std::set<std::string> names;
  for (const ParameterEstimate& p : r.parameters) names.insert(p.name);
  return names;
}

std::string Problem(const std::vector<Candidate>& candidates) {
  if (candidates.empty()) return "no candidate models";
  std::set<std::string> seen;
  for (const Candidate& c : candidates) {
    if (c.name.empty()) return "a candidate model has no name";
    if (!seen.insert(c.name).second) return "candidate " + c.name + " is listed twice";
    for (const std::vector<std::string>* terms : {&c.add, &c.remove}) {
      for (const std::string& t : *terms) {
        if (!IsCandidateTerm(t)) {
          return "candidate " + c.name + ": \"" + t + "\" is not a term of the model " +
                 "(terms: the model parameters, current_offset, current_gain, " +
                 "angle_offset, delay, alpha0, omega0, c0)";
        }
      }
    }
  }
  return "";
}

void LikelihoodRatios(Comparison* out) {
  const int n = static_cast<int>(out->candidates.size());
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const CandidateResult& s = out->candidates[static_cast<size_t>(a)];
      const CandidateResult& r = out->candidates[static_cast<size_t>(b)];
      if (a == b || !s.report.ok || !r.report.ok || r.parameters <= s.parameters) continue;
      const std::set<std::string> small = FittedNames(s.report), big = FittedNames(r.report);
      if (!std::includes(big.begin(), big.end(), small.begin(), small.end())) continue;
      LikelihoodRatio t;
      t.simpler = a, t.richer = b;
      t.statistic = 2.0 * (r.log_likelihood - s.log_likelihood);
      t.dof = r.parameters - s.parameters;
      t.p_value = internal::ChiSquareTail(t.statistic, t.dof);
      out->tests.push_back(t);
    }
  }
}

std::string Reason(const Comparison& c) {
  const CandidateResult& best = c.candidates[static_cast<size_t>(c.chosen)];
  double next = std::numeric_limits<double>::infinity();
  std::string next_name;
  for (const CandidateResult& x : c.candidates) {
    if (&x != &best && x.report.ok && x.bic < next) next = x.bic, next_name = x.candidate.name;
  }
  std::string s = best.candidate.name + " has the lowest BIC (" + FormatNumber(best.bic, 7) + ")";
  if (!next_name.empty()) {
    s += ", " + FormatNumber(next - best.bic, 4) + " below " + next_name;
  }
  for (const LikelihoodRatio& t : c.tests) {
    const bool chosen_richer = t.richer == c.chosen;
    if (!chosen_richer && t.simpler != c.chosen) continue;
    const std::string& other =
        c.candidates[static_cast<size_t>(chosen_richer ? t.simpler : t.richer)].candidate.name;
    s += std::string("; likelihood ratio ") + (chosen_richer ? "against " : "from ") + other +
         ": " + FormatNumber(t.statistic, 4) + " on " + std::to_string(t.dof) + " dof, p = " +
         FormatNumber(t.p_value, 2);
  }
  s += best.report.adequate ? "; it explains the data (adequate)"
                            : "; but it does not explain the data either (not adequate)";
  return s;
}

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// The estimates of `from` (the fit of candidate `first`) as the guesses of
// candidate c: in the experiments (model, initial-state and sensor values,
// which the automatic nuisance parameters and guesses left NaN take) and in
// the listed parameters. Only for terms c fits too: a term c removes, or one
// only `first` added, keeps the experiment's value (it is fixed there; at
// the other candidate's estimate it would change c's model). The growing
// horizon exists to reach the basin of a long trace from far guesses; from
// a fitted neighbour the whole trace is fitted at once.
void WarmStart(const FitReport& from, const Candidate& first, const Candidate& c,
               std::vector<Experiment>* xs, FitOptions* o) {
  for (const ParameterEstimate& e : from.parameters) {
    const std::string& name = e.scenario_name;
    if (Contains(c.remove, name) || (Contains(first.add, name) && !Contains(c.add, name))) {
      continue;
    }
    for (size_t k = 0; k < xs->size(); ++k) {
      if (e.experiment >= 0 && e.experiment != static_cast<int>(k)) continue;
      Experiment& x = (*xs)[k];
      if (!x.sensors.Set(name, e.estimate)) x.scenario.Set(name, e.estimate);
    }
    for (FitParameter& p : o->parameters) {
      if (p.name != name) continue;
      if (p.experiment == e.experiment) {
        p.initial = e.estimate;
      } else if (p.experiment < 0) {
        // One entry for every experiment's copy: each takes its own
        // experiment's (warm) value.
        p.initial = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  o->horizon_start = 0.0;
}

// The fit of candidate c: base plus c's terms, from the estimates of the
// fitted candidate `warm` when given (WarmStart), else from the guesses.
CandidateResult FitCandidate(const std::vector<Experiment>& experiments, const FitOptions& base,
                             const Candidate& c, const CandidateResult* warm, int threads) {
  FitOptions o = base;
  o.threads = threads;
  if (o.parameters.empty()) o.parameters = DefaultFitParameters();
  std::vector<Experiment> xs = experiments;
  if (warm != nullptr) WarmStart(warm->report, warm->candidate, c, &xs, &o);
  for (const std::string& t : c.add) {
    const bool listed = std::any_of(o.parameters.begin(), o.parameters.end(),
                                    [&](const FitParameter& p) { return p.name == t; });
    if (listed) continue;
    FitParameter p;
    p.name = t;
    if (t == "mu_static") {
      // Just above mu's guess: where mu_s <= mu the holding capacity is
      // mu's and mu_static's column is zero, a flat start.
      double mu = xs.empty() ? 1.0 : xs[0].scenario.model.mu;
      for (const FitParameter& q : o.parameters) {
        if (q.name == "mu" && !std::isnan(q.initial)) mu = q.initial;
      }
      p.initial = 1.1 * mu;
    }
    o.parameters.push_back(p);
  }
  for (const std::string& t : c.remove) {
    o.parameters.erase(std::remove_if(o.parameters.begin(), o.parameters.end(),
                                      [&](const FitParameter& p) { return p.name == t; }),
                       o.parameters.end());
    o.fixed.push_back(t);
  }
  CandidateResult r;
  r.candidate = c;
  r.report = Fit(xs, o);
  if (r.report.ok) {
    double n = 0.0;
    r.parameters = static_cast<int>(r.report.parameters.size());
    r.log_likelihood = LogLikelihood(r.report, &n);
    r.aic = 2.0 * r.parameters - 2.0 * r.log_likelihood;
    r.bic = r.parameters * std::log(std::max(n, 1.0)) - 2.0 * r.log_likelihood;
  }
  return r;
}

// Fits candidates [begin, n) into out[begin..]: `threads` in all, shared by
// up to `threads` fits at once (each fit's own threads the rest). A fit's
// numbers do not depend on its thread count, so neither do these.
void FitConcurrently(const std::vector<Experiment>& experiments, const FitOptions& base,
                     const std::vector<Candidate>& candidates, const CandidateResult* warm,
                     size_t begin, int threads, std::vector<CandidateResult>* out) {
  const size_t n = candidates.size();
  if (begin >= n) return;
  const int fits = static_cast<int>(std::min<size_t>(static_cast<size_t>(threads), n - begin));
  const int per_fit = std::max(1, threads / std::max(fits, 1));
  std::atomic<size_t> next{begin};
  // An exception must not leave a thread: it becomes the candidate's failure.
  auto worker = [&] {
    for (size_t i = next++; i < n; i = next++) {
      try {
        (*out)[i] = FitCandidate(experiments, base, candidates[i], warm, per_fit);
      } catch (const std::exception& e) {
        (*out)[i].candidate = candidates[i];
        (*out)[i].report.ok = false;
        (*out)[i].report.message = std::string("the fit failed: ") + e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < fits; ++k) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

}  // namespace

Comparison CompareModels(const std::vector<Experiment>& experiments, const FitOptions& base,
                         const std::vector<Candidate>& candidates, bool warm_start) {
  const auto t0 = std::chrono::steady_clock::now();
  Comparison out;
  out.message = Problem(candidates);
  if (!out.message.empty()) return out;
  const int threads = base.threads > 0
                          ? base.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // Progress reports of concurrent fits, one at a time.
  FitOptions o = base;
  std::mutex progress_mutex;
  if (base.progress) {
    o.progress = [&](const FitProgress& p) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      base.progress(p);
    };
  }
  out.candidates.resize(candidates.size());
  size_t begin = 0;
  const CandidateResult* warm = nullptr;
  if (warm_start) {
    out.candidates[0] = FitCandidate(experiments, o, candidates[0], nullptr, threads);
    // A fit that explains the data is a start near its neighbours' minima;
    // one that does not is biased (e.g. b_m driven to 0 to absorb a missing
    // friction term) and can hold a richer candidate in a poor minimum.
    const FitReport& first = out.candidates[0].report;
    if (first.ok && first.adequate) warm = &out.candidates[0];
    begin = 1;
  }
  FitConcurrently(experiments, o, candidates, warm, begin, threads, &out.candidates);
  for (size_t i = 0; i < out.candidates.size(); ++i) {
    const CandidateResult& r = out.candidates[i];
    if (r.report.ok &&
        (out.chosen < 0 || r.bic < out.candidates[static_cast<size_t>(out.chosen)].bic)) {
      out.chosen = static_cast<int>(i);
    }
  }
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (out.chosen < 0) {
    out.message = "no candidate could be fitted; first: " + out.candidates[0].report.message;
    return out;
  }
  LikelihoodRatios(&out);
  out.reason = Reason(out);
  out.ok = true;
  out.message = "chose " + out.candidates[static_cast<size_t>(out.chosen)].candidate.name +
                " of " + std::to_string(out.candidates.size()) + " candidates";
  return out;
}

}  // namespace stickslip::identify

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
#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/sensors.h"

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

// The fit of candidate c: base plus c's terms, on `threads` threads.
CandidateResult FitCandidate(const std::vector<Experiment>& experiments, const FitOptions& base,
                             const Candidate& c, int threads) {
  FitOptions o = base;
  o.threads = threads;
  o.run_starts = nullptr;  // candidates fit side by side on threads (fit_options.h)
  if (o.parameters.empty()) o.parameters = DefaultFitParameters();
  for (const std::string& t : c.add) {
    const bool listed = std::any_of(o.parameters.begin(), o.parameters.end(),
                                    [&](const FitParameter& p) { return p.name == t; });
    if (listed) continue;
    FitParameter p;
    p.name = t;
    if (t == "mu_static") {
      // Just above mu's guess: where mu_s <= mu the holding capacity is
      // mu's and mu_static's column is zero, a flat start.
      double mu = experiments.empty() ? 1.0 : experiments[0].scenario.model.mu;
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
  r.report = Fit(experiments, o);
  if (r.report.ok) {
    double n = 0.0;
    r.parameters = static_cast<int>(r.report.parameters.size());
    r.log_likelihood = LogLikelihood(r.report, &n);
    r.aic = 2.0 * r.parameters - 2.0 * r.log_likelihood;
    r.bic = r.parameters * std::log(std::max(n, 1.0)) - 2.0 * r.log_likelihood;
  }
  return r;
}

// Fits every candidate into out: `threads` in all, shared by up to
// `threads` fits at once (each fit's own threads the rest). A fit's numbers
// do not depend on its thread count, so neither do these.
void FitConcurrently(const std::vector<Experiment>& experiments, const FitOptions& base,
                     const std::vector<Candidate>& candidates, int threads,
                     std::vector<CandidateResult>* out) {
  const size_t n = candidates.size();
  const int fits = static_cast<int>(std::min<size_t>(static_cast<size_t>(threads), n));
  const int per_fit = std::max(1, threads / std::max(fits, 1));
  std::atomic<size_t> next{0};
  // An exception must not leave a thread: it becomes the candidate's failure.
  auto worker = [&] {
    for (size_t i = next++; i < n; i = next++) {
      try {
        (*out)[i] = FitCandidate(experiments, base, candidates[i], per_fit);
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
                         const std::vector<Candidate>& candidates) {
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
  FitConcurrently(experiments, o, candidates, threads, &out.candidates);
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

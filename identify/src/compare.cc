// Model comparison (compare.h).
#include "stickslip/identify/compare.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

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

}  // namespace

Comparison CompareModels(const std::vector<Experiment>& experiments, const FitOptions& base,
                         const std::vector<Candidate>& candidates) {
  const auto t0 = std::chrono::steady_clock::now();
  Comparison out;
  out.message = Problem(candidates);
  if (!out.message.empty()) return out;
  for (const Candidate& c : candidates) {
    FitOptions o = base;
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
      if (out.chosen < 0 || r.bic < out.candidates[static_cast<size_t>(out.chosen)].bic) {
        out.chosen = static_cast<int>(out.candidates.size());
      }
    }
    out.candidates.push_back(std::move(r));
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

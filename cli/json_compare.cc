// The model comparison of an identify job as JSON (json_identify.h).
#include "json_identify.h"

namespace stickslip::cli {

Json CandidatesToJson(const std::vector<identify::Candidate>& c) {
  Json a = Json::array();
  for (const identify::Candidate& x : c) {
    a.push_back(Json{{"name", x.name}, {"add", x.add}, {"remove", x.remove}});
  }
  return a;
}

Json ComparisonToJson(const identify::Comparison& c) {
  Json cands = Json::array();
  for (const identify::CandidateResult& r : c.candidates) {
    Json est = Json::object();
    for (const identify::ParameterEstimate& p : r.report.parameters) {
      est[p.name] = Json{{"estimate", p.estimate}, {"std_error", NumberOrNull(p.std_error)}};
    }
    cands.push_back(Json{{"name", r.candidate.name},
                         {"add", r.candidate.add},
                         {"remove", r.candidate.remove},
                         {"ok", r.report.ok},
                         {"message", r.report.message},
                         {"adequate", r.report.adequate},
                         {"parameters", r.parameters},
                         {"log_likelihood", r.log_likelihood},
                         {"aic", r.aic},
                         {"bic", r.bic},
                         {"estimates", est},
                         {"warnings", r.report.warnings},
                         {"wall_seconds", r.report.wall_seconds}});
  }
  Json tests = Json::array();
  for (const identify::LikelihoodRatio& t : c.tests) {
    tests.push_back(Json{{"simpler", c.candidates[static_cast<size_t>(t.simpler)].candidate.name},
                         {"richer", c.candidates[static_cast<size_t>(t.richer)].candidate.name},
                         {"statistic", t.statistic},
                         {"dof", t.dof},
                         {"p_value", t.p_value}});
  }
  return Json{{"ok", c.ok},
              {"message", c.message},
              {"chosen", c.chosen >= 0 ? Json(c.candidates[static_cast<size_t>(c.chosen)].candidate.name)
                                       : Json(nullptr)},
              {"reason", c.reason},
              {"candidates", cands},
              {"likelihood_ratio_tests", tests},
              {"wall_seconds", c.wall_seconds}};
}

}  // namespace stickslip::cli

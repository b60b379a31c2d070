// The model comparison of an identify job as JSON (json_identify.h).
#include "json_identify.h"

// The comparison's structs written whole, as nlohmann's to_json (found by ADL).
namespace stickslip::identify {

using cli::Json;

void to_json(Json& j, const Candidate& x) { j = Json{STICKSLIP_MEMBERS(name, add, remove)}; }

void to_json(Json& j, const CandidateResult& x) {
  Json est = Json::object();
  for (const ParameterEstimate& p : x.report.parameters) {
    est[p.name] = Json{{"estimate", p.estimate}, {"std_error", p.std_error}};
  }
  j = x.candidate;
  j.update(Json{{"ok", x.report.ok}, {"message", x.report.message}, {"adequate", x.report.adequate},
                STICKSLIP_MEMBERS(parameters, log_likelihood, aic, bic)
                {"estimates", est},
                {"warnings", x.report.warnings},
                {"wall_seconds", x.report.wall_seconds}});
}

}  // namespace stickslip::identify

namespace stickslip::cli {

Json CandidatesToJson(const std::vector<identify::Candidate>& c) { return c; }

Json ComparisonToJson(const identify::Comparison& x) {
  Json tests = Json::array();
  for (const identify::LikelihoodRatio& t : x.tests) {
    tests.push_back(Json{{"simpler", x.candidates[static_cast<size_t>(t.simpler)].candidate.name},
                         {"richer", x.candidates[static_cast<size_t>(t.richer)].candidate.name},
                         {"statistic", t.statistic},
                         {"dof", t.dof},
                         {"p_value", t.p_value}});
  }
  return Json{STICKSLIP_MEMBERS(ok, message)
              {"chosen", x.chosen >= 0 ? Json(x.candidates[static_cast<size_t>(x.chosen)].candidate.name)
                                       : Json(nullptr)},
              STICKSLIP_MEMBERS(reason, candidates)
              {"likelihood_ratio_tests", tests},
              STICKSLIP_MEMBERS(wall_seconds)};
}

}  // namespace stickslip::cli

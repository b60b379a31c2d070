#include "schema.h"

#include <algorithm>
#include <sstream>

#include "errors.h"
#include "input_limits.h"
#include "job.h"
#include "job_common.h"
#include "job_kinds.h"
#include "json_identify.h"
#include "json_libsim.h"
#include "json_optimize.h"
#include "json_sweep.h"
#include "json_uq.h"
#include "message.h"
#include "stickslip/format.h"
#include "suggest.h"

namespace stickslip::cli {

namespace {

Json Typed(const char* type, const std::string& doc) {
  return Json{{"type", type}, {"description", doc}};
}

Json Obj(Json properties, std::vector<std::string> required = {}) {
  Json s{{"type", "object"}, {"properties", std::move(properties)},
         {"additionalProperties", false}};
  if (!required.empty()) s["required"] = required;
  return s;
}

// The top-level keys of every scenario: the model parameters (the rows of
// `stickslip params`), the scenario's own keys and the voltage object.
Json ScenarioProperties() {
  const Json own = ScenarioKeysSchema();
  Json p = Json::object();
  for (const ParameterRow& r : ParameterRows()) {
    if (own.contains(r.name)) {
      p[r.name] = own[r.name];
      continue;
    }
    Json s{{"type", "number"}, {"description", Describe(r.description, r.unit == "-" ? "" : r.unit)}};
    if (r.default_value) s["default"] = *r.default_value;
    if (r.lower) s[r.strictly_positive ? "exclusiveMinimum" : "minimum"] = *r.lower;
    p[r.name] = s;
  }
  p["voltage"] = VoltageSchema();
  p["solver"] = SchemaOf(SolverTable());
  p["solver"]["properties"]["preset"] =
      Json{{"enum", {"default", "paper"}}, {"default", "default"},
           {"description", "starting point of the other keys: libsim's defaults or the paper's ode45"}};
  p["solver"]["description"] = "how each simulation is integrated";
  p["description"] = Typed("string", "free text, copied into the result");
  p["$schema"] = Typed("string", "the schema this file follows (ignored by stickslip)");
  return p;
}

Json LimitsSchema() { return SchemaOf(LimitsTable()); }

Json OptimizeProperties() {
  return Json{{"budget", SchemaOf(BudgetTable())}, {"family", FamilySchema()},
              {"objective", ObjectiveSchema()},   {"search", SchemaOf(SearchTable())},
              {"output", OptimizeOutputSchema()}, {"limits", LimitsSchema()}};
}

// The schema of one experiment: the trace, its sensors and start, and (an
// `element` of "experiments") its name, own voltage and initial state.
Json ExperimentSchema(bool element) {
  Json s = SchemaOf(ExperimentTable(element));
  if (element) {
    const Json own = ExperimentScenarioSchema();
    for (const auto& [key, value] : own.items()) s["properties"][key] = value;
  }
  return s;
}

// The schema of a job of `kind`: the scenario keys and the kind's own.
Json KindSchema(const std::string& kind) {
  Json p = ScenarioProperties();
  p["job"] = Json{{"const", kind}};
  std::vector<std::string> required = {"job"};
  if (kind == "simulate") {
    p["output"] = SimulateOutputSchema();
    p["sensitivity"] = Json{{"oneOf", Json::array({Json{{"type", "boolean"}},
                                                   SchemaOf(SensitivityTable())})}};
    p["limits"] = LimitsSchema();
  } else if (kind == "sweep") {
    p["output"] = SchemaOf(PlotOutputTable());
    p["sweep"] = SweepSchema();
    p["limits"] = LimitsSchema();
    required.push_back("sweep");
  } else if (kind == "ensemble") {
    p["output"] = EnsembleOutputSchema();
    p["ensemble"] = EnsembleSchema();
    p["limits"] = LimitsSchema();
    required.push_back("ensemble");
  } else if (kind == "synthesize") {
    p["synthesize"] = SchemaOf(SynthesisTable());
  } else if (kind == "identify") {
    p.erase("t_a");
    const Json own = ExperimentSchema(false);
    for (const auto& [key, value] : own["properties"].items()) p[key] = value;
    p["experiments"] = Json{{"type", "array"}, {"minItems", 1}, {"maxItems", kMaxExperiments},
                            {"items", ExperimentSchema(true)}};
    std::vector<identify::Candidate> candidates;
    p["fit"] = SchemaOf(FitTable(Scenario{}, &candidates));
    p["output"] = SchemaOf(PlotOutputTable());
    p["limits"] = LimitsSchema();
    Json s = Obj(p, required);
    s["oneOf"] = Json::array({Json{{"required", own["required"]}}, Json{{"required", {"experiments"}}}});
    return s;
  } else if (kind == "optimize") {
    const Json own = OptimizeProperties();
    for (const auto& [key, value] : own.items()) p[key] = value;
    required.push_back("budget");
    required.push_back("family");
  }
  return Obj(p, required);
}

// A bound or default as written in the tables: integers in full.
std::string NumberText(const Json& x) {
  return x.is_number_integer() ? x.dump() : FormatNumber(x.get<double>());
}

// "number >= 0", "integer in [1, 10]", "\"a\" | \"b\"", "object", ...
std::string TypeText(const Json& s) {
  std::ostringstream os;
  if (s.contains("enum")) {
    for (size_t i = 0; i < s["enum"].size(); ++i) os << (i ? " \\| " : "") << "`" << s["enum"][i].dump() << "`";
    return os.str();
  }
  if (s.contains("oneOf")) {
    for (size_t i = 0; i < s["oneOf"].size(); ++i) {
      os << (i ? " or " : "") << (s["oneOf"][i].contains("const") ? "`" + s["oneOf"][i]["const"].dump() + "`"
                                                                 : TypeText(s["oneOf"][i]));
    }
    return os.str();
  }
  os << s.value("type", "any");
  for (const auto& [key, op] : {std::pair<const char*, const char*>{"minimum", " ≥ "},
                                {"exclusiveMinimum", " > "}}) {
    if (s.contains(key)) os << op << NumberText(s[key]);
  }
  for (const auto& [key, op] : {std::pair<const char*, const char*>{"maximum", " ≤ "},
                                {"exclusiveMaximum", " < "}}) {
    if (s.contains(key)) os << (s.contains("minimum") || s.contains("exclusiveMinimum") ? "," : "") << op
                           << NumberText(s[key]);
  }
  return os.str();
}

std::string DefaultText(const Json& s) {
  if (!s.contains("default")) return "—";
  const Json& d = s["default"];
  if (d.is_number()) return NumberText(d);
  if (d.is_object()) return "{…}";
  return "`" + d.dump() + "`";
}

// The object schema of a property: itself, or the object branch of "true,
// false or an object" (and the like); null when it has no keys.
const Json* ObjectBranch(const Json& s) {
  if (s.value("type", "") == "object" && s.contains("properties")) return &s;
  if (s.contains("oneOf")) {
    for (const Json& branch : s["oneOf"]) {
      if (branch.value("type", "") == "object" && branch.contains("properties")) return &branch;
    }
  }
  return nullptr;
}

// The branches of an object whose "type" selects its keys (TypedSchema),
// or none for any other schema.
std::vector<const Json*> TypedBranches(const Json& s) {
  std::vector<const Json*> branches;
  if (!s.contains("oneOf")) return branches;
  for (const Json& b : s["oneOf"]) {
    if (!b.contains("properties") || !b["properties"].contains("type") ||
        !b["properties"]["type"].contains("const")) {
      return {};
    }
    branches.push_back(&b);
  }
  return branches;
}

void AppendRows(const Json& object_schema, const std::string& prefix, std::ostringstream* os);

// The rows of a typed object: "type" (required when every type requires
// it, else the first type is the default), then each key of any type once,
// in order of first appearance (its doc names the types it applies to).
void AppendTypedRows(const std::vector<const Json*>& branches, const std::string& prefix,
                     std::ostringstream* os) {
  Json names = Json::array();
  bool required = true;
  Json keys{{"type", "object"}, {"properties", Json::object()}};
  for (const Json* b : branches) {
    names.push_back(b->at("properties").at("type").at("const"));
    const Json req = b->value("required", Json::array());
    required = required && std::find(req.begin(), req.end(), Json("type")) != req.end();
    for (const auto& [key, value] : b->at("properties").items()) {
      if (key != "type" && !keys["properties"].contains(key)) keys["properties"][key] = value;
    }
  }
  *os << "| `" << prefix << "type` | " << TypeText(Json{{"enum", names}}) << " | "
      << (required ? "**required**" : "`" + names[0].dump() + "`") << " | the type |\n";
  AppendRows(keys, prefix, os);
}

void AppendRows(const Json& object_schema, const std::string& prefix, std::ostringstream* os) {
  for (const auto& [key, s] : object_schema["properties"].items()) {
    const std::vector<const Json*> typed = TypedBranches(s);
    const Json* nested = typed.empty() ? ObjectBranch(s) : nullptr;
    const bool only_object = nested == &s || !typed.empty();
    *os << "| `" << prefix << key << "` | " << (only_object ? "object" : TypeText(s)) << " | "
        << (only_object ? "" : DefaultText(s)) << " | " << s.value("description", "") << " |\n";
    if (!typed.empty()) AppendTypedRows(typed, prefix + key + ".", os);
    if (nested != nullptr) AppendRows(*nested, prefix + key + ".", os);
  }
}

}  // namespace

Json JobSchema() {
  Json kinds = Json::array();
  Json all_of = Json::array();
  for (const std::string& kind : BuiltinJobs().Names()) {
    kinds.push_back(kind);
    all_of.push_back(Json{{"if", {{"properties", {{"job", {{"const", kind}}}}}}},
                          {"then", KindSchema(kind)}});
  }
  return Json{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
              {"title", "stickslip job file"},
              {"description", "A job of the stickslip command-line tool (cli/SCHEMA.md)."},
              {"type", "object"},
              {"required", {"job"}},
              {"properties", {{"job", Json{{"enum", kinds}, {"description", "the job kind"}}}}},
              {"allOf", all_of}};
}

std::string MarkdownTable(const Json& object_schema, const std::string& prefix) {
  std::ostringstream os;
  os << "| key | type | default | meaning |\n|---|---|---|---|\n";
  const std::vector<const Json*> typed = TypedBranches(object_schema);
  if (typed.empty()) {
    AppendRows(object_schema, prefix, &os);
  } else {
    AppendTypedRows(typed, prefix, &os);
  }
  return os.str();
}

std::string MarkdownTableAt(const std::string& path) {
  std::vector<std::string> keys;
  for (size_t start = 0;;) {
    const size_t dot = path.find('.', start);
    keys.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  const std::vector<std::string> kinds = BuiltinJobs().Names();
  if (std::find(kinds.begin(), kinds.end(), keys[0]) == kinds.end()) {
    throw InputError("--markdown " + Quoted(path) + ": no job kind " + Quoted(keys[0]) +
                     SuggestionSuffix(keys[0], kinds));
  }
  Json object = KindSchema(keys[0]);
  std::string prefix;
  for (size_t k = 1; k < keys.size(); ++k) {
    std::vector<std::string> objects;
    const Json* found = nullptr;
    for (const auto& [key, v] : object["properties"].items()) {
      const Json* branch = TypedBranches(v).empty() ? ObjectBranch(v) : &v;
      if (branch == nullptr) continue;
      objects.push_back(key);
      if (key == keys[k]) found = branch;
    }
    if (found == nullptr) {
      throw InputError("--markdown " + Quoted(path) + ": no object " + Quoted(keys[k]) +
                       " there" + SuggestionSuffix(keys[k], objects));
    }
    const Json next = *found;
    object = next;
    prefix += keys[k] + ".";
  }
  return MarkdownTable(object, prefix);
}

}  // namespace stickslip::cli

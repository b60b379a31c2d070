// cli/json_libsim.h — the one place where libsim's plain structs meet JSON.
//
// libsim knows nothing of JSON or files (Drake keeps SimulatorConfig apart
// from the simulator the same way). Readers take a strict JsonObject (see
// json_reader.h) and throw InputError naming the field; validation is
// delegated to the structs' own IsValid(), whose "field = value: reason"
// message becomes the error. Writers produce the keys of the job schema
// documented in cli/SCHEMA.md, so a "scenario" written into a result reads
// back as the same job. The structs of the other libraries have their own
// files: json_sweep.h (libsim's sweeps), json_identify.h, json_uq.h; the
// optimize job's are in optimize_job.cc (its tables in json_optimize.h).
#ifndef STICKSLIP_CLI_JSON_LIBSIM_H_
#define STICKSLIP_CLI_JSON_LIBSIM_H_

#include <filesystem>
#include <string>

#include "fields.h"
#include "json_reader.h"
#include "stickslip/hybrid_simulator.h"
#include "stickslip/sensitivity.h"
#include "stickslip/trajectory.h"

namespace stickslip::cli {

// ---- Readers (job file -> structs) ----------------------------------------

// The physical experiment from the top level of a job: flat model
// parameters (l, r, k_e, j_m, b_m, m, d, g, mu, mu_static, c_v, v_stribeck,
// stribeck_exponent, centripetal), a "friction_field" object (x, mu,
// mu_static; it replaces top-level mu and mu_static, which may not be given
// with it), the voltage (top-level v0/v1/omega_v or a "voltage" object),
// the initial state (alpha0, omega0, c0) and t_a. A voltage CSV path is
// looked up relative to `job_dir`, then to the working directory. Validated
// with IsValid().
Scenario ReadScenario(JsonObject& top, const std::filesystem::path& job_dir);

// The "solver" object (absent: libsim's defaults). Validated.
// The keys of "solver" (besides "preset", read first) and of "sensitivity";
// LyapunovSchema: true, false or a Lyapunov options object; VoltageSchema:
// the "voltage" object, one of its types.
FieldTable<SimulatorOptions> SolverTable();
FieldTable<SensitivityOptions> SensitivityTable();
Json LyapunovSchema();
Json VoltageSchema();
SimulatorOptions ReadSolverOptions(JsonObject& top);

// "sensitivity": true, false or an object of SensitivityOptions fields.
// Returns false when absent or false. Validated.
bool ReadSensitivityOptions(JsonObject& top, SensitivityOptions* out);

// `key` of `parent` ("lyapunov"): true, false or an object of
// LyapunovOptions fields (transient, interval, delta0, batches,
// tight_factor). Sets *enabled when present; *out gets the object's fields
// over the defaults. Validated.
void ReadLyapunovOptions(JsonObject& parent, const std::string& key, bool* enabled,
                         LyapunovOptions* out);
// Throws InputError when a Lyapunov estimate over t_a would take more than
// kMaxOutputRows renormalisation intervals (field: "sweep.lyapunov", ...).
void CheckLyapunovIntervals(const std::string& field, double t_a, const LyapunovOptions& o);

// The keys of the initial state: "alpha0", "omega0", "c0" (absent: v(0)/r).
FieldTable<InitialState> InitialStateTable();
// The JSON Schema "properties" of the top-level keys of a scenario besides
// the model parameters and the voltage: "friction_field" (an object: x, mu,
// mu_static; it replaces mu and mu_static), "centripetal", "t_a", the
// initial state, and the sine voltage's top-level shorthand "v0", "v1",
// "omega_v".
Json ScenarioKeysSchema();

// The scenario of an element of "experiments": `base` with the element's
// own voltage ("voltage" or the sine shorthand) and initial state (alpha0,
// omega0, c0) when given; validated. A model parameter, friction_field,
// centripetal, t_a or "solver" there is an error ("shared by all
// experiments"). ExperimentScenarioSchema: the "properties" of those keys.
Scenario ReadExperimentScenario(JsonObject& obj, const Scenario& base,
                                const std::filesystem::path& job_dir);
Json ExperimentScenarioSchema();

// One row of `stickslip params`: a top-level scalar (or object) of a job.
struct ParameterRow {
  std::string name, unit;   // unit "-": none
  std::string fallback;     // the default as printed ("0.307", "= mu", "v(0)/r")
  std::string bounds;       // "> 0", ">= 0", "quadratic|as_printed", "x, mu, mu_static" or ""
  std::string description;
  // The default as a number, when it is one (not for mu_static, c0,
  // friction_field, centripetal).
  std::optional<double> default_value;
  // The lower bound of a number: value > lower (strictly_positive) or
  // >= lower.
  std::optional<double> lower;
  bool strictly_positive{false};
};
// The rows of the parameter table: the model parameters of libsim's
// ModelParameterTable(), then the scenario's other keys (friction_field,
// centripetal, the sine shorthand, the initial state, t_a last), with
// libsim's defaults.
std::vector<ParameterRow> ParameterRows();

// ---- Writers (structs -> result JSON) ------------------------------------

// Adds the scenario's keys to `out` (an object) in job-schema form. With
// `resolve_defaults`, derived defaults are written as the numbers used
// (mu_static = mu, c0 = v(0)/r); without, they are left out when not set, so
// that a sweep over mu or v0 keeps them derived. c_v, v_stribeck and
// stribeck_exponent are written only when not at their defaults (their
// terms off), friction_field only when set (then without mu, mu_static).
void WriteScenario(const Scenario& s, bool resolve_defaults, Json* out);
Json VoltageToJson(const VoltageProfile& v);
Json SensitivityEstimateToJson(const SensitivityEstimate& e);
Json LyapunovOptionsToJson(const LyapunovOptions& o);
// The ledger's terms; viscous_cart only when asked for (the model has
// c_v > 0), so that the ledger of a model without it is written unchanged.
Json EnergyLedgerToJson(const EnergyLedger& e, bool viscous_cart);
Json IntegratorStatsToJson(const IntegratorStats& s);

// The state a run ended in: mode, alpha, omega, c.
Json FinalStateToJson(const SimulationResult& r);
// Adds the outcome of a simulation of `model` to `out` (an object):
// stick_time, stick_episodes, reversals (count), reversal_times, energy
// (with viscous_cart when model.c_v > 0), events, num_events, stats, t_end,
// final_state (mode, alpha, omega, c).
void WriteSimulationResult(const SimulationResult& r, const ModelParameters& model, Json* out);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_LIBSIM_H_

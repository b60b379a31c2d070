// stickslip/scenario.h — one physical experiment: the rig's parameters, the
// source voltage, the initial state and the analysis horizon.
//
// A Scenario is what a simulation is *of*; how it is integrated and what is
// recorded are separate (SimulatorOptions, RecordOptions in
// hybrid_simulator.h).
#ifndef STICKSLIP_SCENARIO_H_
#define STICKSLIP_SCENARIO_H_

#include <optional>
#include <string>
#include <vector>

#include "stickslip/model.h"
#include "stickslip/voltage.h"

namespace stickslip {

// State at t = 0.
struct InitialState {
  double alpha0{1.5707963267948966};  // motor angle [rad]; default the paper's pi/2
  double omega0{0.0};                 // motor speed [rad/s]; default at rest
  // Armature current [A]; unset = v(0)/r, the steady current of the initial
  // voltage at rest (the paper's v0/r). Any finite value when set.
  std::optional<double> c0;
};

// Everything that defines one physical experiment.
struct Scenario {
  ModelParameters model;
  VoltageProfile voltage;
  InitialState initial;
  double t_a{30.0};  // analysis horizon [s], > 0

  // True if the model, voltage, initial state and horizon are valid; else
  // writes "field = value: reason" to *error.
  bool IsValid(std::string* error) const;
  // Named scalar access across model ("l", "mu", ..., with a friction field
  // "mu_1", "mu_static_1", ...: GetModelParameter), voltage ("v0", ...),
  // initial state ("alpha0", "omega0", "c0") and "t_a". Get returns the
  // value in effect: c0 unset gives InitialCurrent(), mu_static unset gives mu.
  bool Get(const std::string& name, double* value) const;
  bool Set(const std::string& name, double value);
  // All names Get/Set accept for this scenario (depends on the voltage kind).
  std::vector<std::string> ScalarNames() const;
};

// The initial current in effect [A]: initial.c0 if set, else v(0)/r.
double InitialCurrent(const Scenario& scenario);

}  // namespace stickslip

#endif  // STICKSLIP_SCENARIO_H_

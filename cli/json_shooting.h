// cli/json_shooting.h — the identify job's keys for multiple shooting,
// profile likelihood and the start search (cli/SCHEMA.md, identify), read
// into and written from identify::FitOptions and identify::FitReport. Kept
// apart from json_identify.cc, which calls these three functions.
#ifndef STICKSLIP_CLI_JSON_SHOOTING_H_
#define STICKSLIP_CLI_JSON_SHOOTING_H_

#include "fields.h"
#include "json_reader.h"
#include "stickslip/identify/fit.h"

namespace stickslip::cli {

// Appends the "fit" keys "method", "max_growth", "window", "shooting",
// "profile" and "start_search" to `table`; reading them needs
// o->parameters read already (profile names are checked against them).
void AddShootingFields(FieldTable<identify::FitOptions>* table);

// Adds "method", "shooting", "profiles" and "start_search" of a
// fit's report to `out`, and "profile_ci95" to each profiled entry of
// out["parameters"] (written already).
void WriteShootingReport(const identify::FitReport& r, Json* out);

// The file name of parameter `name`'s profile plot, without extension:
// "profile_mu", "profile_c0_1" for "c0[1]".
std::string ProfilePlotName(const std::string& name);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_SHOOTING_H_

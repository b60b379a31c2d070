// cli/profile_plot.h — the identify job's profile-likelihood figures: one
// profile_<name>.png per profiled parameter (cli/SCHEMA.md, identify).
#ifndef STICKSLIP_CLI_PROFILE_PLOT_H_
#define STICKSLIP_CLI_PROFILE_PLOT_H_

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "stickslip/identify/fit_report.h"

namespace stickslip::cli {

// For each profile of `r`: profile_<name>.dat (value, (C_p - C_min) / s^2 of
// each re-optimised point), profile_<name>.gp and, through gnuplot,
// profile_<name>.png: the profile, the quadratic the covariance implies, the
// threshold 1.92 and both 95% intervals. Returns the files written (a
// failing gnuplot is a warning on `warn`, as for every plot).
std::vector<std::string> WriteProfilePlots(const std::filesystem::path& dir,
                                           const identify::FitReport& r, bool plot,
                                           std::ostream& warn);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_PROFILE_PLOT_H_

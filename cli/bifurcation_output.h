// cli/bifurcation_output.h — the stroboscopic samples and Lyapunov
// exponents of a sweep (sweep.poincare, sweep.lyapunov) as files and plots.
//
//   poincare.csv     index, the swept parameters, k, t, omega, alpha_mod, c:
//                    one row per stroboscopic sample t = t_skip + k T
//   bifurcation.png  1-D sweeps: the bifurcation diagram (omega, then
//                    alpha mod 2 pi, at the strobe times against the
//                    parameter, one dot per sample) above the largest
//                    Lyapunov exponent against the parameter (positive
//                    values shaded); whichever was asked for.
#ifndef STICKSLIP_CLI_BIFURCATION_OUTPUT_H_
#define STICKSLIP_CLI_BIFURCATION_OUTPUT_H_

#include <filesystem>
#include <ostream>
#include <vector>

#include "stickslip/sweep.h"

namespace stickslip::cli {

void WriteBifurcationOutputs(const std::filesystem::path& staging,
                             const std::vector<SweepPoint>& points,
                             const std::vector<SweepAxis>& axes, const SweepOptions& options,
                             const Scenario& scenario, bool plot, std::ostream& warn);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_BIFURCATION_OUTPUT_H_

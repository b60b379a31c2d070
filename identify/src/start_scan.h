// identify/src/start_scan.h — the start search of
// stickslip/identify/start_search.h: compare the motion at the guess with
// the data's, and if they differ scan for a start in the data's regime.
#ifndef STICKSLIP_IDENTIFY_SRC_START_SCAN_H_
#define STICKSLIP_IDENTIFY_SRC_START_SCAN_H_

#include <string>
#include <vector>

#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/start_search.h"
#include "trace_problem.h"

namespace stickslip::identify::internal {

// Checks the guess *z0 and, if the search is triggered, replaces it with the
// scan's best candidate; fills *report and appends a note saying what it
// did. Never fails: a start it cannot check is left as it is (reason set).
void SearchStart(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                 const FitOptions& options, std::vector<double>* z0, StartSearchReport* report,
                 std::vector<std::string>* notes);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_START_SCAN_H_

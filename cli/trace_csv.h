// cli/trace_csv.h — measured traces as CSV files (identify and synthesize jobs).
//
// Format (as csv.h): a header row naming the columns, then rows of numbers.
// Columns: t [s] (required), current [A], angle [rad, unwrapped encoder
// angle], voltage [V] (optional); other columns are ignored; either of
// current and angle may be absent, not both. Times are the recorder's clock
// and may start anywhere, before 0 included (the identify job's time_origin
// says which time is the simulation's t = 0). Errors name the file, the line
// and the column: a missing required column, text in a number field, NaN or
// infinity, time not strictly increasing.
#ifndef STICKSLIP_CLI_TRACE_CSV_H_
#define STICKSLIP_CLI_TRACE_CSV_H_

#include <filesystem>
#include <string>
#include <vector>

#include "stickslip/identify/trace.h"

namespace stickslip::cli {

struct TraceColumns {
  // Columns that must be present ("current", "angle"); empty = whichever of
  // current and angle the file has (at least one).
  std::vector<std::string> channels;
  bool voltage{false};  // "voltage" must be present (and is read)
};

// Reads `path`; `display_name` is used in messages. Throws InputError.
identify::Trace ReadTraceCsv(const std::filesystem::path& path, const std::string& display_name,
                             const TraceColumns& columns);
identify::Trace ParseTraceCsv(const std::string& text, const std::string& display_name,
                              const TraceColumns& columns);

// "t,current,angle[,voltage]" (the recorded channels), shortest round-trip
// numbers.
std::string TraceToCsv(const identify::Trace& trace);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_TRACE_CSV_H_

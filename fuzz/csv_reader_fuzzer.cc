// Fuzz target: the CSV readers (voltage tables and measured traces).
//
// The first byte picks what is asked of the text (which columns, whether
// the trace's voltage is required); the rest is the file's contents.
//
// Contract checked: only InputError leaves the readers; what they return
// holds only numbers of the supported magnitude (input_limits.h), a table's
// columns are as long as its row list, and a trace's times increase
// strictly (from any first time: the recorder's clock, trace_csv.h).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "csv.h"
#include "errors.h"
#include "input_limits.h"
#include "trace_csv.h"

namespace {

using stickslip::cli::InputError;

void Check(bool ok) {
  if (!ok) std::abort();
}

void CheckNumbers(const std::vector<double>& xs) {
  for (double x : xs) Check(stickslip::cli::InSupportedMagnitude(x));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t mode = data[0];
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    std::vector<std::string> names;
    if (mode & 1) names.push_back("t");
    if (mode & 2) names.push_back("v");
    if (mode & 4) names.push_back("current");
    const stickslip::cli::CsvColumns c = stickslip::cli::ParseCsvColumns(text, names, "f.csv");
    Check(c.data.size() == names.size());
    for (const std::vector<double>& column : c.data) {
      Check(column.size() == c.lines.size());
      CheckNumbers(column);
    }
  } catch (const InputError&) {
  }
  try {
    stickslip::cli::TraceColumns columns;
    if (mode & 8) columns.channels.push_back("current");
    if (mode & 16) columns.channels.push_back("angle");
    columns.voltage = (mode & 32) != 0;
    const stickslip::identify::Trace trace =
        stickslip::cli::ParseTraceCsv(text, "t.csv", columns);
    Check(!trace.t.empty());
    for (size_t i = 1; i < trace.t.size(); ++i) Check(trace.t[i] > trace.t[i - 1]);
    Check(trace.has_current() || trace.has_angle());
    for (const std::vector<double>* xs : {&trace.t, &trace.current, &trace.angle, &trace.voltage}) {
      CheckNumbers(*xs);
    }
    // What is written reads back as the same numbers.
    stickslip::cli::TraceColumns all;
    all.voltage = trace.has_voltage();
    const stickslip::identify::Trace again =
        stickslip::cli::ParseTraceCsv(stickslip::cli::TraceToCsv(trace), "again.csv", all);
    Check(again.t == trace.t && again.current == trace.current && again.angle == trace.angle &&
          again.voltage == trace.voltage);
  } catch (const InputError&) {
  }
  return 0;
}

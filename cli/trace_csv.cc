#include "trace_csv.h"

#include <algorithm>

#include "csv.h"
#include "errors.h"
#include "input_limits.h"

namespace stickslip::cli {

identify::Trace ParseTraceCsv(const std::string& text, const std::string& display_name,
                              const TraceColumns& columns) {
  // The header first (this also checks every row's field count).
  const CsvColumns header_only = ParseCsvColumns(text, {}, display_name);
  const std::vector<std::string>& header = header_only.header;
  std::vector<std::string> names = {"t"};
  if (columns.channels.empty()) {
    for (const char* ch : {"current", "angle"}) {
      if (std::find(header.begin(), header.end(), ch) != header.end()) names.push_back(ch);
    }
    if (names.size() == 1) {
      // Let the reader report the missing column with a suggestion.
      ParseCsvColumns(text, {"t", "current"}, display_name);
      throw InputError("no column \"current\" or \"angle\" in the header", display_name);
    }
  } else {
    for (const std::string& ch : columns.channels) names.push_back(ch);
  }
  if (columns.voltage) names.push_back("voltage");
  CsvColumns table = ParseCsvColumns(text, names, display_name);
  CheckTimesIncrease(table, 0, "t", display_name);

  identify::Trace trace;
  for (size_t k = 0; k < names.size(); ++k) {
    std::vector<double>& data = table.data[k];
    if (names[k] == "t") trace.t = std::move(data);
    if (names[k] == "current") trace.current = std::move(data);
    if (names[k] == "angle") trace.angle = std::move(data);
    if (names[k] == "voltage") trace.voltage = std::move(data);
  }
  if (trace.t.empty()) {
    throw InputError("no data rows after the header", display_name);
  }
  return trace;
}

identify::Trace ReadTraceCsv(const std::filesystem::path& path, const std::string& display_name,
                             const TraceColumns& columns) {
  return ParseTraceCsv(ReadInputFile(path, kMaxDataFileBytes, display_name), display_name,
                       columns);
}

std::string TraceToCsv(const identify::Trace& trace) {
  std::string s = "t";
  if (trace.has_current()) s += ",current";
  if (trace.has_angle()) s += ",angle";
  if (trace.has_voltage()) s += ",voltage";
  s += "\n";
  s.reserve(trace.size() * 64 + s.size());
  for (size_t i = 0; i < trace.size(); ++i) {
    s += FormatNumber(trace.t[i]);
    if (trace.has_current()) s += "," + FormatNumber(trace.current[i]);
    if (trace.has_angle()) s += "," + FormatNumber(trace.angle[i]);
    if (trace.has_voltage()) s += "," + FormatNumber(trace.voltage[i]);
    s += "\n";
  }
  return s;
}

}  // namespace stickslip::cli

#include "csv.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "errors.h"
#include "suggest.h"

namespace stickslip::cli {

namespace {

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string Unquote(const std::string& s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

// Strict decimal parse: the whole field must be a finite number.
bool ParseFiniteDouble(const std::string& field, double* out) {
  const char* begin = field.data();
  const char* end = field.data() + field.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars rejects '+'
  if (begin == end) return false;
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, x);
  if (ec != std::errc() || ptr != end || !std::isfinite(x)) return false;
  *out = x;
  return true;
}

}  // namespace

CsvColumns ParseCsvColumns(const std::string& text,
                           const std::vector<std::string>& names,
                           const std::string& display_name) {
  CsvColumns out;
  out.data.resize(names.size());
  std::vector<size_t> index(names.size());
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::string where = display_name + ":" + std::to_string(line_number);
    std::vector<std::string> fields = SplitFields(line);
    if (!have_header) {
      for (std::string& f : fields) f = Unquote(f);
      out.header = fields;
      for (size_t k = 0; k < names.size(); ++k) {
        size_t i = 0;
        while (i < fields.size() && fields[i] != names[k]) ++i;
        if (i == fields.size()) {
          throw InputError("no column \"" + names[k] + "\" in the header" +
                               SuggestionSuffix(names[k], fields),
                           where);
        }
        index[k] = i;
      }
      have_header = true;
      continue;
    }
    if (fields.size() != out.header.size()) {
      throw InputError("expected " + std::to_string(out.header.size()) +
                           " comma-separated fields (as in the header), got " +
                           std::to_string(fields.size()),
                       where);
    }
    for (size_t k = 0; k < names.size(); ++k) {
      const std::string& field = fields[index[k]];
      double x = 0.0;
      if (!ParseFiniteDouble(field, &x)) {
        throw InputError("column \"" + names[k] + "\": \"" + field +
                             "\" is not a finite number",
                         where);
      }
      out.data[k].push_back(x);
    }
    out.lines.push_back(line_number);
  }
  if (!have_header) {
    throw InputError("empty file: expected a header row naming the columns",
                     display_name);
  }
  return out;
}

CsvColumns ReadCsvColumns(const std::filesystem::path& path,
                          const std::vector<std::string>& names,
                          const std::string& display_name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read file", display_name);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError("error while reading file", display_name);
  return ParseCsvColumns(text.str(), names, display_name);
}

std::filesystem::path ResolveDataFile(const std::string& field, const std::string& given,
                                      const std::filesystem::path& job_dir) {
  namespace fs = std::filesystem;
  const fs::path p(given);
  if (p.is_absolute()) {
    if (fs::is_regular_file(p)) return p;
  } else {
    const fs::path beside_job = (job_dir / p).lexically_normal();
    if (fs::is_regular_file(beside_job)) return beside_job;
    if (fs::is_regular_file(p)) return p.lexically_normal();
  }
  const std::string looked =
      p.is_absolute() ? ""
                      : " (looked in \"" + (job_dir.empty() ? fs::path(".") : job_dir).string() +
                            "\" and in the working directory)";
  throw InputError(field + " = \"" + given + "\": file not found" + looked);
}

void ReadTimeSeriesCsv(const std::filesystem::path& path,
                       const std::string& display_name,
                       const std::string& time_column,
                       const std::string& value_column,
                       std::vector<double>* times,
                       std::vector<double>* values) {
  CsvColumns table =
      ReadCsvColumns(path, {time_column, value_column}, display_name);
  const std::vector<double>& t = table.data[0];
  if (t.size() < 2) {
    throw InputError("need at least 2 data rows, got " + std::to_string(t.size()),
                     display_name);
  }
  for (size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      throw InputError("column \"" + time_column + "\": time " +
                           FormatNumber(t[i]) +
                           " is not greater than the previous time " +
                           FormatNumber(t[i - 1]) +
                           " (times must be strictly increasing)",
                       display_name + ":" + std::to_string(table.lines[i]));
    }
  }
  *times = std::move(table.data[0]);
  *values = std::move(table.data[1]);
}

}  // namespace stickslip::cli

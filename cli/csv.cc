#include "csv.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>
#include <system_error>

#include "errors.h"
#include "input_limits.h"
#include "message.h"
#include "suggest.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

std::string_view Trim(std::string_view s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return {};
  const size_t end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma == std::string_view::npos
                                                 ? std::string_view::npos
                                                 : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string Unquote(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') {
    return std::string(s.substr(1, s.size() - 2));
  }
  return std::string(s);
}

// Strict decimal parse of a whole field: [+-] digits [. digits] [(e|E)
// [+-] digits], with digits on at least one side of the point ("1",
// "-0.5", ".5", "5.", "+2e-3"); no "inf", "nan", hexadecimal or a second
// sign. Returns "" and sets *out, or the reason the field is not a usable
// number.
std::string ParseNumberField(std::string_view field, double* out) {
  const char* begin = field.data();
  const char* end = field.data() + field.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars takes no '+'
  if (field.find_first_not_of("0123456789+-.eE") != std::string_view::npos ||
      field.substr(0, 2) == "+-") {
    return "is not a finite number";
  }
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, x);
  if (ptr != end) return "is not a finite number";
  if (ec == std::errc::result_out_of_range) {
    // Overflow to infinity, or underflow below the smallest double.
    bool nonzero_mantissa = false;
    for (const char* p = begin; p != end && *p != 'e' && *p != 'E'; ++p) {
      nonzero_mantissa = nonzero_mantissa || (*p >= '1' && *p <= '9');
    }
    const size_t e = field.find_first_of("eE");
    const bool negative_exponent = e != std::string_view::npos && e + 1 < field.size() &&
                                   field[e + 1] == '-';
    return nonzero_mantissa && negative_exponent ? "is too small for a double (it underflows)"
                                                 : "is not a finite number";
  }
  if (ec != std::errc() || !std::isfinite(x)) return "is not a finite number";
  if (!InSupportedMagnitude(x)) {
    return std::string("is outside the supported range of numbers (") + kMagnitudeRule + ")";
  }
  *out = x;
  return "";
}

// The next line of `text` from *pos (without its '\n'); false at the end.
bool NextLine(std::string_view text, size_t* pos, std::string_view* line) {
  if (*pos >= text.size()) return false;
  const size_t newline = text.find('\n', *pos);
  const size_t end = newline == std::string_view::npos ? text.size() : newline;
  *line = text.substr(*pos, end - *pos);
  *pos = end + 1;
  return true;
}

}  // namespace

CsvColumns ParseCsvColumns(const std::string& text, const std::vector<std::string>& names,
                           const std::string& display_name) {
  CsvColumns out;
  out.data.resize(names.size());
  std::vector<size_t> index(names.size());
  std::string_view rest(text);
  // A UTF-8 byte-order mark (spreadsheet exports write one) is not part of
  // the first column's name.
  if (rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);
  size_t pos = 0;
  std::string_view line;
  int line_number = 0;
  bool have_header = false;
  long rows = 0;
  while (NextLine(rest, &pos, &line)) {
    ++line_number;
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::string where = display_name + ":" + std::to_string(line_number);
    // Counted before the split: a line of 10^7 empty fields would hold
    // gigabytes as views and names.
    const size_t commas = static_cast<size_t>(std::count(line.begin(), line.end(), ','));
    if (commas >= kMaxCsvColumns) {
      throw InputError(std::to_string(commas + 1) + " comma-separated fields; at most " +
                           std::to_string(kMaxCsvColumns) + " columns",
                       where);
    }
    const std::vector<std::string_view> fields = SplitFields(line);
    if (!have_header) {
      for (std::string_view f : fields) out.header.push_back(Unquote(f));
      const auto begin = out.header.begin(), end = out.header.end();
      for (size_t k = 0; k < names.size(); ++k) {
        const auto first = std::find(begin, end, names[k]);
        if (first == end) {
          throw InputError("no column " + Quoted(names[k]) + " in the header" +
                               SuggestionSuffix(names[k], out.header),
                           where);
        }
        // A second column of the name would make the reading ambiguous.
        const auto second = std::find(first + 1, end, names[k]);
        if (second != end) {
          throw InputError("column " + Quoted(names[k]) + " appears twice in the header (columns " +
                               std::to_string(first - begin + 1) + " and " +
                               std::to_string(second - begin + 1) + ")",
                           where);
        }
        index[k] = static_cast<size_t>(first - begin);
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
    if (++rows > kMaxCsvRows) {
      throw InputError("more than " + std::to_string(kMaxCsvRows) + " data rows", where);
    }
    for (size_t k = 0; k < names.size(); ++k) {
      const std::string_view field = fields[index[k]];
      double x = 0.0;
      const std::string problem = ParseNumberField(field, &x);
      if (!problem.empty()) {
        throw InputError("column " + Quoted(names[k]) + ": " + Quoted(field) + " " + problem,
                         where);
      }
      out.data[k].push_back(x);
    }
    out.lines.push_back(line_number);
  }
  if (!have_header) {
    throw InputError("empty file: expected a header row naming the columns", display_name);
  }
  return out;
}

std::string ReadInputFile(const fs::path& path, size_t max_bytes,
                          const std::string& display_name) {
  // Non-blocking: opening a pipe that no process writes to returns at once.
  struct File {
    int fd;
    ~File() {
      if (fd >= 0) ::close(fd);
    }
  } file{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  const int fd = file.fd;
  if (fd < 0) {
    throw InputError("cannot read file: " + std::string(std::strerror(errno)), display_name);
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    throw InputError("is a directory, not a file", display_name);
  }
  const bool regular = S_ISREG(st.st_mode);
  std::string text;
  char buffer[1 << 16];
  while (true) {
    // A pipe or device (a job from `<(generate)`, a named pipe) must
    // deliver within kMaxInputWaitMs of each read.
    if (!regular) {
      struct pollfd p {fd, POLLIN, 0};
      const int ready = ::poll(&p, 1, kMaxInputWaitMs);
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) {
        throw InputError("no data for " + std::to_string(kMaxInputWaitMs / 1000) +
                             " s (a pipe or device nothing writes to)",
                         display_name);
      }
    }
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) {
      throw InputError("error while reading file: " + std::string(std::strerror(errno)),
                       display_name);
    }
    if (n == 0) break;
    if (text.size() + static_cast<size_t>(n) > max_bytes) {
      throw InputError("larger than " + std::to_string(max_bytes >> 20) +
                           " MiB, the limit for this kind of file",
                       display_name);
    }
    text.append(buffer, static_cast<size_t>(n));
  }
  return text;
}

fs::path ResolveDataFile(const std::string& field, const std::string& given,
                         const fs::path& job_dir) {
  const fs::path p(given);
  std::vector<fs::path> candidates;
  if (p.is_absolute()) {
    candidates.push_back(p);
  } else {
    candidates.push_back((job_dir / p).lexically_normal());
    candidates.push_back(p.lexically_normal());
  }
  // The first place where something exists decides; a path that cannot
  // even be looked up (too long, a loop of symbolic links, no permission)
  // is reported as such, not as "not found".
  const std::string prefix = field + " = " + Quoted(given, 2 * kQuotedChars) + ": ";
  for (const fs::path& candidate : candidates) {
    std::error_code ec;
    const fs::file_status status = fs::status(candidate, ec);
    if (ec && ec != std::errc::no_such_file_or_directory &&
        ec != std::errc::not_a_directory) {
      throw InputError(prefix + "cannot look it up: " + ec.message());
    }
    if (!fs::exists(status)) continue;
    if (fs::is_directory(status)) throw InputError(prefix + "is a directory, not a file");
    if (!fs::is_regular_file(status)) {
      throw InputError(prefix + "is not a regular file (a device, pipe or socket)");
    }
    return candidate;
  }
  const std::string looked =
      p.is_absolute() ? ""
                      : " (looked in " +
                            Quoted((job_dir.empty() ? fs::path(".") : job_dir).string(),
                                   2 * kQuotedChars) +
                            " and in the working directory)";
  throw InputError(prefix + "file not found" + looked);
}

void CheckTimesIncrease(const CsvColumns& table, size_t column, const std::string& name,
                        const std::string& display_name) {
  const std::vector<double>& t = table.data[column];
  for (size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      throw InputError("column " + Quoted(name) + ": time " + FormatNumber(t[i]) +
                           " is not greater than the previous time " + FormatNumber(t[i - 1]) +
                           " (times must be strictly increasing)",
                       display_name + ":" + std::to_string(table.lines[i]));
    }
  }
}

void ReadTimeSeriesCsv(const fs::path& path, const std::string& display_name,
                       const std::string& time_column, const std::string& value_column,
                       std::vector<double>* times, std::vector<double>* values) {
  CsvColumns table = ParseCsvColumns(ReadInputFile(path, kMaxDataFileBytes, display_name),
                                     {time_column, value_column}, display_name);
  if (table.lines.size() < 2) {
    throw InputError("need at least 2 data rows, got " + std::to_string(table.lines.size()),
                     display_name);
  }
  CheckTimesIncrease(table, 0, time_column, display_name);
  *times = std::move(table.data[0]);
  *values = std::move(table.data[1]);
}

}  // namespace stickslip::cli

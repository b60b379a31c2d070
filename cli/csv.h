// cli/csv.h — a small, strict reader for numeric CSV tables (voltage records).
//
// Format: an optional run of comment lines starting with '#', then a header
// row of column names, then data rows; fields separated by commas, spaces
// around a field ignored, a name may be enclosed in double quotes; blank
// lines are skipped, CRLF line ends accepted, a leading UTF-8 byte-order
// mark ignored. Every data row must have as many fields as the header, and
// a requested column must be named once in it.
// Requested columns must hold decimal numbers ([+-]digits[.digits][e[+-]digits],
// no nan or inf) of a supported magnitude (input_limits.h). At most kMaxCsvRows
// data rows. Errors name the file, the line and the column, with quoted
// text shortened and escaped (message.h).
#ifndef STICKSLIP_CLI_CSV_H_
#define STICKSLIP_CLI_CSV_H_

#include <filesystem>
#include <string>
#include <vector>

#include "stickslip/format.h"

namespace stickslip::cli {

struct CsvColumns {
  std::vector<std::string> header;        // all column names, in file order
  std::vector<std::vector<double>> data;  // one vector per requested column
  std::vector<int> lines;                 // file line number of each row
};

// Reads the columns `names` from `text`; `display_name` is used in errors.
// Throws InputError (located at "<display_name>:<line>") on any problem.
CsvColumns ParseCsvColumns(const std::string& text, const std::vector<std::string>& names,
                           const std::string& display_name);

// The contents of `path`, read to the end but not beyond `max_bytes`.
// Throws InputError located at `display_name`: the file cannot be opened
// (with the system's reason), is a directory, cannot be read, is longer
// than max_bytes (so /dev/zero is an error, not an endless read), or is a
// pipe or device that delivers nothing for kMaxInputWaitMs.
std::string ReadInputFile(const std::filesystem::path& path, size_t max_bytes,
                          const std::string& display_name);

// Where a data file named in a job file is: `given` as written in the job
// (field `field`, e.g. "voltage.csv" or "experiments[1].trace"), an absolute
// path, or a path relative to `job_dir` (the job file's directory) or, failing
// that, to the working directory. Returns the path found (lexically
// normalised when relative). The first of these places where anything
// exists decides. Throws InputError
//   <field> = "<given>": file not found (looked in "<job_dir>" and in the working directory)
// when nothing is at any of them, and "... is a directory, not a file",
// "... is not a regular file ...", "cannot look up ...: File name too
// long" (or a loop of symbolic links, no permission) otherwise.
std::filesystem::path ResolveDataFile(const std::string& field, const std::string& given,
                                      const std::filesystem::path& job_dir);

// Throws InputError located at "<display_name>:<line>" unless the values of
// the requested column `column` (named `name`) of `table` strictly increase.
void CheckTimesIncrease(const CsvColumns& table, size_t column, const std::string& name,
                        const std::string& display_name);

// Reads (at most kMaxDataFileBytes of `path`) a (time, value) pair of
// columns: times strictly increasing, at least two rows.
void ReadTimeSeriesCsv(const std::filesystem::path& path, const std::string& display_name,
                       const std::string& time_column, const std::string& value_column,
                       std::vector<double>* times, std::vector<double>* values);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_CSV_H_

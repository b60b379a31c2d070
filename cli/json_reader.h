// cli/json_reader.h — strict reading of JSON job files, and the two number
// conversions every result writer shares.
//
// Every object of a job file is read through a JsonObject. Each accessor
// records the key it asks for as valid, whether or not the key is present;
// CheckNoUnknownKeys() then rejects any key nobody asked for, suggesting the
// closest valid one, so a typo can never fall back to a default silently.
// Type errors name the field by its dotted path ("solver.rtol") and show the
// offending value.
#ifndef STICKSLIP_CLI_JSON_READER_H_
#define STICKSLIP_CLI_JSON_READER_H_

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace stickslip::cli {

// Insertion-ordered JSON: result files list "job", "ok", "message" first,
// and errors about a file are reported in the order of its keys.
using Json = nlohmann::ordered_json;

// Parses `text` (the contents of a file). Throws InputError, located at
// "<display_name>:<line>:<column>" for malformed JSON (a number that
// overflows a double included) and a NUL byte, at "<display_name>" for text
// longer than kMaxJobFileBytes, nesting deeper than kMaxJsonDepth, an object
// with more than kMaxObjectKeys keys, a duplicate key and a number that
// underflows to 0 (input_limits.h). These are checked as nlohmann's
// iterative SAX parser builds the document, so no input reaches the
// recursive parts of the library (copy, print, destroy) with a depth that
// could exhaust the stack.
Json ParseJsonText(const std::string& text, const std::string& display_name);

// A JSON value shown in a message: compact JSON (numbers as FormatNumber
// writes them), printable (message.h), cut at 40 characters with "…". Reads
// no more of the value than it shows.
std::string Abbreviate(const Json& value);

// JSON has no NaN or infinity: a non-finite double is written as null
// (a standard error of an unidentifiable parameter, an unbounded limit).
Json NumberOrNull(double x);
// The inverse when reading a result back: null is NaN. Throws
// Json::exception if `value` is neither a number nor null.
double NumberOrNaN(const Json& value);

class JsonObject {
 public:
  // `value` must outlive this reader. `path` is the dotted path of the object
  // ("" for the top level). Throws InputError if `value` is not an object.
  JsonObject(const Json& value, std::string path);

  // "solver.rtol" for key "rtol" in object "solver"; "mu" at top level.
  std::string FieldName(const std::string& key) const;
  const std::string& path() const { return path_; }

  // Marks `key` as valid; true if present.
  bool Has(const std::string& key);
  // Marks `key` as valid; the raw value or nullptr if absent.
  const Json* Get(const std::string& key);

  // Typed optional reads: leave *out unchanged and return false when absent;
  // throw InputError for a wrong type.
  // A number of supported magnitude (0 or 1e-100 <= |x| <= 1e100,
  // input_limits.h); "l = 1e+308: outside the supported range ..." otherwise.
  bool ReadNumber(const std::string& key, double* out);
  // An integral number in [min_value, max_value] (1e6 counts as integral),
  // compared in its own JSON type: an unsigned 2^63 or a double >= 2^63 is
  // out of range, never wrapped or converted with undefined behaviour.
  bool ReadInteger(const std::string& key, long* out, long min_value,
                   long max_value);
  bool ReadBool(const std::string& key, bool* out);
  bool ReadString(const std::string& key, std::string* out);
  // Every element a number of supported magnitude, as ReadNumber.
  bool ReadNumberArray(const std::string& key, std::vector<double>* out);
  // An array of strings ("field \"k\" must be an array of parameter names").
  bool ReadNames(const std::string& key, std::vector<std::string>* out);
  // One of `choices`; anything else is an error with a suggestion.
  bool ReadChoice(const std::string& key, const std::vector<std::string>& choices,
                  std::string* out);
  // A nested object, or nullopt when absent.
  std::optional<JsonObject> ReadObject(const std::string& key);

  // The keys present, in file order; the keys asked for so far.
  std::vector<std::string> Keys() const;
  const std::vector<std::string>& known() const { return known_; }

  // Throws InputError for the first key (in file order) that no accessor
  // asked for, with the closest valid key suggested.
  void CheckNoUnknownKeys() const;

  // Throws InputError "field "x" must be <what>, got <value>".
  [[noreturn]] void TypeError(const std::string& key,
                              const std::string& what) const;

 private:
  const Json* value_;
  std::string path_;
  std::vector<std::string> known_;
};

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JSON_READER_H_

#include "json_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

#include "errors.h"
#include "input_limits.h"
#include "message.h"
#include "stickslip/format.h"
#include "suggest.h"

namespace stickslip::cli {

namespace {

// nlohmann's messages read "[json.exception.parse_error.101] parse error at
// line 3, column 15: syntax error while parsing ..."; keep the part after
// the position, since the position is reported in our own "file:line:col".
// The part quotes the last token read, which may be the rest of the file.
std::string ParseErrorReason(const std::string& what) {
  const size_t column = what.find("column ");
  size_t colon = column == std::string::npos ? std::string::npos
                                             : what.find(": ", column);
  std::string reason;
  if (colon == std::string::npos) {
    const size_t bracket = what.find("] ");
    reason = bracket == std::string::npos ? what : what.substr(bracket + 2);
  } else {
    reason = what.substr(colon + 2);
  }
  return Printable(reason, 2 * kQuotedChars);
}

// "<name>:<line>:<column>" of the 1-based byte offset `byte` of `text`.
std::string Position(const std::string& text, size_t byte, const std::string& name) {
  byte = std::min<size_t>(byte == 0 ? 1 : byte, text.size() + 1);
  size_t line = 1, line_start = 0;
  for (size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return name + ":" + std::to_string(line) + ":" + std::to_string(byte - line_start);
}

// Builds the document of a job file with nlohmann's own SAX document builder
// (whose parser is iterative: no input can exhaust the stack here), checking
// on the way the nesting depth, keys per object, duplicate keys and numbers
// that underflow to zero. Records the first problem and stops the parse.
class CheckedParse : public nlohmann::detail::json_sax_dom_parser<Json> {
  using Base = nlohmann::detail::json_sax_dom_parser<Json>;

 public:
  explicit CheckedParse(Json* root) : Base(*root, /*allow_exceptions_=*/false) {}

  bool number_float(number_float_t value, const string_t& literal) {
    // strtod turns 1e-400 into 0 (or a denormal): a value that is not the
    // one written. A literal is zero only if every mantissa digit is.
    if (value == 0.0) {
      for (char ch : literal) {
        if (ch == 'e' || ch == 'E') break;
        if (ch >= '1' && ch <= '9') {
          return Fail("the number " + Printable(literal) +
                      " is too small for a double (it underflows to 0)");
        }
      }
    }
    return Base::number_float(value, literal);
  }
  bool start_object(std::size_t n) {
    open_.emplace_back();
    return Enter() && Base::start_object(n);
  }
  bool key(string_t& key) {
    std::set<std::string>& keys = open_.back();
    if (!keys.insert(key).second) return Fail("duplicate key " + Quoted(key));
    if (keys.size() > kMaxObjectKeys) {
      return Fail("an object with more than " + std::to_string(kMaxObjectKeys) + " keys");
    }
    return Base::key(key);
  }
  bool end_object() {
    open_.pop_back();
    --depth_;
    return Base::end_object();
  }
  bool start_array(std::size_t n) { return Enter() && Base::start_array(n); }
  bool end_array() {
    --depth_;
    return Base::end_array();
  }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& e) {
    syntax_error_ = true;
    error_ = std::string("invalid JSON: ") + ParseErrorReason(e.what());
    error_byte_ = position;
    return false;
  }

  const std::string& error() const { return error_; }
  bool syntax_error() const { return syntax_error_; }
  size_t error_byte() const { return error_byte_; }

 private:
  bool Enter() {
    if (++depth_ > kMaxJsonDepth) {
      return Fail("arrays and objects nested deeper than " + std::to_string(kMaxJsonDepth) +
                  " levels");
    }
    return true;
  }
  bool Fail(std::string message) {
    error_ = std::move(message);
    return false;
  }

  int depth_{0};
  std::vector<std::set<std::string>> open_;
  std::string error_;
  bool syntax_error_{false};
  size_t error_byte_{0};
};

// Appends a compact, bounded rendering of `value` to *out (JSON syntax,
// numbers as FormatNumber writes them); stops once *out is longer than
// `limit`. Recursion is bounded by kMaxJsonDepth (checked at parse).
void AppendAbbreviated(const Json& value, size_t limit, std::string* out) {
  if (out->size() > limit) return;
  switch (value.type()) {
    case Json::value_t::object: {
      *out += "{";
      bool first = true;
      for (auto it = value.begin(); it != value.end() && out->size() <= limit; ++it) {
        if (!first) *out += ",";
        first = false;
        *out += Quoted(it.key(), limit) + ":";
        AppendAbbreviated(it.value(), limit, out);
      }
      *out += "}";
      break;
    }
    case Json::value_t::array: {
      *out += "[";
      for (size_t i = 0; i < value.size() && out->size() <= limit; ++i) {
        if (i > 0) *out += ",";
        AppendAbbreviated(value[i], limit, out);
      }
      *out += "]";
      break;
    }
    case Json::value_t::string:
      *out += Quoted(value.get_ref<const std::string&>(), limit);
      break;
    case Json::value_t::number_integer:
      *out += std::to_string(value.get<std::int64_t>());
      break;
    case Json::value_t::number_unsigned:
      *out += std::to_string(value.get<std::uint64_t>());
      break;
    case Json::value_t::number_float:
      *out += FormatNumber(value.get<double>());
      break;
    case Json::value_t::boolean:
      *out += value.get<bool>() ? "true" : "false";
      break;
    default:
      *out += "null";
      break;
  }
}

// Throws unless x is finite and of a supported magnitude (input_limits.h).
void CheckSupportedNumber(const std::string& field, double x) {
  if (!InSupportedMagnitude(x)) {
    throw InputError(field + " = " + FormatNumber(x) + ": outside the supported range of numbers (" +
                     kMagnitudeRule + ")");
  }
}

// o's value at `key` (asked for, as every accessor does), or nullptr if
// absent; throws o.TypeError(key, what) if `is` is false of it.
const Json* Typed(JsonObject& o, const std::string& key, bool (*is)(const Json&),
                  const std::string& what) {
  const Json* v = o.Get(key);
  if (v != nullptr && !is(*v)) o.TypeError(key, what);
  return v;
}

bool IsNumber(const Json& j) { return j.is_number(); }
bool IsString(const Json& j) { return j.is_string(); }
bool IsArray(const Json& j) { return j.is_array(); }
bool IsBool(const Json& j) { return j.is_boolean(); }
bool IsNames(const Json& j) { return IsArray(j) && std::all_of(j.begin(), j.end(), IsString); }

}  // namespace

Json NumberOrNull(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

double NumberOrNaN(const Json& value) {
  return value.is_null() ? std::numeric_limits<double>::quiet_NaN() : value.get<double>();
}

Json ParseJsonText(const std::string& text, const std::string& display_name) {
  if (text.size() > kMaxJobFileBytes) {
    throw InputError("larger than " + std::to_string(kMaxJobFileBytes >> 20) +
                         " MiB: not a job file",
                     display_name);
  }
  // nlohmann's lexer takes a NUL byte for the end of the input, so that
  // anything after one would be ignored.
  if (const size_t nul = text.find('\0'); nul != std::string::npos) {
    throw InputError("invalid JSON: a NUL byte (\\x00) in the text",
                     Position(text, nul + 1, display_name));
  }
  Json document;
  CheckedParse parse(&document);
  if (!Json::sax_parse(text, &parse)) {
    throw InputError(parse.error(), parse.syntax_error()
                                        ? Position(text, parse.error_byte(), display_name)
                                        : display_name);
  }
  return document;
}

std::string Abbreviate(const Json& value) {
  constexpr size_t kShown = 40;
  std::string s;
  AppendAbbreviated(value, kShown, &s);
  return Printable(s, kShown);
}

JsonObject::JsonObject(const Json& value, std::string path)
    : value_(&value), path_(std::move(path)) {
  if (!value.is_object()) {
    if (path_.empty()) {
      throw InputError("the job must be a JSON object ({...}), got " +
                       Abbreviate(value));
    }
    throw InputError("field \"" + path_ + "\" must be an object, got " +
                     Abbreviate(value));
  }
}

std::string JsonObject::FieldName(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool JsonObject::Has(const std::string& key) {
  return Get(key) != nullptr;
}

const Json* JsonObject::Get(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
    known_.push_back(key);
  }
  const auto it = value_->find(key);
  return it == value_->end() ? nullptr : &*it;
}

void JsonObject::TypeError(const std::string& key,
                           const std::string& what) const {
  const auto it = value_->find(key);
  const std::string got = it == value_->end() ? "nothing" : Abbreviate(*it);
  throw InputError("field \"" + FieldName(key) + "\" must be " + what +
                   ", got " + got);
}

bool JsonObject::ReadNumber(const std::string& key, double* out) {
  const Json* v = Typed(*this, key, IsNumber, "a number");
  if (v == nullptr) return false;
  const double x = v->get<double>();
  CheckSupportedNumber(FieldName(key), x);
  *out = x;
  return true;
}

bool JsonObject::ReadInteger(const std::string& key, long* out, long min_value,
                             long max_value) {
  const Json* v = Typed(*this, key, IsNumber, "an integer");
  if (v == nullptr) return false;
  // Each JSON number kind compared in its own type: a double at or beyond
  // 2^63 has no long value, and an unsigned 2^63 must not wrap.
  bool in_range = false;
  long value = 0;
  if (v->is_number_unsigned()) {
    const std::uint64_t u = v->get<std::uint64_t>();
    in_range = max_value >= 0 && u <= static_cast<std::uint64_t>(max_value) &&
               (min_value <= 0 || u >= static_cast<std::uint64_t>(min_value));
    if (in_range) value = static_cast<long>(u);
  } else if (v->is_number_integer()) {
    const std::int64_t i = v->get<std::int64_t>();
    in_range = i >= min_value && i <= max_value;
    if (in_range) value = static_cast<long>(i);
  } else {
    const double x = v->get<double>();
    if (!(std::floor(x) == x)) TypeError(key, "an integer");
    constexpr double kTwo63 = 9223372036854775808.0;  // 2^63: no long
    if (x >= -kTwo63 && x < kTwo63) {
      const long i = static_cast<long>(x);
      in_range = i >= min_value && i <= max_value;
      if (in_range) value = i;
    }
  }
  if (!in_range) {
    throw InputError(FieldName(key) + " = " + Abbreviate(*v) + ": must be an integer in [" +
                     std::to_string(min_value) + ", " + std::to_string(max_value) + "]");
  }
  *out = value;
  return true;
}

bool JsonObject::ReadBool(const std::string& key, bool* out) {
  const Json* v = Typed(*this, key, IsBool, "true or false");
  if (v != nullptr) *out = v->get<bool>();
  return v != nullptr;
}

bool JsonObject::ReadString(const std::string& key, std::string* out) {
  const Json* v = Typed(*this, key, IsString, "a string");
  if (v != nullptr) *out = v->get<std::string>();
  return v != nullptr;
}

bool JsonObject::ReadNumberArray(const std::string& key,
                                 std::vector<double>* out) {
  const Json* v = Typed(*this, key, IsArray, "an array of numbers");
  if (v == nullptr) return false;
  std::vector<double> values;
  values.reserve(v->size());
  for (size_t i = 0; i < v->size(); ++i) {
    const Json& item = (*v)[i];
    const std::string name = FieldName(key) + "[" + std::to_string(i) + "]";
    if (!item.is_number()) {
      throw InputError("field \"" + name + "\" must be a number, got " +
                       Abbreviate(item));
    }
    const double x = item.get<double>();
    CheckSupportedNumber(name, x);
    values.push_back(x);
  }
  *out = std::move(values);
  return true;
}

bool JsonObject::ReadNames(const std::string& key, std::vector<std::string>* out) {
  const Json* v = Typed(*this, key, IsNames, "an array of parameter names");
  if (v != nullptr) *out = v->get<std::vector<std::string>>();
  return v != nullptr;
}

bool JsonObject::ReadChoice(const std::string& key,
                            const std::vector<std::string>& choices,
                            std::string* out) {
  const Json* v = Typed(*this, key, IsString, "one of " + QuotedList(choices));
  if (v == nullptr) return false;
  const std::string& s = v->get_ref<const std::string&>();
  if (std::find(choices.begin(), choices.end(), s) == choices.end()) {
    throw InputError(FieldName(key) + " = " + Quoted(s) + ": unknown value" +
                     SuggestionSuffix(s, choices));
  }
  *out = s;
  return true;
}

std::optional<JsonObject> JsonObject::ReadObject(const std::string& key) {
  const Json* v = Get(key);
  if (v == nullptr) return std::nullopt;
  return JsonObject(*v, FieldName(key));
}

std::vector<std::string> JsonObject::Keys() const {
  std::vector<std::string> keys;
  for (auto it = value_->begin(); it != value_->end(); ++it) keys.push_back(it.key());
  return keys;
}

void JsonObject::CheckNoUnknownKeys() const {
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    const std::string& key = it.key();
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    std::string message = "unknown key " + Quoted(key);
    if (!path_.empty()) message += " in \"" + path_ + "\"";
    const std::string match = ClosestMatch(key, known_);
    if (!match.empty()) {
      message += " (did you mean \"" + match + "\"?)";
    } else {
      message += " (valid keys: " + QuotedList(known_) + ")";
    }
    throw InputError(message);
  }
}

}  // namespace stickslip::cli

#include "json_reader.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "errors.h"
#include "suggest.h"

namespace stickslip::cli {

namespace {

// nlohmann's messages read "[json.exception.parse_error.101] parse error at
// line 3, column 15: syntax error while parsing ..."; keep the part after
// the position, since the position is reported in our own "file:line:col".
std::string ParseErrorReason(const std::string& what) {
  const size_t column = what.find("column ");
  size_t colon = column == std::string::npos ? std::string::npos
                                             : what.find(": ", column);
  if (colon == std::string::npos) {
    const size_t bracket = what.find("] ");
    return bracket == std::string::npos ? what : what.substr(bracket + 2);
  }
  return what.substr(colon + 2);
}

}  // namespace

Json NumberOrNull(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

double NumberOrNaN(const Json& value) {
  return value.is_null() ? std::numeric_limits<double>::quiet_NaN() : value.get<double>();
}

Json ParseJsonText(const std::string& text, const std::string& display_name) {
  // Duplicate keys would silently keep the last value; reject them. The
  // callback sees object starts and ends and every key in between.
  std::vector<std::set<std::string>> open_objects;
  auto check_duplicates = [&](int /*depth*/, Json::parse_event_t event,
                              Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
        open_objects.emplace_back();
        break;
      case Json::parse_event_t::object_end:
        if (!open_objects.empty()) open_objects.pop_back();
        break;
      case Json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        if (!open_objects.empty() && !open_objects.back().insert(key).second) {
          throw InputError("duplicate key \"" + key + "\"", display_name);
        }
        break;
      }
      default:
        break;
    }
    return true;
  };
  try {
    return Json::parse(text, check_duplicates);
  } catch (const Json::parse_error& e) {
    // e.byte is the 1-based offset of the character that broke the parse.
    const size_t byte = std::min<size_t>(e.byte == 0 ? 1 : e.byte, text.size() + 1);
    size_t line = 1, line_start = 0;
    for (size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    const size_t column = byte - line_start;
    throw InputError("invalid JSON: " + ParseErrorReason(e.what()),
                     display_name + ":" + std::to_string(line) + ":" +
                         std::to_string(column));
  }
}

std::string Abbreviate(const Json& value) {
  std::string s = value.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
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
  const Json* v = Get(key);
  if (v == nullptr) return false;
  if (!v->is_number()) TypeError(key, "a number");
  const double x = v->get<double>();
  // JSON has no NaN or infinity, but 1e999 parses to infinity.
  if (!std::isfinite(x)) TypeError(key, "a finite number");
  *out = x;
  return true;
}

bool JsonObject::ReadInteger(const std::string& key, long* out, long min_value,
                             long max_value) {
  const Json* v = Get(key);
  if (v == nullptr) return false;
  if (!v->is_number()) TypeError(key, "an integer");
  const double x = v->get<double>();
  if (!(std::floor(x) == x)) TypeError(key, "an integer");
  if (x < static_cast<double>(min_value) || x > static_cast<double>(max_value)) {
    throw InputError(FieldName(key) + " = " + Abbreviate(*v) + ": must be in [" +
                     std::to_string(min_value) + ", " +
                     std::to_string(max_value) + "]");
  }
  *out = v->is_number_float() ? static_cast<long>(x) : v->get<long>();
  return true;
}

bool JsonObject::ReadBool(const std::string& key, bool* out) {
  const Json* v = Get(key);
  if (v == nullptr) return false;
  if (!v->is_boolean()) TypeError(key, "true or false");
  *out = v->get<bool>();
  return true;
}

bool JsonObject::ReadString(const std::string& key, std::string* out) {
  const Json* v = Get(key);
  if (v == nullptr) return false;
  if (!v->is_string()) TypeError(key, "a string");
  *out = v->get<std::string>();
  return true;
}

bool JsonObject::ReadNumberArray(const std::string& key,
                                 std::vector<double>* out) {
  const Json* v = Get(key);
  if (v == nullptr) return false;
  if (!v->is_array()) TypeError(key, "an array of numbers");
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
    if (!std::isfinite(x)) {
      throw InputError("field \"" + name + "\" must be a finite number, got " +
                       Abbreviate(item));
    }
    values.push_back(x);
  }
  *out = std::move(values);
  return true;
}

bool JsonObject::ReadChoice(const std::string& key,
                            const std::vector<std::string>& choices,
                            std::string* out) {
  std::string s;
  if (!Get(key)) return false;
  if (!value_->at(key).is_string()) TypeError(key, "one of " + QuotedList(choices));
  s = value_->at(key).get<std::string>();
  if (std::find(choices.begin(), choices.end(), s) == choices.end()) {
    throw InputError(FieldName(key) + " = \"" + s + "\": unknown value" +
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
    std::string message = "unknown key \"" + key + "\"";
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

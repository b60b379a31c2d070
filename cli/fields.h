// cli/fields.h — declarative field tables: each key of a job object written
// once, with its member, type, unit, range and one line of documentation.
//
// A FieldTable<T> lists the keys of one JSON object that fills a T (an
// options struct of the libraries). From the table come:
//   * reading (ReadFields: strict, through JsonObject, in table order);
//   * writing (FieldsToJson: in table order, the resolved job's object);
//   * the JSON Schema of the object (SchemaOf: draft 2020-12, with
//     "default" from a default-constructed T, bounds, "enum", a
//     "description" of doc and unit);
//   * the documentation tables of cli/SCHEMA.md and `stickslip params`
//     (schema.h renders them from the schema).
// Bounds of numbers are the libraries' IsValid ranges (tests/cli check the
// two agree); bounds of integers are also enforced here, at reading.
#ifndef STICKSLIP_CLI_FIELDS_H_
#define STICKSLIP_CLI_FIELDS_H_

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "errors.h"
#include "json_reader.h"
#include "suggest.h"
#include "stickslip/format.h"

// Object entries {"m", x.m}, one for each member name m listed, in that
// order, of the value named `x`: Json{STICKSLIP_MEMBERS(a, b)} is
// {"a": x.a, "b": x.b}, each value as Json(x.m) writes it (an integer stays
// an integer, a non-finite number is dumped as null).
#define STICKSLIP_MEMBER_(m) {#m, x.m},
#define STICKSLIP_MEMBERS(...) \
  NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(STICKSLIP_MEMBER_, __VA_ARGS__))

namespace stickslip::cli {

// The allowed values of a number or integer key: each side closed,
// open (exclusive) or absent (NaN).
struct Range {
  double lo{std::numeric_limits<double>::quiet_NaN()};
  double hi{std::numeric_limits<double>::quiet_NaN()};
  bool lo_open{false}, hi_open{false};

  Range Ge(double x) const { Range r = *this; r.lo = x; r.lo_open = false; return r; }
  Range Gt(double x) const { Range r = *this; r.lo = x; r.lo_open = true; return r; }
  Range Le(double x) const { Range r = *this; r.hi = x; r.hi_open = false; return r; }
  Range Lt(double x) const { Range r = *this; r.hi = x; r.hi_open = true; return r; }
  bool Contains(double x) const {
    return (std::isnan(lo) || (lo_open ? x > lo : x >= lo)) &&
           (std::isnan(hi) || (hi_open ? x < hi : x <= hi));
  }
  // "> 0", ">= 0, < 1", "" (none): the form of `stickslip params`.
  std::string Text() const;
  // Adds minimum/exclusiveMinimum/maximum/exclusiveMaximum to *schema.
  void AddTo(Json* schema) const;
};
inline Range Ge(double x) { return Range{}.Ge(x); }
inline Range Gt(double x) { return Range{}.Gt(x); }

// One key of an object that fills a T.
template <typename T>
struct Field {
  Field() = default;
  Field(std::string key_, Json schema_, std::function<void(JsonObject&, T*)> read_,
        std::function<void(const T&, Json*)> write_, bool omit_default_ = false,
        bool no_schema_default_ = false, Range range_ = {}, std::string unit_ = {})
      : key(std::move(key_)), schema(std::move(schema_)), read(std::move(read_)),
        write(std::move(write_)), omit_default(omit_default_),
        no_schema_default(no_schema_default_), range(range_), unit(std::move(unit_)) {}

  std::string key;
  Json schema;  // JSON Schema of the value, with "description"
  // Reads the key into *t when present (JsonObject::Get marks it known);
  // throws InputError naming the field.
  std::function<void(JsonObject&, T*)> read;
  // Writes the key into the object *out; may leave it out.
  std::function<void(const T&, Json*)> write;
  // Leave the key out of the written object when its value equals that of
  // a default-constructed T (lab effects of a synthesis recipe).
  bool omit_default{false};
  // No "default" in the schema: the default depends on other keys (stated
  // in the doc).
  bool no_schema_default{false};
  Range range;       // of a number (documentation; Enforced checks it)
  std::string unit;  // of a number, "" = none
  // Listed in the schema's "required", without "default" (Required).
  bool required{false};
  // The default as `stickslip params` prints it when no value is written
  // for it ("v(0)/r", "none"); else the value written at the default.
  std::string default_text;
};

template <typename T>
using FieldTable = std::vector<Field<T>>;

// The schema's "description": the doc, with " [unit]" when there is one.
std::string Describe(const std::string& doc, const std::string& unit);

// ---- Builders -------------------------------------------------------------

// A number member (double), of supported magnitude; `range` is documented
// and published in the schema, its check is T::IsValid's.
template <typename T>
Field<T> Number(std::string key, double T::*m, std::string unit, Range range,
                const std::string& doc) {
  Json s{{"type", "number"}, {"description", Describe(doc, unit)}};
  range.AddTo(&s);
  const std::string k = key;
  return {std::move(key), s, [k, m](JsonObject& o, T* t) { o.ReadNumber(k, &(t->*m)); },
          [k, m](const T& t, Json* out) { (*out)[k] = t.*m; }, false, false, range, std::move(unit)};
}

// The number field `f` with its range checked when read, for options
// without an IsValid: "limits.wall_seconds = 0: must be > 0 [s]".
template <typename T>
Field<T> Enforced(Field<T> f) {
  f.read = [read = f.read, key = f.key, range = f.range, unit = f.unit](JsonObject& o, T* t) {
    read(o, t);
    const Json* v = o.Get(key);  // a number, or read would have thrown
    if (v == nullptr || range.Contains(v->get<double>())) return;
    throw InputError(o.FieldName(key) + " = " + FormatNumber(v->get<double>()) + ": must be " +
                     range.Text() + (unit.empty() ? "" : " [" + unit + "]"));
  };
  return f;
}

// A number member written only when finite (an absent bound or limit is
// +-inf, an unset guess NaN).
template <typename T>
Field<T> FiniteNumber(std::string key, double T::*m, std::string unit, Range range,
                      const std::string& doc) {
  Field<T> f = Number(key, m, std::move(unit), range, doc);
  f.write = [k = f.key, m](const T& t, Json* out) {
    if (std::isfinite(t.*m)) (*out)[k] = t.*m;
  };
  return f;
}

// An integer member (int, long, std::uint64_t) within [lo, hi], enforced
// at reading ("k = v: must be an integer in [lo, hi]").
template <typename T, typename M>
Field<T> Integer(std::string key, M T::*m, long lo, long hi, const std::string& doc) {
  Json s{{"type", "integer"}, {"minimum", lo}, {"maximum", hi}, {"description", doc}};
  const std::string k = key;
  return {std::move(key), s,
          [k, m, lo, hi](JsonObject& o, T* t) {
            long n = 0;
            if (o.ReadInteger(k, &n, lo, hi)) t->*m = static_cast<M>(n);
          },
          [k, m](const T& t, Json* out) { (*out)[k] = t.*m; }};
}

template <typename T>
Field<T> Bool(std::string key, bool T::*m, const std::string& doc) {
  const std::string k = key;
  return {std::move(key), Json{{"type", "boolean"}, {"description", doc}},
          [k, m](JsonObject& o, T* t) { o.ReadBool(k, &(t->*m)); },
          [k, m](const T& t, Json* out) { (*out)[k] = t.*m; }};
}

template <typename T>
Field<T> String(std::string key, std::string T::*m, const std::string& doc) {
  const std::string k = key;
  return {std::move(key), Json{{"type", "string"}, {"description", doc}},
          [k, m](JsonObject& o, T* t) { o.ReadString(k, &(t->*m)); },
          [k, m](const T& t, Json* out) { (*out)[k] = t.*m; }};
}

// An array of numbers, each of supported magnitude.
template <typename T>
Field<T> Numbers(std::string key, std::vector<double> T::*m, std::string unit,
                 const std::string& doc) {
  const std::string k = key;
  return {std::move(key),
          Json{{"type", "array"}, {"items", {{"type", "number"}}},
               {"description", Describe(doc, unit)}},
          [k, m](JsonObject& o, T* t) { o.ReadNumberArray(k, &(t->*m)); },
          [k, m](const T& t, Json* out) { (*out)[k] = t.*m; }};
}

// An enumerator chosen by the library's own name function (MethodName,
// identify::LossName, ...), so reading and writing use the same names; the
// messages list the names in the order of `values`.
template <typename T, typename E, typename NameOf>
Field<T> Choice(std::string key, E T::*m, std::initializer_list<E> values, NameOf name,
                const std::string& doc) {
  Json names = Json::array();
  for (const E& v : values) names.push_back(name(v));
  const std::string k = key;
  const std::vector<E> all(values);
  return {std::move(key), Json{{"enum", names}, {"description", doc}},
          [k, m, all, name, names = names.get<std::vector<std::string>>()](JsonObject& o, T* t) {
            std::string chosen;
            if (!o.ReadChoice(k, names, &chosen)) return;
            for (const E& v : all) {
              if (name(v) == chosen) t->*m = v;
            }
          },
          [k, m, name](const T& t, Json* out) { (*out)[k] = name(t.*m); }};
}

// A nested object filling the member `m` by its own table; absent: the
// member stays. Unknown keys inside are errors.
template <typename T, typename S>
Field<T> Object(std::string key, S T::*m, FieldTable<S> table, const std::string& doc);

// A nested object given to `read` when present (its unknown keys are errors
// afterwards), written as value(t), left out when that is null.
template <typename T>
Field<T> Nested(std::string key, Json schema, const std::string& doc,
                std::function<void(JsonObject&, T*)> read, std::function<Json(const T&)> value) {
  schema["description"] = doc;
  const std::string k = key;
  return {std::move(key), std::move(schema),
          [k, read](JsonObject& o, T* t) {
            if (std::optional<JsonObject> sub = o.ReadObject(k)) {
              read(*sub, t);
              sub->CheckNoUnknownKeys();
            }
          },
          [k, value](const T& t, Json* out) {
            Json v = value(t);
            if (!v.is_null()) (*out)[k] = std::move(v);
          }};
}

// Anything else: the schema, the reader and the writer given.
template <typename T>
Field<T> Custom(std::string key, Json schema, const std::string& doc,
                std::function<void(JsonObject&, T*)> read,
                std::function<void(const T&, Json*)> write) {
  schema["description"] = doc;
  return {std::move(key), std::move(schema), std::move(read), std::move(write)};
}

// A field of the member `m` of T, read and written as a key of T's own
// object (the flat sensor keys of an experiment).
template <typename T, typename S>
Field<T> Lift(S T::*m, Field<S> f) {
  auto read = f.read;
  auto write = f.write;
  Field<T> lifted(f.key, f.schema, [m, read](JsonObject& o, T* t) { read(o, &(t->*m)); },
                  [m, write](const T& t, Json* j) { write(t.*m, j); }, f.omit_default,
                  f.no_schema_default, f.range, f.unit);
  lifted.required = f.required;
  return lifted;
}

template <typename T>
Field<T> OmitDefault(Field<T> f) {
  f.omit_default = true;
  return f;
}

// A key the schema lists as required; the reader of its object checks it
// (with its own message).
template <typename T>
Field<T> Required(Field<T> f) {
  f.required = true;
  return f;
}

// The field `f`, which must be present: "field "k" is required (<hint>)",
// after any unknown key of the object (a misspelt key is reported as such).
template <typename T>
Field<T> Required(Field<T> f, const std::string& hint) {
  f.read = [read = f.read, k = f.key, hint](JsonObject& o, T* t) {
    if (!o.Has(k)) {
      o.CheckNoUnknownKeys();
      throw InputError("field \"" + o.FieldName(k) + "\" is required (" + hint + ")");
    }
    read(o, t);
  };
  f.no_schema_default = true;
  return Required(std::move(f));
}

// ---- Using a table ----------------------------------------------------------

// Reads every key of `table` present in `o` into *t, in table order, once
// all of them are marked known. Does not check for unknown keys (the owner
// of `o` may read more).
template <typename T>
void ReadFields(JsonObject& o, const FieldTable<T>& table, T* t) {
  for (const Field<T>& f : table) o.Has(f.key);
  for (const Field<T>& f : table) f.read(o, t);
}

// The keys of `t` in table order, written into *out (an object).
template <typename T>
void WriteFields(const FieldTable<T>& table, const T& t, Json* out) {
  const T defaults{};
  for (const Field<T>& f : table) {
    if (f.omit_default) {
      Json mine = Json::object(), theirs = Json::object();
      f.write(t, &mine);
      f.write(defaults, &theirs);
      if (mine == theirs) continue;
    }
    f.write(t, out);
  }
}

// Reads the object `key` of `o`, when present, into *t by `table`; its
// unknown keys are errors. The object read, or nullopt when absent.
template <typename T>
std::optional<JsonObject> ReadObjectFields(JsonObject& o, const std::string& key,
                                           const FieldTable<T>& table, T* t) {
  std::optional<JsonObject> sub = o.ReadObject(key);
  if (sub) {
    ReadFields(*sub, table, t);
    sub->CheckNoUnknownKeys();
  }
  return sub;
}

template <typename T>
Json FieldsToJson(const FieldTable<T>& table, const T& t) {
  Json j = Json::object();
  WriteFields(table, t, &j);
  return j;
}

// The JSON Schema of an object with the keys of `table`: "properties" each
// with "default" (the value of `defaults`, when written), "required" (when
// any), "additionalProperties": false.
template <typename T>
Json SchemaOf(const FieldTable<T>& table, const T& defaults = T{}) {
  Json props = Json::object();
  Json d = Json::object();
  std::vector<std::string> required;
  WriteFields(table, defaults, &d);
  for (const Field<T>& f : table) {
    Json s = f.schema;
    if (d.contains(f.key) && !s.contains("default") && !f.no_schema_default && !f.required) {
      s["default"] = d[f.key];
    }
    props[f.key] = s;
    if (f.required) required.push_back(f.key);
  }
  Json schema{{"type", "object"}, {"properties", props}, {"additionalProperties", false}};
  if (!required.empty()) schema["required"] = required;
  return schema;
}

template <typename T, typename S>
Field<T> Object(std::string key, S T::*m, FieldTable<S> table, const std::string& doc) {
  return Nested<T>(
      std::move(key), SchemaOf(table), doc,
      [m, table](JsonObject& sub, T* t) { ReadFields(sub, table, &(t->*m)); },
      [m, table](const T& t) { return FieldsToJson(table, t.*m); });
}

// ---- Objects whose "type" selects their keys ------------------------------

// The type names of such an object (a voltage, a profile family, an
// objective), in the order messages list them, each with its table (the
// keys besides "type").
template <typename T>
using TypedTables = std::vector<std::pair<std::string, FieldTable<T>>>;

// The index in `tables` of the type named by "type". Absent: 0 when not
// `required`; else the keys of every type are marked known, an unknown key
// is reported, and then "field "<path>.type" is required (one of ...)".
template <typename T>
size_t ReadType(JsonObject& o, const TypedTables<T>& tables, bool required = true) {
  std::vector<std::string> names;
  for (const auto& type : tables) names.push_back(type.first);
  std::string chosen;
  if (o.ReadChoice("type", names, &chosen)) {
    return std::find(names.begin(), names.end(), chosen) - names.begin();
  }
  if (!required) return 0;
  for (const auto& type : tables) {
    for (const Field<T>& f : type.second) o.Has(f.key);
  }
  o.CheckNoUnknownKeys();
  throw InputError("field \"" + o.FieldName("type") + "\" is required (one of " +
                   QuotedList(names) + ")");
}

// After the keys of type `tables[chosen]` are read: throws for the first
// key of `o` (in file order) not asked for that another type has:
// ""<path>.<key>" does not apply to a "<type>" <what>", followed by
// " (its keys: ...)", the keys asked for, when `list_keys`.
template <typename T>
void CheckOtherTypes(const JsonObject& o, const TypedTables<T>& tables, size_t chosen,
                     const std::string& what, bool list_keys) {
  const std::vector<std::string>& known = o.known();
  for (const std::string& key : o.Keys()) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    for (const auto& type : tables) {
      for (const Field<T>& f : type.second) {
        if (f.key != key) continue;
        throw InputError("\"" + o.FieldName(key) + "\" does not apply to a \"" +
                         tables[chosen].first + "\" " + what +
                         (list_keys ? " (its keys: " + QuotedList(known) + ")" : ""));
      }
    }
  }
}

// The schema of such an object: one of the types' SchemaOf, each with
// "type" its name (required).
template <typename T>
Json TypedSchema(const TypedTables<T>& tables, const std::string& doc) {
  Json branches = Json::array();
  for (const auto& [type, table] : tables) {
    Json s = SchemaOf(table);
    s["properties"]["type"] = Json{{"const", type}};
    s["required"].push_back("type");
    branches.push_back(s);
  }
  return Json{{"oneOf", branches}, {"description", doc}};
}

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_FIELDS_H_

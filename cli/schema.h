// cli/schema.h — the JSON Schema of job files (`stickslip schema`).
//
// One document, draft 2020-12: a job object whose "job" names its kind,
// each kind's keys listed with their type, range, default and a one-line
// description, unknown keys invalid ("additionalProperties": false), as
// `stickslip validate` reads them. Built from the field tables (fields.h)
// and the model's parameter table (`stickslip params`). What the schema
// cannot express is still checked by `stickslip validate` only: ranges that
// depend on other keys (t0 < t1 <= t_a, lower < upper), data files and
// the resource limits of cli/SCHEMA.md.
#ifndef STICKSLIP_CLI_SCHEMA_H_
#define STICKSLIP_CLI_SCHEMA_H_

#include <string>

#include "json_reader.h"

namespace stickslip::cli {

// The schema document.
Json JobSchema();

// A Markdown table (| key | type | default | meaning |) of the properties
// of `object_schema`, each key prefixed by `prefix` ("fit."), nested
// objects expanded with dotted keys. The tables of cli/SCHEMA.md.
std::string MarkdownTable(const Json& object_schema, const std::string& prefix);

// The table of the object at `path`, "<kind>.<key>" ("identify.fit",
// "simulate.solver"), keys prefixed "<key>."; throws InputError for a path
// that names no object of the schema.
std::string MarkdownTableAt(const std::string& path);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_SCHEMA_H_

// Fuzz target: the job parser, validate path (parse, build the job, run
// nothing), for every job kind.
//
// The input is a job file's text. It goes through ParseJob (dispatch on
// "job"), and, when it is a JSON object, through the parser of one more kind
// chosen by the input's length, so that every kind's reader sees inputs
// whatever their "job" says. Data paths resolve from fuzz/jobs/, so that
// the seeds' "../data/..." are the small traces of fuzz/data/.
//
// Contract checked: the only exception that may leave parsing is
// InputError, and its message is one printable line (FormatInputError);
// anything else (another exception, a crash, a sanitizer report, a leak) is
// a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <string>

#include "errors.h"
#include "job.h"
#include "json_reader.h"

namespace {

using stickslip::cli::InputError;

void CheckOneLine(const InputError& e) {
  const std::string line = stickslip::cli::FormatInputError("job.json", e);
  for (unsigned char ch : line) {
    if (ch < 0x20 || ch == 0x7F) std::abort();  // not one printable line
  }
  if (line.size() > 700) std::abort();  // not short
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  stickslip::cli::ParseContext ctx;
  ctx.job_file = "job.json";
  ctx.job_dir = STICKSLIP_FUZZ_JOB_DIR;
  const stickslip::cli::JobRegistry& registry = stickslip::cli::BuiltinJobs();
  try {
    stickslip::cli::ParseJob(text, ctx, registry);
  } catch (const InputError& e) {
    CheckOneLine(e);
  }
  stickslip::cli::Json doc;
  try {
    doc = stickslip::cli::ParseJsonText(text, "job.json");
  } catch (const InputError& e) {
    return 0;
  }
  if (!doc.is_object()) return 0;
  auto kind = registry.kinds().begin();
  std::advance(kind, size % registry.kinds().size());
  try {
    stickslip::cli::JsonObject top(doc, "");
    top.Has("job");  // as ParseJob reads them
    top.Has("description");
    kind->second.parse(top, ctx);
  } catch (const InputError& e) {
    CheckOneLine(e);
  }
  return 0;
}

// cli/job_common.h — small pieces shared by the job kinds.
#ifndef STICKSLIP_CLI_JOB_COMMON_H_
#define STICKSLIP_CLI_JOB_COMMON_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "errors.h"
#include "fields.h"
#include "job.h"
#include "journal.h"
#include "json_reader.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip::cli {

// "v = 4 + 4 sin(30 t) V" and the like, for plot titles and summaries.
std::string DescribeVoltage(const VoltageProfile& v);
// "mu = 1" for the paper's friction; with a friction field, Stribeck or
// viscous cart friction "friction field of 3 segments, Stribeck v_s = 0.01
// m/s, c_v = 20 N s/m" and the like: for plot titles and summaries.
std::string DescribeFriction(const ModelParameters& m);
// "name [unit]" for an axis label: the unit of a scalar name Scenario::Get
// accepts ("H" for l, "V" for v0, ...).
std::string AxisLabel(const std::string& name);

// The start of every resolved job: "job", "description" (if any), the
// scenario keys and "solver".
Json ResolvedBase(const std::string& kind, const std::string& description,
                  const Scenario& scenario, bool resolve_defaults,
                  const SimulatorOptions& options);

// Pretty JSON text for result files (invalid UTF-8 replaced, never thrown).
std::string DumpJson(const Json& j);

// The "limits" object of simulate, sweep, identify and optimize jobs: a
// budget for the job as a whole, besides the per-run solver.max_steps.
struct JobLimits {
  double wall_seconds{0.0};  // wall-clock time of the run [s]; 0 = unlimited
  long max_steps{0};         // integrator steps of all its simulations; 0 = unlimited
  bool any() const { return wall_seconds > 0.0 || max_steps > 0; }
};
// The keys of "limits" (written only when set); ReadLimits reads it if
// present (throws InputError).
FieldTable<JobLimits> LimitsTable();
JobLimits ReadLimits(JsonObject& top);

// The "output" object of sweep and identify jobs.
struct PlotOutput {
  bool plot{true};
};
FieldTable<PlotOutput> PlotOutputTable();

// Enforces JobLimits on the simulations that use budget() (set it as
// SimulatorOptions::budget of every run of the job): the run whose steps
// bring the job's total to limits.max_steps sets the budget's stop flag; a
// watcher thread sets it once the wall-clock time since construction exceeds
// limits.wall_seconds or `*interrupt` (RunContext::stop) is set, and sets
// `*also_stop` if given (a sweep's cancel flag) within 20 ms of any of them.
// No thread and no effect when no limit is set and `interrupt` is nullptr.
class BudgetWatch {
 public:
  BudgetWatch(const JobLimits& limits, const std::atomic<bool>* interrupt,
              std::atomic<bool>* also_stop = nullptr);
  ~BudgetWatch();
  BudgetWatch(const BudgetWatch&) = delete;
  BudgetWatch& operator=(const BudgetWatch&) = delete;

  RunBudget* budget() { return watching() ? &budget_ : nullptr; }
  // True once a limit was reached or the run interrupted (the runs since
  // then failed "stopped").
  bool exhausted() const { return exhausted_.load() || budget_.stop.load(); }
  // "limits.wall_seconds = 5 s reached", "limits.max_steps = 1000 reached"
  // or "interrupted".
  std::string Reason() const;
  // Once exhausted, throws RuntimeError "stopped: <Reason()> <where>;
  // nothing written".
  void ThrowIfExhausted(const std::string& where) const;

 private:
  bool watching() const { return limits_.any() || interrupt_ != nullptr; }
  void Watch();

  JobLimits limits_;
  const std::atomic<bool>* interrupt_;
  std::atomic<bool>* also_stop_;
  RunBudget budget_;
  std::atomic<bool> exhausted_{false};
  std::atomic<bool> wall_reached_{false};
  std::atomic<bool> interrupted_{false};
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_{false};
  std::thread thread_;
};

// The base of the job kinds: where the job came from, its limits, and the
// parts of the resolved job, result.json and the messages that every kind
// writes alike.
class JobBase : public Job {
 public:
  explicit JobBase(ParseContext context) : context_(std::move(context)) {}

  ParseContext context_;
  JobLimits limits_;

 protected:
  // ResolvedBase of this job's kind and description.
  Json ResolvedHead(const Scenario& scenario, bool resolve_defaults,
                    const SimulatorOptions& options) const {
    return ResolvedBase(kind(), context_.description, scenario, resolve_defaults, options);
  }
  // The resolved job `j` with "limits" at its end when any is set.
  Json WithLimits(Json j) const {
    if (limits_.any()) j["limits"] = FieldsToJson(LimitsTable(), limits_);
    return j;
  }
  // The start of result.json: "job", "ok", "message".
  Json ResultHead(bool ok, const std::string& message) const {
    return Json{{"job", kind()}, {"ok", ok}, {"message", message}};
  }
  // The identity of a journal of this job's `items` `noun` (journal.h):
  // format `format`, header `header`, fingerprint that of the resolved job
  // without what cannot change an item (description, output, limits,
  // <section>.threads) and with "format".
  Journal::Identity JournalIdentity(const std::string& section, const std::string& format,
                                    Json header, long items, const std::string& noun) const;
  // Prints "<tag>: <job file>: <line>" on ctx.err for each of `lines`.
  void Tell(const RunContext& ctx, const std::string& tag,
            const std::vector<std::string>& lines) const {
    for (const std::string& l : lines) {
      *ctx.err << tag << ": " << context_.job_file.string() << ": " << l << "\n";
    }
  }
};

// One line of a CSV table: the cells separated by commas, a number as
// FormatNumber writes it, an integer or bool in decimal, text as given.
inline std::string CsvCell(const std::string& s) { return s; }
inline std::string CsvCell(double x) { return FormatNumber(x); }
template <typename I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
std::string CsvCell(I i) {
  static_assert(!std::is_same_v<I, char>, "a char cell: pass a std::string");
  return std::to_string(i);
}
template <typename... Cells>
std::string CsvRow(const Cells&... cells) {
  static_assert(sizeof...(Cells) > 0, "a CSV row has at least one cell");
  std::string row;
  ((row += CsvCell(cells), row += ','), ...);
  row.back() = '\n';
  return row;
}
// A file written piece by piece; Close() throws RuntimeError "cannot write
// "<path>"" if anything failed.
class OutFile {
 public:
  explicit OutFile(std::filesystem::path path) : path_(std::move(path)), out_(path_, std::ios::binary) {}
  void Write(const std::string& s) { out_ << s; }
  void Close() {
    out_.close();
    if (!out_) throw RuntimeError("cannot write \"" + path_.string() + "\"");
  }

 protected:
  std::filesystem::path path_;
  std::ofstream out_;
};

// A CSV file's text: the `header` line, then row(x) (a CsvRow) for each of
// `items`.
template <typename T, typename Row>
std::string CsvTable(const std::string& header, const std::vector<T>& items, Row row) {
  std::string s = header + "\n";
  for (const T& x : items) s += row(x);
  return s;
}

// "12.34 s": a wall time for a summary line, with `digits` decimals.
std::string FixedSeconds(double seconds, int digits = 2);

inline double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JOB_COMMON_H_

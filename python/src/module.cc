// python/src/module.cc — stickslip._core, the C++ side of `import stickslip`.
//
// A thin layer over the jobs library (cli/, stickslip::jobs): every job is
// parsed by the CLI's own parser (cli::ParseJob / cli::LoadJob), so keys,
// defaults, validation and messages are the CLI's, and run by the CLI's own
// runner (cli::PrepareRun, cli::RunPrepared) into a result directory, so the
// files are the CLI's byte for byte; `simulate` takes the numbers of the
// simulate job without files (cli::ComputeSimulation). The Python package
// (python/stickslip/) builds job objects from keyword arguments and reads
// the files back.
//
// Threads and signals (HostRun below): a call runs its job on a worker
// thread (kept between calls) without the GIL, with every asynchronous
// signal blocked there, so that signals reach the calling (main) thread.
// That thread waits in steps
// of kPollInterval; between steps it takes the GIL, passes on the job's
// stderr text and progress, and calls PyErr_CheckSignals(). When that
// raises (Ctrl-C: KeyboardInterrupt) or a progress callback raises, it sets
// the job's stop flag (cli::RunContext::stop, the flag the job's budget
// watcher already passes to every simulation), waits for the worker, which
// stops within 1024 integrator steps per simulation, and re-raises.
//
// Errors: nothing escapes as a C++ exception. Bad input raises the
// package's InputError (a ValueError) with the CLI's message line without
// its "error: " prefix; a run that cannot finish raises RunError (a
// RuntimeError); an allocation failure MemoryError.
#include <malloc.h>
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "csv.h"
#include "errors.h"
#include "input_limits.h"
#include "job.h"
#include "job_kinds.h"
#include "json_libsim.h"
#include "message.h"
#include "output_dir.h"
#include "trace_csv.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace stickslip::python {
namespace {

using cli::Json;

constexpr auto kPollInterval = std::chrono::milliseconds(20);

// Python objects the package hands over at import (set_hooks); held for the
// life of the process, never released (a static py::object would be
// destroyed after the interpreter).
struct Hooks {
  PyObject* input_error{nullptr};  // stickslip.InputError(line, location, message)
  PyObject* run_error{nullptr};    // stickslip.RunError(line)
  PyObject* forward{nullptr};      // forward(text): the job's stderr text
};
Hooks g_hooks;

// ---- Errors -----------------------------------------------------------------

// An error for Python, made on the worker thread (no Python objects there)
// and raised on the calling thread.
struct Failure {
  enum Kind { kNone, kInput, kRun, kMemory } kind{kNone};
  std::string line;      // the CLI's line without "error: "
  std::string location;  // InputError: the file (and line) or the job's name
  std::string message;   // InputError: the message after the location
};

std::string WithoutErrorPrefix(const std::string& line) {
  const std::string prefix = "error: ";
  return line.compare(0, prefix.size(), prefix) == 0 ? line.substr(prefix.size()) : line;
}

// The exception in flight as a Failure (call only inside a catch). During
// parsing and preparation every failure is the input's, as for `stickslip
// run` (exit code 2); during the run only an InputError is.
Failure DescribeCurrent(const std::string& name, bool input_phase) {
  Failure f;
  try {
    throw;
  } catch (const std::bad_alloc&) {
    f.kind = Failure::kMemory;
    f.line = "out of memory";
  } catch (const cli::InputError& e) {
    f.kind = Failure::kInput;
    f.location = e.location().empty() ? name : e.location();
    f.message = e.what();
    f.line = WithoutErrorPrefix(cli::FormatInputError(name, e));
  } catch (const std::exception& e) {
    f.kind = input_phase ? Failure::kInput : Failure::kRun;
    f.location = name;
    f.message = e.what();
    f.line = WithoutErrorPrefix(cli::FormatInputError(name, e));
  } catch (...) {
    f.kind = input_phase ? Failure::kInput : Failure::kRun;
    f.location = name;
    f.message = "unknown failure";
    f.line = name + ": unknown failure";
  }
  return f;
}

[[noreturn]] void Raise(const Failure& f) {
  if (f.kind == Failure::kMemory) throw std::bad_alloc();  // pybind11: MemoryError
  PyObject* type = f.kind == Failure::kInput ? g_hooks.input_error : g_hooks.run_error;
  if (type == nullptr) throw std::runtime_error(f.line);  // before set_hooks
  py::object error =
      f.kind == Failure::kInput
          ? py::reinterpret_borrow<py::object>(type)(f.line, f.location, f.message)
          : py::reinterpret_borrow<py::object>(type)(f.line);
  PyErr_SetObject(type, error.ptr());
  throw py::error_already_set();
}

// ---- The job's stderr -----------------------------------------------------

// A stream buffer that collects text from any thread; the calling thread
// takes it in pieces and passes it to Python.
class SharedText : public std::streambuf {
 public:
  std::string Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string out;
    out.swap(text_);
    return out;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
    const char c = traits_type::to_char_type(ch);
    std::lock_guard<std::mutex> lock(mutex_);
    text_.push_back(c);
    return ch;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::lock_guard<std::mutex> lock(mutex_);
    text_.append(s, static_cast<size_t>(n));
    return n;
  }

 private:
  std::mutex mutex_;
  std::string text_;
};

// Discards what is written (the run's summary lines: the result says it).
class NullText : public std::streambuf {
 protected:
  int_type overflow(int_type ch) override { return traits_type::not_eof(ch); }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

void Forward(const std::string& text) {
  if (text.empty() || g_hooks.forward == nullptr) return;
  py::reinterpret_borrow<py::object>(g_hooks.forward)(py::bytes(text));
}

// ---- Running off the calling thread --------------------------------------

struct HostOptions {
  std::optional<int> threads;  // --threads
  // true: the CLI's progress lines (forwarded as stderr text); false: none.
  bool progress_lines{false};
  py::object progress_callback;  // None, or callback(done, total)
};

// Blocks every asynchronous signal on the calling thread (and the threads
// it starts: OpenMP's, the budget watcher's), so that the process's signals
// go to the Python thread, whose handler only sets a flag.
void BlockAsynchronousSignals() {
  sigset_t set;
  sigfillset(&set);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP, SIGABRT, SIGSYS}) {
    sigdelset(&set, sig);
  }
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

// The worker threads that run the calls' jobs, kept between calls: a call
// takes an idle one, or starts one when none is idle (calls from several
// Python threads run side by side). A thread kept keeps its malloc arena
// and OpenMP team warm (a fresh thread per call also paid for creating
// them each time). Never destroyed (an idle worker
// waits until the process ends); after fork() the child starts a new pool,
// the parent's workers not being there.
class Workers {
 public:
  static Workers& Get() { return *Current(); }

  // Runs `run` on a worker, then `done` once that worker counts as idle
  // again (so that a call made as soon as `done` has told the caller finds
  // it, rather than starting another thread); returns at once. `done` runs
  // with the pool's lock held: it must be brief and must not call Submit.
  void Submit(std::function<void()> run, std::function<void()> done) {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push_back({std::move(run), std::move(done)});
    if (tasks_.size() > idle_) {
      std::thread([this] { Loop(); }).detach();
    } else {
      wake_.notify_one();
    }
  }

 private:
  static Workers*& Current() {
    static Workers* pool = [] {
      pthread_atfork(nullptr, nullptr, [] { Current() = new Workers; });
      return new Workers;
    }();
    return pool;
  }

  struct Task {
    std::function<void()> run, done;
  };

  void Loop() {
    BlockAsynchronousSignals();
    std::unique_lock<std::mutex> lock(mutex_);
    std::function<void()> done;
    for (;;) {
      ++idle_;
      if (done) {
        done();  // under mutex_: a Submit it prompts sees this thread idle
        done = nullptr;
      }
      wake_.wait(lock, [this] { return !tasks_.empty(); });
      --idle_;
      Task task = std::move(tasks_.front());
      tasks_.pop_front();
      lock.unlock();
      task.run();  // does not throw (HostRun's run catches everything)
      task.run = nullptr;
      lock.lock();
      done = std::move(task.done);
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> tasks_;
  size_t idle_{0};
};

// Runs body(ctx) on a worker thread as described at the top; returns once
// it has finished. Raises the Python error of an interrupt or a failed
// callback after the worker has stopped, else rethrows what `body` threw
// (the bodies below catch everything themselves; this is the last net).
// `body` must not touch Python.
void HostRun(const HostOptions& options, const std::function<void(const cli::RunContext&)>& body) {
  SharedText err_text;
  NullText out_text;
  std::ostream err(&err_text);
  std::ostream out(&out_text);
  std::atomic<bool> stop{false};
  std::atomic<long> done_items{0}, total_items{0};
  std::atomic<long> updates{0};

  cli::RunContext ctx;
  ctx.threads = options.threads;
  ctx.quiet = !options.progress_lines;
  ctx.out = &out;
  ctx.err = &err;
  ctx.stop = &stop;
  const bool callback = !options.progress_callback.is_none();
  if (callback) {
    ctx.on_progress = [&](long done, long total) {
      done_items = done;
      total_items = total;
      ++updates;
    };
  }

  std::mutex mutex;
  std::condition_variable finished_cv;
  bool finished = false;
  std::exception_ptr thrown;
  {
    py::gil_scoped_release release;
    // After `finished` is set the worker touches nothing of this frame: it
    // is set and notified under the lock, which the wait below must take
    // before it can see it.
    Workers::Get().Submit(
        [&] {
          try {
            body(ctx);
          } catch (...) {
            thrown = std::current_exception();
          }
        },
        [&] {
          std::lock_guard<std::mutex> lock(mutex);
          finished = true;
          finished_cv.notify_all();
        });
  }

  std::optional<py::error_already_set> pending;
  long reported = 0;
  auto on_python_error = [&] {
    if (!pending) pending.emplace();  // fetches the error just raised
    else PyErr_Clear();
    stop = true;
  };
  for (bool last = false; !last;) {
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(mutex);
      finished_cv.wait_for(lock, kPollInterval, [&] { return finished; });
      last = finished;
    }
    try {
      Forward(err_text.Take());
      const long u = updates.load();
      if (callback && !pending && u != reported) {
        reported = u;
        options.progress_callback(done_items.load(), total_items.load());
      }
    } catch (py::error_already_set& e) {
      if (!pending) pending.emplace(std::move(e));
      stop = true;
    }
    if (!pending && PyErr_CheckSignals() != 0) on_python_error();
  }
  if (pending) throw *pending;
  if (thrown) std::rethrow_exception(thrown);
}

// ---- JSON and tables to Python ---------------------------------------------

// As the result files hold it: a non-finite number is null (JSON has no
// NaN; the writers dump it as null).
py::object ToPython(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return py::none();
    case Json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case Json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case Json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case Json::value_t::number_float: {
      const double x = j.get<double>();
      return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none());
    }
    case Json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case Json::value_t::array: {
      py::list list;
      for (const Json& x : j) list.append(ToPython(x));
      return std::move(list);
    }
    case Json::value_t::object: {
      py::dict dict;
      for (const auto& [key, value] : j.items()) dict[py::str(key)] = ToPython(value);
      return std::move(dict);
    }
    default:
      return py::none();
  }
}

template <class T, class F>
py::array_t<T> Column(size_t n, F&& value) {
  py::array_t<T> a(static_cast<py::ssize_t>(n));
  T* p = a.mutable_data();
  for (size_t i = 0; i < n; ++i) p[i] = value(i);
  return a;
}

py::array_t<double> Doubles(const std::vector<double>& v) {
  return Column<double>(v.size(), [&](size_t i) { return v[i]; });
}

// Names as the CSV files write them: a numpy unicode array (dtype <U of the
// longest), made here without a Python str per row; text that is not ASCII
// (none the jobs write) becomes a list of str.
template <class F>
py::object Names(size_t n, F&& name) {
  size_t width = 1;
  bool ascii = true;
  for (size_t i = 0; i < n; ++i) {
    const std::string& s = name(i);
    width = std::max(width, s.size());
    for (unsigned char ch : s) ascii = ascii && ch < 0x80;
  }
  if (!ascii) {
    py::list list(static_cast<py::ssize_t>(n));
    for (size_t i = 0; i < n; ++i) list[static_cast<py::ssize_t>(i)] = py::str(name(i));
    return std::move(list);
  }
  const std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(n)};
  py::array a(py::dtype("<U" + std::to_string(width)), shape);
  auto* p = static_cast<std::uint32_t*>(a.mutable_data());
  std::fill(p, p + n * width, 0u);
  for (size_t i = 0; i < n; ++i) {
    const std::string& s = name(i);
    for (size_t j = 0; j < s.size(); ++j) p[i * width + j] = static_cast<unsigned char>(s[j]);
  }
  return std::move(a);
}

// Columns of trajectory.csv, events.csv, stick_episodes.csv.
py::dict TrajectoryTable(const std::vector<Sample>& s) {
  py::dict d;
  d["t"] = Column<double>(s.size(), [&](size_t i) { return s[i].t; });
  d["alpha"] = Column<double>(s.size(), [&](size_t i) { return s[i].alpha; });
  d["omega"] = Column<double>(s.size(), [&](size_t i) { return s[i].omega; });
  d["c"] = Column<double>(s.size(), [&](size_t i) { return s[i].c; });
  d["v"] = Column<double>(s.size(), [&](size_t i) { return s[i].v; });
  d["mode"] = Names(s.size(), [&](size_t i) { return std::string(ModeName(s[i].mode)); });
  return d;
}

py::dict EventsTable(const std::vector<Event>& e) {
  py::dict d;
  d["t"] = Column<double>(e.size(), [&](size_t i) { return e[i].t; });
  d["kind"] = Names(e.size(), [&](size_t i) { return std::string(EventKindName(e[i].kind)); });
  d["from"] = Names(e.size(), [&](size_t i) { return std::string(ModeName(e[i].from)); });
  d["to"] = Names(e.size(), [&](size_t i) { return std::string(ModeName(e[i].to)); });
  d["alpha"] = Column<double>(e.size(), [&](size_t i) { return e[i].alpha; });
  d["omega"] = Column<double>(e.size(), [&](size_t i) { return e[i].omega; });
  d["c"] = Column<double>(e.size(), [&](size_t i) { return e[i].c; });
  return d;
}

py::dict EpisodesTable(const std::vector<StickEpisode>& e) {
  py::dict d;
  d["start"] = Column<double>(e.size(), [&](size_t i) { return e[i].start; });
  d["end"] = Column<double>(e.size(), [&](size_t i) { return e[i].end; });
  d["alpha"] = Column<double>(e.size(), [&](size_t i) { return e[i].alpha; });
  return d;
}

// ---- The functions ----------------------------------------------------------

// Where a job comes from: JSON text (from a dict) or a job file.
struct JobSource {
  std::string text;      // the job, when not a file
  std::string path;      // the job file, when given
  std::string name;      // the job's name in messages
  std::string job_dir;   // data paths resolve here (text only)

  std::unique_ptr<cli::Job> Parse() const {
    if (!path.empty()) return cli::LoadJob(path);
    cli::ParseContext pctx;
    pctx.job_file = name;
    pctx.job_dir = job_dir;
    return cli::ParseJob(text, pctx);
  }
  std::string DisplayName() const { return path.empty() ? name : path; }
};

JobSource Source(const std::string& text, const std::string& path, const std::string& name,
                 const std::string& job_dir) {
  JobSource s;
  s.text = text;
  s.path = path;
  s.name = name;
  s.job_dir = job_dir;
  return s;
}

HostOptions Options(std::optional<int> threads, bool progress_lines, py::object callback) {
  HostOptions o;
  o.threads = threads;
  o.progress_lines = progress_lines;
  o.progress_callback = std::move(callback);
  return o;
}

// Parses and checks a job; its one-line description.
std::string Validate(const std::string& text, const std::string& path, const std::string& name,
                     const std::string& job_dir) {
  const JobSource source = Source(text, path, name, job_dir);
  Failure failure;
  std::string description;
  HostRun(HostOptions{}, [&](const cli::RunContext&) {
    try {
      description = source.Parse()->Describe();
    } catch (...) {
      failure = DescribeCurrent(source.DisplayName(), true);
    }
  });
  if (failure.kind != Failure::kNone) Raise(failure);
  return description;
}

// Runs a job into `out_dir` as `stickslip run --out out_dir` does.
py::dict Run(const std::string& text, const std::string& path, const std::string& name,
             const std::string& job_dir, const std::string& out_dir, std::optional<int> threads,
             bool progress_lines, py::object callback) {
  const JobSource source = Source(text, path, name, job_dir);
  Failure failure;
  cli::RunReport report;
  bool kept = false;
  std::string staging;
  HostRun(Options(threads, progress_lines, std::move(callback)),
          [&](const cli::RunContext& ctx) {
            bool input_phase = true;
            try {
              std::unique_ptr<cli::Job> job = source.Parse();
              const cli::OutputDirectory dir = cli::PrepareRun(*job, out_dir, ctx);
              staging = dir.staging_dir().string();
              input_phase = false;
              report = cli::RunPrepared(*job, dir, ctx, &kept);
            } catch (...) {
              failure = DescribeCurrent(source.DisplayName(), input_phase);
            }
          });
  if (failure.kind != Failure::kNone) {
    if (kept) {
      failure.line = cli::MessageLine(failure.line + " (finished work kept in " +
                                      cli::Quoted(staging, 2 * cli::kQuotedChars) +
                                      "; run the same job to the same directory again to resume)");
    }
    Raise(failure);
  }
  py::dict d;
  d["ok"] = report.ok;
  d["message"] = report.message;
  d["units_total"] = report.units_total;
  d["units_computed"] = report.units_computed;
  d["units_resumed"] = report.units_resumed;
  return d;
}

// The simulate job's numbers without files (cli::ComputeSimulation).
py::dict Simulate(const std::string& text, const std::string& name, const std::string& job_dir,
                  bool energy, bool trajectory) {
  const JobSource source = Source(text, "", name, job_dir);
  Failure failure;
  std::unique_ptr<cli::Job> job;
  cli::SimulateOutcome outcome;
  Json scenario;
  HostRun(HostOptions{}, [&](const cli::RunContext& ctx) {
    bool input_phase = true;
    try {
      job = source.Parse();
      if (job->kind() != "simulate") {
        throw cli::InputError("job = \"" + job->kind() + "\": simulate() runs simulate jobs");
      }
      input_phase = false;
      cli::SimulateRecording recording;
      recording.energy = energy;
      recording.trajectory = trajectory;
      outcome = cli::ComputeSimulation(*job, ctx, recording);
      scenario = job->Resolved(ctx);
    } catch (...) {
      failure = DescribeCurrent(source.DisplayName(), input_phase);
    }
  });
  if (failure.kind != Failure::kNone) Raise(failure);

  const SimulationResult& r = outcome.result;
  py::dict d;
  d["job"] = "simulate";
  d["ok"] = r.ok;
  d["message"] = r.message;
  d["stick_time"] = r.stick_time;
  d["reversals"] = r.reversal_times.size();
  d["reversal_times"] = Doubles(r.reversal_times);
  if (r.energy_tracked) {
    d["energy"] = ToPython(cli::EnergyLedgerToJson(r.energy, outcome.viscous_cart));
  } else {
    d["energy"] = py::none();
  }
  d["num_events"] = r.num_events;
  d["stats"] = ToPython(cli::IntegratorStatsToJson(r.stats));
  d["t_end"] = r.t_end;
  d["final_state"] = ToPython(cli::FinalStateToJson(r));
  if (outcome.sensitivity) d["sensitivity"] = ToPython(cli::SensitivityEstimateToJson(outcome.estimate));
  d["wall_seconds"] = outcome.wall_seconds;
  if (!outcome.result_warnings.empty()) d["warnings"] = py::cast(outcome.result_warnings);
  d["scenario"] = ToPython(scenario);
  d["trajectory"] = TrajectoryTable(r.trajectory);
  d["events"] = EventsTable(r.events);
  d["stick_episodes"] = EpisodesTable(r.stick_episodes);
  d["stderr_warnings"] = py::cast(outcome.warnings);
  return d;
}

// ---- Reading the CSV files a job wrote ---------------------------------------

// Columns that hold names, and columns that hold counts, in the CSV files
// the jobs write (cli/SCHEMA.md); every other column holds numbers.
const std::set<std::string>& TextColumns() {
  static const std::set<std::string> names = {"mode", "kind", "from", "to", "stage"};
  return names;
}
const std::set<std::string>& CountColumns() {
  static const std::set<std::string> names = {
      "index",    "ok",     "stick_episodes", "reversals", "steps",
      "converged", "episodes", "sample",      "replicate", "k",
      "evaluation", "n",    "friction_field.breakpoints"};
  return names;
}

// One column of a table being read.
struct TableColumn {
  enum Kind { kNumber, kCount, kText } kind{kNumber};
  std::vector<double> numbers;
  std::vector<std::int64_t> counts;
  std::vector<std::string> texts;
};

// A table the jobs wrote: column name -> float64 array (numbers; "nan"
// where the CLI writes nan), int64 array (counts) or list of str (names).
// Numbers are read with strtod, which rounds correctly: the shortest
// round-trip text the CLI writes reads back as the same double. Throws
// std::runtime_error naming the line for anything else.
py::dict ReadTable(const std::string& path) {
  std::vector<std::string> header;
  std::vector<TableColumn> columns;
  {
    py::gil_scoped_release release;
    const std::string text = cli::ReadInputFile(path, 16 * cli::kMaxDataFileBytes, path);
    size_t pos = 0;
    long line_number = 0;
    std::string field;
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      size_t stop = end;
      if (stop > pos && text[stop - 1] == '\r') --stop;
      ++line_number;
      const bool first = header.empty();
      if (stop > pos) {
        size_t c = 0;
        for (size_t start = pos;; ++c) {
          size_t comma = text.find(',', start);
          if (comma == std::string::npos || comma > stop) comma = stop;
          field.assign(text, start, comma - start);
          if (first) {
            header.push_back(field);
            TableColumn column;
            if (TextColumns().count(field)) column.kind = TableColumn::kText;
            if (CountColumns().count(field)) column.kind = TableColumn::kCount;
            columns.push_back(std::move(column));
          } else if (c < columns.size()) {
            TableColumn& column = columns[c];
            char* after = nullptr;
            bool parsed = !field.empty();
            if (column.kind == TableColumn::kText) {
              column.texts.push_back(field);
            } else if (column.kind == TableColumn::kCount) {
              column.counts.push_back(std::strtoll(field.c_str(), &after, 10));
              parsed = parsed && *after == '\0';
            } else {
              column.numbers.push_back(std::strtod(field.c_str(), &after));
              parsed = parsed && *after == '\0';
            }
            if (!parsed) {
              throw std::runtime_error(path + ":" + std::to_string(line_number) + ": column " +
                                       cli::Quoted(header[c]) + ": " + cli::Quoted(field) +
                                       " is not a number");
            }
          }
          if (comma == stop) break;
          start = comma + 1;
        }
        if (!first && c + 1 != columns.size()) {
          throw std::runtime_error(path + ":" + std::to_string(line_number) + ": " +
                                   std::to_string(c + 1) + " fields under a header of " +
                                   std::to_string(columns.size()));
        }
      }
      pos = end + 1;
    }
  }
  py::dict table;
  for (size_t c = 0; c < header.size(); ++c) {
    const TableColumn& column = columns[c];
    const py::str name(header[c]);
    if (column.kind == TableColumn::kText) {
      table[name] = Names(column.texts.size(), [&](size_t i) { return column.texts[i]; });
    } else if (column.kind == TableColumn::kCount) {
      table[name] = Column<std::int64_t>(column.counts.size(),
                                         [&](size_t i) { return column.counts[i]; });
    } else {
      table[name] = Doubles(column.numbers);
    }
  }
  return table;
}

// Writes a trace (t and the recorded channels; an empty array: not
// recorded) as the synthesize job writes trace.csv (cli::TraceToCsv).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<double> ToVector(const DoubleArray& a) {
  return std::vector<double>(a.data(), a.data() + a.size());
}

void WriteTrace(const std::string& path, const DoubleArray& t, const DoubleArray& current,
                const DoubleArray& angle, const DoubleArray& voltage) {
  identify::Trace trace;
  trace.t = ToVector(t);
  trace.current = ToVector(current);
  trace.angle = ToVector(angle);
  trace.voltage = ToVector(voltage);
  py::gil_scoped_release release;
  cli::WriteTextFile(path, cli::TraceToCsv(trace));
}

// A trace CSV read by the identify job's own reader (cli::ReadTraceCsv):
// column name -> float64 array, for t and the channels the file has.
py::dict ReadTrace(const std::string& path) {
  identify::Trace trace;
  Failure failure;
  {
    py::gil_scoped_release release;
    try {
      const std::string text = cli::ReadInputFile(path, cli::kMaxDataFileBytes, path);
      const std::vector<std::string> header = cli::ParseCsvColumns(text, {}, path).header;
      cli::TraceColumns columns;
      columns.voltage = std::find(header.begin(), header.end(), "voltage") != header.end();
      trace = cli::ParseTraceCsv(text, path, columns);
    } catch (...) {
      failure = DescribeCurrent(path, true);
    }
  }
  if (failure.kind != Failure::kNone) Raise(failure);
  py::dict d;
  d["t"] = Doubles(trace.t);
  if (trace.has_current()) d["current"] = Doubles(trace.current);
  if (trace.has_angle()) d["angle"] = Doubles(trace.angle);
  if (trace.has_voltage()) d["voltage"] = Doubles(trace.voltage);
  return d;
}

py::list Params() {
  py::list list;
  for (const cli::ParameterRow& r : cli::ParameterRows()) {
    py::dict d;
    d["name"] = r.name;
    d["unit"] = r.unit;
    d["default"] = r.default_value ? py::object(py::float_(*r.default_value))
                                   : py::object(py::str(r.fallback));
    d["default_text"] = r.fallback;
    d["bounds"] = r.bounds;
    d["lower"] = r.lower ? py::object(py::float_(*r.lower)) : py::object(py::none());
    d["strictly_positive"] = r.strictly_positive;
    d["description"] = r.description;
    list.append(d);
  }
  return list;
}

void SetHooks(py::object input_error, py::object run_error, py::object forward) {
  g_hooks.input_error = input_error.release().ptr();
  g_hooks.run_error = run_error.release().ptr();
  g_hooks.forward = forward.release().ptr();
}

}  // namespace
}  // namespace stickslip::python

PYBIND11_MODULE(_core, m) {
  using namespace stickslip::python;
  namespace sp = stickslip::python;
  // glibc gives each worker thread its own malloc arena and returns the top
  // of it to the system (madvise) once more than 128 KiB are free there, so
  // that every run page-faults its trajectory and event buffers in again
  // (docs/python.md, "Speed and memory"). Keeping 1 MiB
  // free at the top of each arena avoids it (unless the environment sets
  // the pad itself, MALLOC_TOP_PAD_).
  if (std::getenv("MALLOC_TOP_PAD_") == nullptr) mallopt(M_TOP_PAD, 1 << 20);
  m.doc() =
      "C++ core of the stickslip package: the CLI's job parser and runner. Use the "
      "functions of `stickslip` instead; these take JSON text and return plain dicts.";
  m.def("set_hooks", &SetHooks, py::arg("input_error"), py::arg("run_error"),
        py::arg("forward"),
        "Hands over the package's exception classes and its stderr forwarder (once, at "
        "import).");
  m.def("validate", &Validate, py::arg("text"), py::arg("path"), py::arg("name"),
        py::arg("job_dir"),
        "Parses and checks a job (JSON text, or the job file `path` when not empty); "
        "returns the line `stickslip validate` prints after \"ok: <file>: \".");
  m.def("run", &sp::Run, py::arg("text"), py::arg("path"), py::arg("name"), py::arg("job_dir"),
        py::arg("out_dir"), py::arg("threads"), py::arg("progress_lines"),
        py::arg("progress_callback"),
        "Runs a job into out_dir as `stickslip run JOB --out out_dir [--threads N]` does; "
        "returns the run's report (ok, message, units_total, units_computed, "
        "units_resumed).");
  m.def("simulate", &sp::Simulate, py::arg("text"), py::arg("name"), py::arg("job_dir"),
        py::arg("energy"), py::arg("trajectory"),
        "Runs a simulate job without writing files; returns result.json's fields with the "
        "tables as numpy arrays.");
  m.def("read_table", &ReadTable, py::arg("path"),
        "Reads a CSV file a job wrote: column name -> float64 or int64 array, or list of str.");
  m.def("write_trace", &WriteTrace, py::arg("path"), py::arg("t"), py::arg("current"),
        py::arg("angle"), py::arg("voltage"),
        "Writes a trace CSV (t, current, angle, voltage; empty = not recorded) as the "
        "synthesize job writes trace.csv.");
  m.def("read_trace", &ReadTrace, py::arg("path"),
        "Reads a trace CSV as the identify job does: t and the channels the file has.");
  m.def("params", &Params, "The rows of `stickslip params` as dicts.");
}

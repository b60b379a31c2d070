#include "executor.h"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <future>
#include <iomanip>
#include <mutex>
#include <optional>
#include <sstream>
#include <string_view>
#include <thread>
#include <type_traits>
#include <utility>

#include "errors.h"
#include "output_dir.h"
#include "stickslip/simulator_pool.h"

namespace stickslip::cli {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::microseconds;

// The messages of a distributed stage. Every message is a byte string of
// 64-bit integers (host byte order: the ranks of one job run the same binary)
// and length-prefixed byte strings. s is the stage's number (every rank
// counts its stages from 1):
//   worker -> 0  kTagRequest {s, slots, 4 times [ns], steps, want_more,
//                             n, n x (index, ok, text)}: finished items, a
//                             request for more, or (n = 0, no want_more)
//                             the steps so far of items still running
//   0 -> worker  kTagWork    {s, n, n x index}; n = 0: the stage is over
//   0 -> worker  kTagStop    {s}: the job's budget (limits) is spent
//   0 -> worker  kTagFinish  {exit code}: the job is over
//   worker -> 0  kTagAck     {}: kTagFinish received
enum MessageTag : int { kTagRequest = 1, kTagWork, kTagFinish, kTagAck, kTagStop };

// Writes a message's fields to a byte string (Wire()) or reads them back
// (Wire(bytes); std::logic_error for a message cut short), one call per
// field in order, so that one function per message serves both directions:
// an integer or bool as 64 bits, a string or vector as its length and then
// its bytes or elements, a struct through its Fields(Wire&).
class Wire {
 public:
  Wire() = default;
  explicit Wire(std::string_view bytes) : in_(bytes), read_(true) {}
  template <class T>
  Wire& operator()(T& v) {
    if constexpr (std::is_integral_v<T>) {
      std::int64_t x = static_cast<std::int64_t>(v);
      if (read_) {
        std::memcpy(&x, Take(sizeof x), sizeof x);
        v = static_cast<T>(x);
      } else {
        out_.append(reinterpret_cast<const char*>(&x), sizeof x);
      }
    } else {
      v.Fields(*this);
    }
    return *this;
  }
  Wire& operator()(std::string& s) {
    size_t n = s.size();
    (*this)(n);
    if (read_) s.assign(Take(n), n);
    else out_ += s;
    return *this;
  }
  template <class T>
  Wire& operator()(std::vector<T>& v) {
    size_t n = v.size();
    (*this)(n);
    if (read_) v.resize(n);
    for (T& e : v) (*this)(e);
    return *this;
  }
  // What was written (once, at the end).
  std::string Bytes() { return std::move(out_); }

 private:
  const char* Take(size_t n) {
    if (n > in_.size() - pos_) throw std::logic_error("distributed: short message");
    pos_ += n;
    return in_.data() + pos_ - n;
  }
  std::string out_;
  std::string_view in_;
  bool read_{false};
  size_t pos_{0};
};

// A finished item: its payload if ok (as JSON text when it comes from
// another process), else the error message in `text`.
struct Done {
  long index{0};
  bool ok{false};
  std::string text;
  Json payload;
  void Fields(Wire& w) { w(index)(ok)(text); }
};

// A worker's report: its results since the last one and, with want_more,
// a request for the next batch.
struct Request {
  long stage{0};
  int slots{0};  // items the worker runs at once
  // Cumulative over the stage [ns]: the items' compute time, encoding their
  // payloads, compute threads waiting for work, the main thread's CPU time.
  std::array<std::int64_t, 4> times{};
  long steps{0};  // integrator steps of the worker's budgeted runs this stage
  bool want_more{false};
  std::vector<Done> done;
  void Fields(Wire& w) {
    w(stage)(slots)(times[0])(times[1])(times[2])(times[3])(steps)(want_more)(done);
  }
};

// A message of one integer (kTagStop, kTagFinish), or its integer.
std::string One(long v) { return Wire()(v).Bytes(); }
long One(const std::string& bytes) {
  long v = 0;
  Wire{bytes}(v);
  return v;
}

// Rank 0's last line when a signal ends a distributed stage (executor.h),
// after which the signal's default action ends the process. The handler may
// use async-signal-safe calls only, so the line's text and count live in one
// static record, written before the handlers are installed and, after that,
// only through Finished (an atomic counter): the one mutable global of the
// program's signal handling.
struct NoteText {
  char head[512];   // "error: <label>: stopped by signal "
  char tail[4096];  // " of N <noun> are finished and kept in <journal>; ...\n"
  std::atomic<long> finished{0};
};
NoteText g_note;
constexpr int kStopSignals[3] = {SIGTERM, SIGINT, SIGHUP};

void AppendText(char* line, size_t* len, size_t cap, const char* s) {
  while (*s != '\0' && *len + 1 < cap) line[(*len)++] = *s++;
}

void AppendNumber(char* line, size_t* len, size_t cap, long v) {
  char digits[24];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v > 0 && n < 24);
  while (n > 0 && *len + 1 < cap) line[(*len)++] = digits[--n];
}

extern "C" void OnStopSignal(int sig) {
  char line[5000];
  size_t len = 0;
  AppendText(line, &len, sizeof line, g_note.head);
  AppendNumber(line, &len, sizeof line, sig);
  AppendText(line, &len, sizeof line, "; ");
  AppendNumber(line, &len, sizeof line, g_note.finished.load());
  AppendText(line, &len, sizeof line, g_note.tail);
  ssize_t ignored = write(STDERR_FILENO, line, len);
  (void)ignored;
  signal(sig, SIG_DFL);
  raise(sig);
}

// Handles SIGTERM, SIGINT and SIGHUP while it lives (the previous handlers
// come back at destruction). One StopNote at a time.
class StopNote {
 public:
  // `finished` of `total` items are in `journal` already.
  StopNote(const std::string& label, const std::string& noun, const std::string& journal,
           long total, long finished) {
    std::snprintf(g_note.head, sizeof g_note.head, "error: %s: stopped by signal ",
                  label.c_str());
    std::snprintf(g_note.tail, sizeof g_note.tail,
                  " of %ld %s are finished and kept in %s; run the same command again to "
                  "resume (if a rank died, mpirun names it)\n",
                  total, noun.c_str(), journal.c_str());
    g_note.finished = finished;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < 3; ++i) sigaction(kStopSignals[i], &sa, &old_[i]);
  }
  ~StopNote() {
    for (int i = 0; i < 3; ++i) sigaction(kStopSignals[i], &old_[i], nullptr);
  }
  StopNote(const StopNote&) = delete;
  StopNote& operator=(const StopNote&) = delete;
  // One more item is finished (kept, or about to be, in the journal).
  void Finished() { ++g_note.finished; }

 private:
  struct sigaction old_[3];
};

std::int64_t Nanoseconds(Clock::duration d) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
}

// CPU time of the calling thread [ns].
std::int64_t ThreadCpuNanoseconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// Where one process's time went in a stage [ns, summed over its threads].
struct Times {
  std::atomic<std::int64_t> compute{0};  // the items' own work
  std::atomic<std::int64_t> encode{0};   // payloads to JSON text
  std::atomic<std::int64_t> idle{0};     // compute threads waiting for the next index
  std::atomic<long> items{0};            // items computed
  // compute, encode, idle and the main thread's CPU time since `cpu0`.
  std::array<std::int64_t, 4> Totals(std::int64_t cpu0) const {
    return {compute.load(), encode.load(), idle.load(), ThreadCpuNanoseconds() - cpu0};
  }
};

// The sleep between polls for a message (executor.h).
class Backoff {
 public:
  void Reset() { next_ = kFirst; }
  void Adapt(const Times& times) {
    const long n = times.items.load();
    if (n == 0) return;
    const std::int64_t half = times.compute.load() / n / 2000;  // [us]
    limit_ = microseconds(std::clamp<std::int64_t>(half, 200, kCap.count()));
  }
  microseconds Next() {
    const microseconds d = std::min(next_, limit_);
    next_ = std::min(limit_, 2 * next_);
    return d;
  }

 private:
  static constexpr microseconds kFirst{50}, kCap{10000};
  microseconds limit_{kCap}, next_{kFirst};
};
constexpr microseconds kQuietPoll(50000);  // a worker with work queued

// This process's compute threads (a SimulatorPool run from a thread of its
// own), the queue of indices they take from and their finished items, whose
// payloads are turned into JSON text if `encode` (a worker's, for rank 0).
// The main thread is woken when the queue falls to the low-water mark of two
// items per slot (time to ask for more), not for every finished item.
class LocalWork {
 public:
  LocalWork(const WorkItems& work, bool encode, Times* times)
      : pool_(work.items_in_parallel ? work.threads : 1),
        low_water_(2 * static_cast<size_t>(pool_.size())) {
    thread_ = std::thread([this, &work, encode, times] {
      pool_.ForEach(pool_.size(), [&](long, HybridSimulator& simulator) {
        long index = 0;
        for (Clock::time_point t0 = Clock::now(); Next(&index); t0 = Clock::now()) {
          const Clock::time_point t1 = Clock::now();
          Done d{index, false, {}, {}};
          try {
            d.payload = work.compute(index, simulator);
            const Clock::time_point t2 = Clock::now();
            if (encode) d.text = std::exchange(d.payload, Json()).dump();
            times->compute += Nanoseconds(t2 - t1);
            times->encode += Nanoseconds(Clock::now() - t2);
            d.ok = true;
          } catch (const std::exception& e) {
            d.text = e.what();
          }
          // The wait for the first index is the start of the stage, not a
          // shortage of work.
          if (times->items.fetch_add(1) > 0) times->idle += Nanoseconds(t1 - t0);
          std::lock_guard<std::mutex> lock(mutex_);
          done_.push_back(std::move(d));
        }
      });
    });
  }
  // Lets the compute threads finish the queue, then joins them.
  ~LocalWork() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    work_cv_.notify_all();
    thread_.join();
  }
  LocalWork(const LocalWork&) = delete;
  LocalWork& operator=(const LocalWork&) = delete;

  int slots() const { return pool_.size(); }
  void Add(const std::vector<long>& batch) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.insert(queue_.end(), batch.begin(), batch.end());
    }
    work_cv_.notify_all();
  }
  bool Low() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size() <= low_water_;
  }
  std::vector<Done> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(done_, {});
  }
  // Main thread: sleeps for `timeout`, or, if `until_low`, until the queue
  // is at the low-water mark if that comes first.
  void Wait(microseconds timeout, bool until_low) {
    std::unique_lock<std::mutex> lock(mutex_);
    main_cv_.wait_for(lock, timeout, [&] { return until_low && queue_.size() <= low_water_; });
  }

 private:
  // Compute threads: the next index; false once closed and empty.
  bool Next(long* index) {
    std::unique_lock<std::mutex> lock(mutex_);
    work_cv_.wait(lock, [&] { return closed_ || !queue_.empty(); });
    if (queue_.empty()) return false;
    *index = queue_.front();
    queue_.pop_front();
    if (queue_.size() <= low_water_) main_cv_.notify_all();
    return true;
  }

  SimulatorPool pool_;
  const size_t low_water_;
  mutable std::mutex mutex_;
  std::condition_variable work_cv_, main_cv_;
  std::deque<long> queue_;
  std::vector<Done> done_;
  bool closed_{false};
  std::thread thread_;
};

// Rank 0's side of a stage.
class Coordinator {
 public:
  Coordinator(Processes& processes, const WorkItems& work)
      : processes_(processes), work_(work),
        slots_of_(static_cast<size_t>(processes.size()), 0),
        steps_of_(slots_of_.size(), 0),
        times_of_(slots_of_.size(), std::array<std::int64_t, 4>{}) {}

  bool Run() {
    const Clock::time_point start = Clock::now();
    const std::int64_t cpu0 = ThreadCpuNanoseconds();
    Times times;
    {
      LocalWork local(work_, /*encode=*/false, &times);
      slots_of_[0] = local.slots();
      if (!work_.journal.empty()) {
        note_.emplace(work_.label, work_.noun, work_.journal.string(), work_.items,
                      work_.items - static_cast<long>(work_.todo.size()));
      }
      for (const Message& m : std::exchange(processes_.early, {})) Read(m);
      Backoff backoff;
      while (!Over() || ended_ < processes_.size() - 1) {
        bool event = false;
        if (!Exhausted() && local.Low()) {
          local.Add(Hand(slots_of_[0]));
          event = true;
        }
        for (Done& d : local.Take()) {
          Deliver(0, std::move(d));
          event = true;
        }
        Message m;
        while (processes_.distributed() && processes_.Receive(Processes::kAny, kTagRequest, &m)) {
          Read(m);
          backoff.Reset();
          event = true;
        }
        CheckBudget();
        event = Answer() || event;
        backoff.Adapt(times);
        if (!event) local.Wait(backoff.Next(), !Exhausted());
      }
    }
    note_.reset();
    times_of_[0] = times.Totals(cpu0);
    if (work_.stats != nullptr && !work_.todo.empty()) {
      *work_.stats << Statistics(Clock::now() - start) << "\n";
    }
    if (callback_error_) std::rethrow_exception(callback_error_);
    if (!error_.empty()) throw RuntimeError(error_);
    return !stop_;
  }

 private:
  bool Exhausted() const { return stop_ || next_ == work_.todo.size(); }
  bool Over() const { return Exhausted() && out_ == 0; }

  std::string Statistics(Clock::duration wall) const {
    std::array<double, 4> sum{};  // compute, encode, idle, messaging [s]
    long slots = 0;
    for (size_t r = 0; r < times_of_.size(); ++r) {
      for (size_t k = 0; k < 4; ++k) sum[k] += 1e-9 * static_cast<double>(times_of_[r][k]);
      slots += slots_of_[r];
    }
    const double items = static_cast<double>(work_.todo.size());
    const double overhead = sum[1] + sum[3];  // encoding + the main threads' CPU
    std::ostringstream os;
    os << std::setprecision(3) << "distributed: " << work_.todo.size() << " " << work_.noun
       << " on " << processes_.size() << " processes, " << slots << " threads in all, "
       << 1e-9 * static_cast<double>(Nanoseconds(wall)) << " s: the items took " << sum[0]
       << " s, messaging " << overhead << " s of CPU (" << 1e6 * overhead / items
       << " us per item, " << 100.0 * overhead / std::max(sum[0], 1e-12)
       << "% of the items' time), threads waited "
       << 100.0 * sum[2] / std::max(sum[0] + sum[2], 1e-12) << "% of their time for work";
    return os.str();
  }

  // The next batch for a process running `slots` items at once (executor.h).
  std::vector<long> Hand(int slots) {
    long known = 0;
    for (int s : slots_of_) known += s > 0 ? s : slots_of_[0];
    const long remaining = static_cast<long>(work_.todo.size() - next_);
    const long size = std::max(1L, std::min(4L * slots, (remaining + 2 * known - 1) / (2 * known)));
    const size_t end = next_ + static_cast<size_t>(std::min(size, remaining));
    std::vector<long> batch(work_.todo.begin() + static_cast<long>(next_),
                            work_.todo.begin() + static_cast<long>(end));
    out_ += static_cast<long>(batch.size());
    next_ = end;
    return batch;
  }

  void Deliver(int rank, Done d) {
    --out_;
    if (note_) note_->Finished();
    if (!d.ok) {
      if (error_.empty()) {
        error_ = "rank " + std::to_string(rank) + ": " + work_.noun + " item " +
                 std::to_string(d.index) + ": " + d.text;
      }
      stop_ = true;
      return;
    }
    try {
      if (!d.text.empty()) d.payload = ParseJsonText(d.text, "work item");  // from a worker
      if (!work_.on_result(d.index, d.payload)) stop_ = true;
    } catch (...) {
      if (!callback_error_) callback_error_ = std::current_exception();
      stop_ = true;
    }
  }

  void Read(const Message& m) {
    Request r;
    Wire{m.bytes}(r);
    if (r.stage > processes_.stage) {  // a worker that already began the next stage
      processes_.early.push_back(m);
      return;
    }
    const size_t w = static_cast<size_t>(m.source);
    slots_of_[w] = r.slots;
    times_of_[w] = r.times;
    if (work_.budget != nullptr) {
      const long total = work_.budget->steps += r.steps - steps_of_[w];
      if (work_.budget->max_steps > 0 && total >= work_.budget->max_steps) work_.budget->stop = true;
    }
    steps_of_[w] = r.steps;
    for (Done& d : r.done) Deliver(m.source, std::move(d));
    if (r.want_more) pending_.push_back(m.source);
  }

  // Once the budget is spent: no more items, and the workers stop theirs.
  void CheckBudget() {
    if (budget_spent_ || work_.budget == nullptr || !work_.budget->stop.load()) return;
    budget_spent_ = stop_ = true;
    for (int w = 1; w < processes_.size(); ++w) {
      processes_.Send(w, kTagStop, One(processes_.stage));
    }
  }

  // Answers the workers waiting for work: a batch, or the end of the stage
  // once every item is back. True if one was answered.
  bool Answer() {
    const bool any = !pending_.empty() && (!Exhausted() || Over());
    while (!pending_.empty() && (!Exhausted() || Over())) {
      const int w = pending_.front();
      pending_.pop_front();
      std::vector<long> batch =
          Exhausted() ? std::vector<long>{} : Hand(slots_of_[static_cast<size_t>(w)]);
      processes_.Send(w, kTagWork, Wire()(processes_.stage)(batch).Bytes());
      ended_ += batch.empty() ? 1 : 0;
    }
    return any;
  }

  Processes& processes_;
  const WorkItems& work_;
  std::vector<int> slots_of_;   // items each rank runs at once (0: not yet known)
  std::vector<long> steps_of_;  // each rank's budgeted steps, as last reported
  // Per rank, cumulative [ns]: compute, encode, idle, main-thread CPU.
  std::vector<std::array<std::int64_t, 4>> times_of_;
  std::optional<StopNote> note_;
  size_t next_{0};  // todo[next_] is the next index to hand out
  long out_{0};     // handed out, not yet back
  bool stop_{false}, budget_spent_{false};
  int ended_{0};              // workers told that the stage is over
  std::deque<int> pending_;  // workers waiting for an answer
  std::string error_;
  std::exception_ptr callback_error_;
};

// On a worker: true if `m` is the end of the job, whose exit code it keeps
// and acknowledges.
bool JobEnds(Processes& processes, const Message& m) {
  if (m.tag != kTagFinish) return false;
  processes.finish_code = static_cast<int>(One(m.bytes));
  processes.Send(0, kTagAck, std::string());
  return true;
}

// A worker's side of a stage. False if the job ended instead.
bool Serve(Processes& processes, const WorkItems& work) {
  const std::int64_t cpu0 = ThreadCpuNanoseconds();
  Times times;
  LocalWork local(work, /*encode=*/true, &times);
  bool asked = false;  // a request with want_more is unanswered
  Backoff backoff;
  long reported_steps = 0;
  Clock::time_point reported = Clock::now();
  for (;;) {
    Request r;
    r.done = local.Take();
    r.want_more = !asked && local.Low();
    r.steps = work.budget != nullptr ? work.budget->steps.load() : 0;
    // Steps also go to rank 0 while items run, at most every kQuietPoll,
    // so that a long simulation counts toward limits.max_steps before it ends.
    const bool steps_due = r.steps != reported_steps && Clock::now() - reported >= kQuietPoll;
    if (!r.done.empty() || r.want_more || steps_due) {
      r.stage = processes.stage;
      r.slots = local.slots();
      r.times = times.Totals(cpu0);
      processes.Send(0, kTagRequest, Wire()(r).Bytes());
      asked = asked || r.want_more;
      reported_steps = r.steps;
      reported = Clock::now();
    }
    Message m;
    if (!processes.Receive(0, Processes::kAny, &m)) {
      backoff.Adapt(times);
      local.Wait(asked ? backoff.Next() : kQuietPoll, !asked);
      continue;
    }
    backoff.Reset();
    if (JobEnds(processes, m)) return false;
    if (m.tag == kTagStop && One(m.bytes) == processes.stage && work.budget != nullptr) {
      work.budget->stop = true;
    }
    if (m.tag != kTagWork) continue;
    long stage = 0;  // rank 0 answers requests of the worker's stage only
    std::vector<long> batch;
    Wire{m.bytes}(stage)(batch);
    if (batch.empty()) return true;
    local.Add(batch);
    asked = false;
  }
}

}  // namespace

bool RunWorkItems(Processes& processes, const WorkItems& work) {
  ++processes.stage;
  if (processes.root()) return Coordinator(processes, work).Run();
  return Serve(processes, work);
}

int FinishJob(Processes& processes, int code) {
  if (!processes.distributed()) return code;
  Backoff backoff;
  Message m;
  if (processes.root()) {
    for (int w = 1; w < processes.size(); ++w) processes.Send(w, kTagFinish, One(code));
    // Everything a worker sent before its acknowledgement arrives first
    // (MPI keeps the order between two ranks): read and drop it.
    for (int acks = 0; acks < processes.size() - 1;) {
      if (processes.Receive(Processes::kAny, Processes::kAny, &m)) acks += m.tag == kTagAck;
      else std::this_thread::sleep_for(backoff.Next());
    }
  }
  while (!processes.root() && !processes.finish_code) {
    if (processes.Receive(0, Processes::kAny, &m)) JobEnds(processes, m);
    else std::this_thread::sleep_for(backoff.Next());
  }
  processes.Flush();
  return processes.root() ? code : *processes.finish_code;
}

JournaledRun RunJournaled(const RunContext& ctx, const JournaledItems& items,
                          const std::filesystem::path& journal_path,
                          const Journal::Identity& identity, const Journal::Accept& accept,
                          const std::function<void(long index, const Json& payload)>& keep) {
  // Everything in the staging directory goes but the journal and the stamp.
  for (const auto& entry : std::filesystem::directory_iterator(journal_path.parent_path())) {
    const std::filesystem::path n = entry.path().filename();
    if (n != journal_path.filename() && n != OutputDirectory::kStampFile &&
        n != std::string(OutputDirectory::kStampFile) + ".tmp") {
      std::filesystem::remove_all(entry.path());
    }
  }
  Journal journal(journal_path, identity);
  std::vector<char> done(static_cast<size_t>(identity.items), 0);
  JournaledRun run;
  run.resumed = journal.OpenStreaming(
      [&](const Journal::Record& r) {
        if (!accept(r)) return false;
        done[static_cast<size_t>(r.index)] = 1;
        return true;
      },
      ctx.err);
  Processes single;
  Processes& processes = ctx.processes != nullptr ? *ctx.processes : single;
  BudgetWatch watch(items.limits, ctx.stop);
  WorkItems work = items.work(watch.budget());
  work.budget = watch.budget();
  for (long i = 0; i < work.items; ++i) {
    if (!done[static_cast<size_t>(i)]) work.todo.push_back(i);
  }
  // Progress lines on ctx.err unless ctx.quiet, every update also going to
  // ctx.on_progress (`computed` items done in this run; `final` prints
  // regardless of time):
  //   sweep: 120/351 points (34%), 20 resumed, elapsed 10.2 s, ETA 19.7 s
  // At most two lines a second; on a terminal one line rewritten in place up
  // to five times a second. Nothing for the first second (quick jobs stay
  // quiet) except the final line.
  const bool tty = isatty(STDERR_FILENO) != 0;
  const Clock::time_point start = Clock::now();
  double last = -1.0;
  bool printed = false;
  const auto progress = [&](long computed, bool final) {
    const long done = run.resumed + computed;
    if (ctx.on_progress) ctx.on_progress(done, work.items);
    if (ctx.quiet || ctx.err == nullptr) return;
    const double elapsed = SecondsSince(start);
    if (!final && elapsed - last < (tty ? 0.2 : 0.5)) return;
    if (!final && !printed && elapsed < 1.0) return;  // quick jobs stay quiet
    last = elapsed;
    printed = true;
    std::ostringstream os;
    os << items.kind << ": " << done << "/" << work.items << " " << work.noun << " ("
       << std::fixed << std::setprecision(0)
       << 100.0 * static_cast<double>(done) / static_cast<double>(std::max(work.items, 1L))
       << "%)";
    if (run.resumed > 0) os << ", " << run.resumed << " resumed";
    os << std::setprecision(1) << ", elapsed " << elapsed << " s";
    if (!final && computed > 0) {
      os << ", ETA "
         << elapsed / static_cast<double>(computed) * static_cast<double>(work.items - done)
         << " s";
    }
    if (tty) {
      *ctx.err << "\r" << os.str() << "\033[K" << (final ? "\n" : "") << std::flush;
    } else {
      *ctx.err << os.str() << "\n" << std::flush;
    }
  };
  work.on_result = [&](long index, const Json& payload) {
    if (watch.exhausted() && !payload.value("ok", true)) return false;
    const bool appended = journal.Append(index, payload);
    keep(index, payload);
    progress(++run.computed, false);
    return appended;
  };
  if (processes.distributed()) {
    work.journal = journal.path();
    if (!ctx.quiet) work.stats = ctx.err;
  }
  RunWorkItems(processes, work);
  const long missing = work.items - run.resumed - run.computed;
  const bool stopped = watch.exhausted() && !journal.failed() && missing > 0;
  journal.Close();  // throws if an item could not be recorded
  progress(run.computed, true);
  if (stopped) {
    throw RuntimeError("stopped: " + watch.Reason() + " after " +
                       std::to_string(work.items - missing) + " of " +
                       std::to_string(work.items) + " " + work.noun);
  }
  if (missing > 0) {
    throw RuntimeError("the " + items.kind + " returned without " + std::to_string(missing) +
                       " of its " + work.noun);
  }
  return run;
}

void ServeJournaled(const RunContext& ctx, const JournaledItems& items) {
  RunBudget budget;  // rank 0 sets its stop: a limit, an interrupt
  WorkItems work = items.work(&budget);
  work.budget = &budget;
  RunWorkItems(*ctx.processes, work);
}

void CheckThreadsCanStart(int threads, const char* what) {
  const int workers =
      threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const size_t wanted = static_cast<size_t>(workers) + 1;
  // Every thread stays alive until the last one is started, so that the
  // stacks they reserve add up as a team's would. std::thread starts them
  // with default attributes: the stack size OpenMP's and the C++ library's
  // threads get when OMP_STACKSIZE is unset.
  std::promise<void> open;
  const std::shared_future<void> gate = open.get_future().share();
  std::vector<std::thread> started;
  started.reserve(wanted);  // the vector does not grow once threads hold the memory
  try {
    while (started.size() < wanted) started.emplace_back([gate] { gate.wait(); });
  } catch (const std::exception&) {  // std::system_error: no thread to be had
  }
  open.set_value();
  for (std::thread& t : started) t.join();
  if (started.size() < wanted) {
    throw InputError(std::string(what) + " = " + std::to_string(threads) +
                     ": this process can start only " + std::to_string(started.size()) +
                     " more threads (its address-space or process limit: ulimit -v, -u); "
                     "ask for fewer threads");
  }
}

}  // namespace stickslip::cli

#include "executor.h"

#include <pthread.h>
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
#include <iomanip>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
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

// A finished item: its payload if ok (as JSON text when it comes from
// another process), else the error message in `text`.
struct Done {
  long index{0};
  bool ok{false};
  std::string text;
  Json payload;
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
};

// Appends the integers to `bytes` and returns them.
std::string Ints(std::initializer_list<std::int64_t> values, std::string bytes = {}) {
  for (std::int64_t v : values) bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  return bytes;
}

// A message's fields in order; throws std::logic_error for one cut short.
class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  std::int64_t Int() {
    std::int64_t v = 0;
    Need(sizeof v);
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string Bytes() {
    const std::int64_t n = Int();
    Need(n < 0 ? bytes_.size() + 1 : static_cast<size_t>(n));
    pos_ += static_cast<size_t>(n);
    return bytes_.substr(pos_ - static_cast<size_t>(n), static_cast<size_t>(n));
  }

 private:
  void Need(size_t n) const {
    if (pos_ + n > bytes_.size()) throw std::logic_error("distributed: short message");
  }
  const std::string& bytes_;
  size_t pos_{0};
};

std::string EncodeRequest(const Request& r) {
  const auto& t = r.times;
  std::string bytes = Ints({r.stage, r.slots, t[0], t[1], t[2], t[3], r.steps, r.want_more,
                            static_cast<std::int64_t>(r.done.size())});
  for (const Done& d : r.done) {
    bytes = Ints({d.index, d.ok, static_cast<std::int64_t>(d.text.size())}, std::move(bytes));
    bytes += d.text;
  }
  return bytes;
}

Request DecodeRequest(const std::string& bytes) {
  Reader in(bytes);
  Request r;
  r.stage = static_cast<long>(in.Int());
  r.slots = static_cast<int>(in.Int());
  for (std::int64_t& t : r.times) t = in.Int();
  r.steps = static_cast<long>(in.Int());
  r.want_more = in.Int() != 0;
  r.done.resize(static_cast<size_t>(in.Int()));
  for (Done& d : r.done) {
    d.index = static_cast<long>(in.Int());
    d.ok = in.Int() != 0;
    d.text = in.Bytes();
  }
  return r;
}

// kTagWork: a batch of indices (empty: the end of stage `stage`).
std::string EncodeBatch(long stage, const std::vector<long>& indices) {
  std::string bytes = Ints({stage, static_cast<std::int64_t>(indices.size())});
  for (long i : indices) bytes = Ints({i}, std::move(bytes));
  return bytes;
}

std::vector<long> DecodeBatch(const std::string& bytes) {
  Reader in(bytes);
  in.Int();  // the stage: rank 0 answers requests of the worker's stage only
  std::vector<long> indices(static_cast<size_t>(in.Int()));
  for (long& i : indices) i = static_cast<long>(in.Int());
  return indices;
}

// kTagStop (a stage) and kTagFinish (an exit code): one integer.
long DecodeInt(const std::string& bytes) { return static_cast<long>(Reader(bytes).Int()); }

// Rank 0's last line when a signal ends a distributed stage (mpirun stopping
// the job after a rank died, a scheduler's time limit, Ctrl-C):
//   error: <label>: stopped by signal S; K of N <noun> are finished and kept
//   in <journal>; run the same command again to resume (if a rank died,
//   mpirun names it)
// after which the signal's default action ends the process. The handler may
// use async-signal-safe calls only, so the line's text and count live in one
// static record, written before the handlers are installed and, after that,
// only through Finished (an atomic counter): the one mutable global of the
// program's signal handling.
struct NoteText {
  char head[512];   // "error: <label>: stopped by signal "
  char tail[4096];  // " <noun> are finished and kept in <journal>; ...\n"
  long total{0};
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
  AppendText(line, &len, sizeof line, " of ");
  AppendNumber(line, &len, sizeof line, g_note.total);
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
                  " %s are finished and kept in %s; run the same command again to resume "
                  "(if a rank died, mpirun names it)\n",
                  noun.c_str(), journal.c_str());
    g_note.total = total;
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
    Request r = DecodeRequest(m.bytes);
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
      processes_.Send(w, kTagStop, Ints({processes_.stage}));
    }
  }

  // Answers the workers waiting for work: a batch, or the end of the stage
  // once every item is back. True if one was answered.
  bool Answer() {
    const bool any = !pending_.empty() && (!Exhausted() || Over());
    while (!pending_.empty() && (!Exhausted() || Over())) {
      const int w = pending_.front();
      pending_.pop_front();
      const std::vector<long> batch =
          Exhausted() ? std::vector<long>{} : Hand(slots_of_[static_cast<size_t>(w)]);
      processes_.Send(w, kTagWork, EncodeBatch(processes_.stage, batch));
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
      processes.Send(0, kTagRequest, EncodeRequest(r));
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
    if (m.tag == kTagFinish) {
      processes.finish_code = static_cast<int>(DecodeInt(m.bytes));
      processes.Send(0, kTagAck, std::string());
      return false;
    }
    if (m.tag == kTagStop && DecodeInt(m.bytes) == processes.stage && work.budget != nullptr) {
      work.budget->stop = true;
    }
    if (m.tag != kTagWork) continue;
    const std::vector<long> batch = DecodeBatch(m.bytes);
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
    for (int w = 1; w < processes.size(); ++w) processes.Send(w, kTagFinish, Ints({code}));
    // Everything a worker sent before its acknowledgement arrives first
    // (MPI keeps the order between two ranks): read and drop it.
    for (int acks = 0; acks < processes.size() - 1;) {
      if (processes.Receive(Processes::kAny, Processes::kAny, &m)) {
        acks += m.tag == kTagAck ? 1 : 0;
      } else {
        std::this_thread::sleep_for(backoff.Next());
      }
    }
  }
  while (!processes.root() && !processes.finish_code) {
    if (!processes.Receive(0, Processes::kAny, &m)) {
      std::this_thread::sleep_for(backoff.Next());
    } else if (m.tag == kTagFinish) {
      processes.finish_code = static_cast<int>(DecodeInt(m.bytes));
      processes.Send(0, kTagAck, std::string());
    }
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
  const int wanted = workers + 1;
  // Every thread stays alive until the last one is started, so that the
  // stacks they reserve add up as a team's would. Default attributes: the
  // stack size OpenMP's and the C++ library's threads get when
  // OMP_STACKSIZE is unset.
  struct Gate {
    std::mutex mutex;
    std::condition_variable opened;
    bool open{false};
  } gate;
  const auto wait_at_gate = [](void* arg) -> void* {
    Gate* g = static_cast<Gate*>(arg);
    std::unique_lock<std::mutex> lock(g->mutex);
    g->opened.wait(lock, [g] { return g->open; });
    return nullptr;
  };
  std::vector<pthread_t> started;
  started.reserve(static_cast<size_t>(wanted));  // no allocation once threads hold the memory
  for (pthread_t t; static_cast<int>(started.size()) < wanted &&
                    pthread_create(&t, nullptr, wait_at_gate, &gate) == 0;) {
    started.push_back(t);
  }
  {
    std::lock_guard<std::mutex> lock(gate.mutex);
    gate.open = true;
  }
  gate.opened.notify_all();
  for (pthread_t t : started) pthread_join(t, nullptr);
  if (static_cast<int>(started.size()) < wanted) {
    throw InputError(std::string(what) + " = " + std::to_string(threads) +
                     ": this process can start only " + std::to_string(started.size()) +
                     " more threads (its address-space or process limit: ulimit -v, -u); "
                     "ask for fewer threads");
  }
}

}  // namespace stickslip::cli

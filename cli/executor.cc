#include "executor.h"

#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <iomanip>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "errors.h"
#include "mpi_protocol.h"
#include "output_dir.h"
#include "progress.h"
#include "stickslip/simulator_pool.h"
#include "stop_signal.h"

namespace stickslip::cli {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::microseconds;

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
// own), the queue of indices they take from and their finished items. The
// main thread is woken when the queue falls to the low-water mark of two
// items per slot (time to ask for more), not for every finished item.
class LocalWork {
 public:
  LocalWork(const WorkItems& work, Times* times)
      : pool_(work.items_in_parallel ? work.threads : 1),
        low_water_(2 * static_cast<size_t>(pool_.size())) {
    thread_ = std::thread([this, &work, times] {
      pool_.ForEach(pool_.size(), [&](long, HybridSimulator& simulator) {
        long index = 0;
        for (Clock::time_point t0 = Clock::now(); Next(&index); t0 = Clock::now()) {
          const Clock::time_point t1 = Clock::now();
          Done d{index, false, {}};
          try {
            const Json payload = work.compute(index, simulator);
            const Clock::time_point t2 = Clock::now();
            d.text = payload.dump();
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
    std::vector<Done> d;
    d.swap(done_);
    return d;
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
      LocalWork local(work_, &times);
      slots_of_[0] = local.slots();
      if (!work_.journal.empty()) {
        note_.emplace(work_.label, work_.noun, work_.journal.string(), work_.items,
                      work_.items - static_cast<long>(work_.todo.size()));
      }
      std::vector<Message> early;
      early.swap(processes_.early);
      for (const Message& m : early) Read(m);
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
    times_of_[0] = {times.compute, times.encode, times.idle, ThreadCpuNanoseconds() - cpu0};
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
      if (!work_.on_result(d.index, ParseJsonText(d.text, "work item"))) stop_ = true;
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
      processes_.Send(w, kTagStop, EncodeInt(processes_.stage));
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
  LocalWork local(work, &times);
  bool asked = false;  // a request with want_more is unanswered
  Backoff backoff;
  for (;;) {
    Request r;
    r.done = local.Take();
    r.want_more = !asked && local.Low();
    if (!r.done.empty() || r.want_more) {
      r.stage = processes.stage;
      r.slots = local.slots();
      r.times = {times.compute.load(), times.encode.load(), times.idle.load(),
                 ThreadCpuNanoseconds() - cpu0};
      r.steps = work.budget != nullptr ? work.budget->steps.load() : 0;
      processes.Send(0, kTagRequest, EncodeRequest(r));
      asked = asked || r.want_more;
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
    for (int w = 1; w < processes.size(); ++w) processes.Send(w, kTagFinish, EncodeInt(code));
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
  OutputDirectory::ClearStagingExcept(journal_path.parent_path(),
                                      journal_path.filename().string());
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
  Progress progress(ctx, items.kind, work.noun, work.items, run.resumed);
  work.on_result = [&](long index, const Json& payload) {
    if (watch.exhausted() && !payload.value("ok", true)) return false;
    const bool appended = journal.Append(index, payload);
    keep(index, payload);
    progress.Update(++run.computed, false);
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
  progress.Update(run.computed, true);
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

}  // namespace stickslip::cli

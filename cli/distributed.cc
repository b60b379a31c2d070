// The processes of an MPI run and the coordinator/worker stage loop
// (distributed.h). Everything that calls MPI is in this file, between
// #ifdef STICKSLIP_HAVE_MPI guards; without MPI a stage runs on the threads
// of the one process through the same queue.
#include "distributed.h"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <iomanip>
#include <list>
#include <sstream>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#ifdef STICKSLIP_HAVE_MPI
#include <mpi.h>
#endif

#include "errors.h"
#include "stickslip/simulator_pool.h"

namespace stickslip::cli {

namespace {

constexpr int kTagRequest = 1;  // worker -> 0: results, and maybe a request for work
constexpr int kTagWork = 2;     // 0 -> worker: a batch; empty: the stage is over
constexpr int kTagFinish = 3;   // 0 -> worker: the job is over, with its exit code
constexpr int kTagAck = 4;      // worker -> 0: kTagFinish received

// Where one process's time went in a stage [ns, summed over its threads]:
// for the statistics line of rank 0.
struct Times {
  std::atomic<std::int64_t> compute{0};  // the items' own work
  std::atomic<std::int64_t> encode{0};   // payloads to JSON text
  std::atomic<std::int64_t> idle{0};     // compute threads waiting for the next index
  std::atomic<long> items{0};            // items computed
};

// Polling for messages. Open MPI's blocking calls spin, and waking a
// sleeping thread costs tens of microseconds of CPU on a loaded machine, so
// a process that waits for a message sleeps between polls: 50 us after a
// message and twice as long after each empty poll, up to a limit of half
// the mean time of an item so far (a process asks for more with two items
// per thread still queued, so an answer within half an item is in time),
// within [200 us, a cap]. A worker polls only while it waits for an answer;
// else it wakes when its queue runs low, and every 50 ms in case rank 0
// ended the job.
class Backoff {
 public:
  explicit Backoff(std::chrono::microseconds cap) : cap_(cap), limit_(cap) {}
  void Reset() { next_ = kFirst; }
  void Adapt(const Times& times) {
    const long n = times.items.load();
    if (n == 0) return;
    const std::int64_t half = times.compute.load() / n / 2000;  // [us]
    limit_ = std::chrono::microseconds(std::clamp<std::int64_t>(half, 200, cap_.count()));
  }
  std::chrono::microseconds Next() {
    const std::chrono::microseconds d = std::min(next_, limit_);
    next_ = std::min(limit_, 2 * next_);
    return d;
  }

 private:
  static constexpr std::chrono::microseconds kFirst{50};
  std::chrono::microseconds cap_, limit_;
  std::chrono::microseconds next_{kFirst};
};
constexpr std::chrono::microseconds kPollCap(10000);    // waiting for a message in a stage
constexpr std::chrono::microseconds kQuietPoll(50000);  // a worker with work queued

// Byte strings of 64-bit integers and length-prefixed bytes.
class Writer {
 public:
  void Int(std::int64_t v) { bytes_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void Bytes(const std::string& s) {
    Int(static_cast<std::int64_t>(s.size()));
    bytes_ += s;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  std::int64_t Int() {
    std::int64_t v = 0;
    if (pos_ + sizeof v > bytes_.size()) throw std::logic_error("distributed: short message");
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string Bytes() {
    const std::int64_t n = Int();
    if (n < 0 || pos_ + static_cast<size_t>(n) > bytes_.size()) {
      throw std::logic_error("distributed: short message");
    }
    std::string s = bytes_.substr(pos_, static_cast<size_t>(n));
    pos_ += static_cast<size_t>(n);
    return s;
  }

 private:
  const std::string& bytes_;
  size_t pos_{0};
};

// A finished item: its payload (JSON text), or an error message.
struct Done {
  long index{0};
  bool ok{false};
  std::string text;
};

std::int64_t Nanoseconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
}

// CPU time of the calling thread [ns].
std::int64_t ThreadCpuNanoseconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// The indices queued for this process's compute threads and their results.
// The main thread is woken only when the queue falls to its low water mark
// (time to ask for more), not for every finished item: results wait for its
// next poll or request.
class LocalWork {
 public:
  // Queued at most two items per compute thread: time to ask for more.
  void SetSlots(int slots) {
    std::lock_guard<std::mutex> lock(mutex_);
    low_water_ = 2 * static_cast<size_t>(slots);
  }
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
  // No more batches: compute threads return once the queue is empty.
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    work_cv_.notify_all();
  }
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
  void Finished(Done d) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_.push_back(std::move(d));
  }
  std::vector<Done> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Done> d;
    d.swap(done_);
    return d;
  }
  // Main thread: sleeps for `timeout`, or, if `until_low`, until the queue
  // is at the low water mark if that comes first.
  void Wait(std::chrono::microseconds timeout, bool until_low) {
    std::unique_lock<std::mutex> lock(mutex_);
    main_cv_.wait_for(lock, timeout, [&] { return until_low && queue_.size() <= low_water_; });
  }

 private:
  size_t low_water_{0};
  mutable std::mutex mutex_;
  std::condition_variable work_cv_, main_cv_;
  std::deque<long> queue_;
  std::vector<Done> done_;
  bool closed_{false};
};

// The compute threads of one process: one thread that runs a SimulatorPool
// whose threads each take indices from `local` until it is closed.
class ComputeThreads {
 public:
  ComputeThreads(const WorkItems& work, LocalWork* local, Times* times)
      : local_(local), pool_(work.items_in_parallel ? work.threads : 1) {
    local_->SetSlots(pool_.size());
    thread_ = std::thread([this, &work, times] {
      pool_.ForEach(pool_.size(), [this, &work, times](long, HybridSimulator& simulator) {
        using Clock = std::chrono::steady_clock;
        long index = 0;
        for (Clock::time_point t0 = Clock::now(); local_->Next(&index); t0 = Clock::now()) {
          const Clock::time_point t1 = Clock::now();
          Done d;
          d.index = index;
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
          local_->Finished(std::move(d));
        }
      });
    });
  }
  ~ComputeThreads() {
    local_->Close();
    thread_.join();
  }
  ComputeThreads(const ComputeThreads&) = delete;
  ComputeThreads& operator=(const ComputeThreads&) = delete;
  // Items this process runs at once.
  int slots() const { return pool_.size(); }

 private:
  LocalWork* local_;
  SimulatorPool pool_;
  std::thread thread_;
};

// What rank 0 prints if a signal ends it during a stage. Plain storage: the
// handler may only use async-signal-safe calls.
struct SignalNote {
  char head[512];   // "error: <label>: stopped by signal "
  char tail[4096];  // " <noun> are finished <kept_note>\n"
  long total{0};
  std::atomic<long> finished{0};
};
SignalNote g_note;

void AppendNumber(char* buffer, size_t* len, size_t cap, long v) {
  char digits[24];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v > 0 && n < 24);
  while (n > 0 && *len + 1 < cap) buffer[(*len)++] = digits[--n];
}

void AppendText(char* buffer, size_t* len, size_t cap, const char* s) {
  while (*s != '\0' && *len + 1 < cap) buffer[(*len)++] = *s++;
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

// Installs OnStopSignal for SIGTERM, SIGINT and SIGHUP while it lives.
class StopSignals {
 public:
  StopSignals(const WorkItems& work, long already_finished) : armed_(!work.journal.empty()) {
    if (!armed_) return;
    std::snprintf(g_note.head, sizeof g_note.head, "error: %s: stopped by signal ",
                  work.label.c_str());
    std::snprintf(g_note.tail, sizeof g_note.tail,
                  " %s are finished and kept in %s; run the same command again to resume "
                  "(if a rank died, mpirun names it)\n",
                  work.noun.c_str(), work.journal.c_str());
    g_note.total = work.items;
    g_note.finished = already_finished;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &sa, &old_[i]);
  }
  ~StopSignals() {
    if (!armed_) return;
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  static constexpr int kSignals[3] = {SIGTERM, SIGINT, SIGHUP};
  bool armed_;
  struct sigaction old_[3];
};

#ifdef STICKSLIP_HAVE_MPI
// Messages on their way. MPI_Send does not return before the receiver
// takes the message (Open MPI spins meanwhile, a millisecond and more when
// the receiver sleeps between polls), so every message is sent with
// MPI_Isend and its buffer kept here until MPI reports it delivered.
class Outbox {
 public:
  void Send(int dest, int tag, std::string bytes) {
    Reap();
    sends_.emplace_back();
    Pending& p = sends_.back();
    p.bytes = std::move(bytes);
    MPI_Isend(p.bytes.data(), static_cast<int>(p.bytes.size()), MPI_BYTE, dest, tag,
              MPI_COMM_WORLD, &p.request);
  }
  // Forgets the messages delivered so far.
  void Reap() {
    for (auto it = sends_.begin(); it != sends_.end();) {
      int done = 0;
      MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
      it = done ? sends_.erase(it) : std::next(it);
    }
  }
  // Waits until every message is delivered (before MPI_Finalize).
  void Flush() {
    while (!sends_.empty()) {
      Reap();
      if (!sends_.empty()) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

 private:
  struct Pending {
    std::string bytes;
    MPI_Request request{};
  };
  std::list<Pending> sends_;
};

Outbox& Messages() {
  static Outbox outbox;
  return outbox;
}

void Send(int dest, int tag, std::string bytes) { Messages().Send(dest, tag, std::move(bytes)); }

// Receives the message `status` describes (from MPI_Iprobe).
std::string Receive(const MPI_Status& status) {
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  std::string bytes(static_cast<size_t>(count), '\0');
  MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return bytes;
}

// A message waiting from `source` (MPI_ANY_SOURCE) with `tag` (MPI_ANY_TAG)?
bool Probe(int source, int tag, MPI_Status* status) {
  int flag = 0;
  MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, status);
  return flag != 0;
}
#endif

// Rank 0's side of a stage.
class Coordinator {
 public:
  Coordinator(Processes& processes, const WorkItems& work, long stage)
      : processes_(processes), work_(work), stage_(stage),
        slots_of_(static_cast<size_t>(processes.size()), 0),
        times_of_(static_cast<size_t>(processes.size()), std::array<std::int64_t, 4>{}) {}

  bool Run() {
    const auto start = std::chrono::steady_clock::now();
    const std::int64_t cpu0 = ThreadCpuNanoseconds();
    LocalWork local;
    Times times;
    bool more = true;
    {
      ComputeThreads compute(work_, &local, &times);
      slots_of_[0] = compute.slots();
      StopSignals signals(work_, work_.items - static_cast<long>(work_.todo.size()));
      for (auto& [source, bytes] : processes_.early_requests()) ReadRequest(source, bytes);
      processes_.early_requests().clear();
      Backoff backoff(kPollCap);
      while (!Over() || stopped_ < processes_.size() - 1) {
        bool event = false;
        if (!Exhausted() && local.Low()) {
          local.Add(Hand(slots_of_[0]));
          event = true;
        }
        for (Done& d : local.Take()) {
          Deliver(0, std::move(d));
          event = true;
        }
        if (Poll()) {
          backoff.Reset();
          event = true;
        }
        event = Answer() || event;
        backoff.Adapt(times);
        if (!event) local.Wait(backoff.Next(), !Exhausted());
      }
      more = !stop_;
    }
    times_of_[0] = {times.compute, times.encode, times.idle, ThreadCpuNanoseconds() - cpu0};
    if (work_.stats != nullptr && !work_.todo.empty()) {
      *work_.stats << Statistics(std::chrono::steady_clock::now() - start) << "\n";
    }
    if (callback_error_) std::rethrow_exception(callback_error_);
    if (!error_.empty()) throw RuntimeError(error_);
    return more;
  }

 private:
  bool Exhausted() const { return stop_ || next_ == work_.todo.size(); }
  bool Over() const { return Exhausted() && out_ == 0; }

  // "distributed: 351 points on 2 processes, 2 threads in all, 3.1 s: ..."
  std::string Statistics(std::chrono::steady_clock::duration wall) const {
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

  // The next batch for a process running `slots` items at once: at most four
  // per slot, fewer towards the end so that the last items spread over all
  // processes.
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
    ++g_note.finished;
    if (!d.ok) {
      if (error_.empty()) {
        error_ = "rank " + std::to_string(rank) + ": " + work_.noun + " item " +
                 std::to_string(d.index) + ": " + d.text;
      }
      stop_ = true;
      return;
    }
    try {
      if (!work_.on_result(d.index, ParseJsonText(d.text, "work item")) && !stop_) stop_ = true;
    } catch (...) {
      if (!callback_error_) callback_error_ = std::current_exception();
      stop_ = true;
    }
  }

  void ReadRequest(int source, const std::string& bytes) {
    Reader r(bytes);
    const long stage = static_cast<long>(r.Int());
    if (stage > stage_) {  // a worker that already began the next stage
      processes_.early_requests().emplace_back(source, bytes);
      return;
    }
    slots_of_[static_cast<size_t>(source)] = static_cast<int>(r.Int());
    for (std::int64_t& t : times_of_[static_cast<size_t>(source)]) t = r.Int();
    const bool want_more = r.Int() != 0;
    const long n = static_cast<long>(r.Int());
    for (long k = 0; k < n; ++k) {
      Done d;
      d.index = static_cast<long>(r.Int());
      d.ok = r.Int() != 0;
      d.text = r.Bytes();
      Deliver(source, std::move(d));
    }
    if (want_more) pending_.push_back(source);
  }

  // Reads every request waiting; true if there was one.
  bool Poll() {
    bool any = false;
#ifdef STICKSLIP_HAVE_MPI
    MPI_Status status;
    while (processes_.distributed() && Probe(MPI_ANY_SOURCE, kTagRequest, &status)) {
      ReadRequest(status.MPI_SOURCE, Receive(status));
      any = true;
    }
#endif
    return any;
  }

  // Answers the workers waiting for work: a batch, or the end of the stage
  // once every item is back. True if one was answered.
  bool Answer() {
    bool any = false;
#ifdef STICKSLIP_HAVE_MPI
    for (size_t k = 0; k < pending_.size();) {
      const int w = pending_[k];
      if (!Exhausted() || Over()) {
        const std::vector<long> batch = Exhausted() ? std::vector<long>{} : Hand(slots_of_[static_cast<size_t>(w)]);
        Writer m;
        m.Int(stage_);
        m.Int(static_cast<std::int64_t>(batch.size()));
        for (long i : batch) m.Int(i);
        Send(w, kTagWork, m.bytes());
        if (batch.empty()) ++stopped_;
        pending_.erase(pending_.begin() + static_cast<long>(k));
        any = true;
      } else {
        ++k;
      }
    }
#endif
    return any;
  }

  Processes& processes_;
  const WorkItems& work_;
  long stage_;
  std::vector<int> slots_of_;  // items each rank runs at once (0: not yet known)
  // Per rank, cumulative [ns]: compute, encode, idle, main-thread CPU.
  std::vector<std::array<std::int64_t, 4>> times_of_;
  size_t next_{0};             // todo[next_] is the next index to hand out
  long out_{0};                // handed out, not yet back
  bool stop_{false};
  int stopped_{0};             // workers told that the stage is over
  std::vector<int> pending_;   // workers waiting for an answer
  std::string error_;
  std::exception_ptr callback_error_;
};

#ifdef STICKSLIP_HAVE_MPI
// A worker's side of a stage. False if the job ended instead.
bool Serve(Processes& processes, const WorkItems& work, long stage) {
  const std::int64_t cpu0 = ThreadCpuNanoseconds();
  LocalWork local;
  Times times;
  ComputeThreads compute(work, &local, &times);
  const size_t slots = static_cast<size_t>(compute.slots());
  bool asked = false;  // a request with want_more is unanswered
  Backoff backoff(kPollCap);
  for (;;) {
    const std::vector<Done> done = local.Take();
    const bool want = !asked && local.Low();
    if (!done.empty() || want) {
      Writer m;
      m.Int(stage);
      m.Int(static_cast<std::int64_t>(slots));
      for (std::int64_t t : {times.compute.load(), times.encode.load(), times.idle.load(),
                             ThreadCpuNanoseconds() - cpu0}) {
        m.Int(t);
      }
      m.Int(want ? 1 : 0);
      m.Int(static_cast<std::int64_t>(done.size()));
      for (const Done& d : done) {
        m.Int(d.index);
        m.Int(d.ok ? 1 : 0);
        m.Bytes(d.text);
      }
      Send(0, kTagRequest, m.bytes());
      asked = asked || want;
    }
    MPI_Status status;
    if (!Probe(0, MPI_ANY_TAG, &status)) {
      backoff.Adapt(times);
      local.Wait(asked ? backoff.Next() : kQuietPoll, !asked);
      continue;
    }
    backoff.Reset();
    const std::string bytes = Receive(status);
    Reader r(bytes);
    if (status.MPI_TAG == kTagFinish) {
      processes.SetFinished(static_cast<int>(r.Int()));
      Send(0, kTagAck, std::string());
      return false;
    }
    if (status.MPI_TAG != kTagWork) continue;
    r.Int();  // the stage: always this one (rank 0 answers requests of its stage only)
    const long n = static_cast<long>(r.Int());
    if (n == 0) return true;
    std::vector<long> batch(static_cast<size_t>(n));
    for (long& i : batch) i = static_cast<long>(r.Int());
    local.Add(batch);
    asked = false;
  }
}

bool Launched() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}
#endif

}  // namespace

Processes::Processes(int* argc, char*** argv) {
#ifdef STICKSLIP_HAVE_MPI
  if (!Launched()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
#else
  (void)argc;
  (void)argv;
#endif
}

Processes::~Processes() {
#ifdef STICKSLIP_HAVE_MPI
  if (mpi_) MPI_Finalize();
#endif
}

bool Processes::Available() {
#ifdef STICKSLIP_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool Processes::Agree(const std::string& text, std::string* differs) const {
#ifdef STICKSLIP_HAVE_MPI
  if (!distributed()) return true;
  auto broadcast = [](std::string s, int root) {
    long n = static_cast<long>(s.size());
    MPI_Bcast(&n, 1, MPI_LONG, root, MPI_COMM_WORLD);
    s.resize(static_cast<size_t>(n));
    MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD);
    return s;
  };
  const std::string first = broadcast(text, 0);
  int mine = text == first ? size_ : rank_, lowest = size_;
  MPI_Allreduce(&mine, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (lowest == size_) return true;
  const std::string other = broadcast(text, lowest);
  if (differs != nullptr) {
    *differs = "rank " + std::to_string(lowest) + " has " + other + ", rank 0 has " + first;
  }
  return false;
#else
  (void)text;
  (void)differs;
  return true;
#endif
}

bool Processes::AllOk(bool ok) const {
#ifdef STICKSLIP_HAVE_MPI
  if (!distributed()) return ok;
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all == 1;
#else
  return ok;
#endif
}

bool Processes::RootValue(bool value) const {
#ifdef STICKSLIP_HAVE_MPI
  if (!distributed()) return value;
  int v = value ? 1 : 0;
  MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return v == 1;
#else
  return value;
#endif
}

int Processes::Finish(int code) {
#ifdef STICKSLIP_HAVE_MPI
  if (!distributed()) return code;
  MPI_Status status;
  if (root()) {
    Writer m;
    m.Int(code);
    for (int w = 1; w < size_; ++w) Send(w, kTagFinish, m.bytes());
    // Everything a worker sent before its acknowledgement arrives first
    // (MPI keeps the order between two ranks): read and drop it.
    Backoff backoff(kPollCap);
    for (int acks = 0; acks < size_ - 1;) {
      if (!Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, &status)) {
        std::this_thread::sleep_for(backoff.Next());
        continue;
      }
      Receive(status);
      acks += status.MPI_TAG == kTagAck ? 1 : 0;
    }
    Messages().Flush();
    return code;
  }
  Backoff backoff(kPollCap);
  while (!finished_) {
    if (!Probe(0, MPI_ANY_TAG, &status)) {
      std::this_thread::sleep_for(backoff.Next());
      continue;
    }
    const std::string bytes = Receive(status);
    if (status.MPI_TAG != kTagFinish) continue;
    Reader r(bytes);
    SetFinished(static_cast<int>(r.Int()));
    Send(0, kTagAck, std::string());
  }
  Messages().Flush();
  return finish_code_;
#else
  return code;
#endif
}

void Processes::Abort(int code) const {
#ifdef STICKSLIP_HAVE_MPI
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

bool RunWorkItems(Processes& processes, const WorkItems& work) {
  const long stage = processes.NextStage();
  if (processes.root()) return Coordinator(processes, work, stage).Run();
#ifdef STICKSLIP_HAVE_MPI
  return Serve(processes, work, stage);
#else
  return true;
#endif
}

}  // namespace stickslip::cli

// The processes of an MPI run and the coordinator/worker stage loop
// (distributed.h). Everything that calls MPI is in this file, between
// #ifdef STICKSLIP_HAVE_MPI guards; without MPI a stage runs on the threads
// of the one process through the same queue.
#include "distributed.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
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
// How long a process waiting for messages sleeps between polls: short
// against a run (1.6 to 16 ms), long enough that idle ranks cost nothing.
constexpr std::chrono::microseconds kPoll(500);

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

// The indices queued for this process's compute threads and their results.
class LocalWork {
 public:
  void Add(const std::vector<long>& batch) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.insert(queue_.end(), batch.begin(), batch.end());
    }
    work_cv_.notify_all();
  }
  size_t Queued() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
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
    done_cv_.notify_all();  // the queue shrank: the main thread may ask for more
    return true;
  }
  void Finished(Done d) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.push_back(std::move(d));
    }
    done_cv_.notify_all();
  }
  std::vector<Done> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Done> d;
    d.swap(done_);
    return d;
  }
  // Main thread: returns when an item finished or was taken, or after `timeout`.
  void Wait(std::chrono::microseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait_for(lock, timeout);
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable work_cv_, done_cv_;
  std::deque<long> queue_;
  std::vector<Done> done_;
  bool closed_{false};
};

// The compute threads of one process: one thread that runs a SimulatorPool
// whose threads each take indices from `local` until it is closed.
class ComputeThreads {
 public:
  ComputeThreads(const WorkItems& work, LocalWork* local)
      : local_(local), pool_(work.items_in_parallel ? work.threads : 1) {
    thread_ = std::thread([this, &work] {
      pool_.ForEach(pool_.size(), [this, &work](long, HybridSimulator& simulator) {
        long index = 0;
        while (local_->Next(&index)) {
          Done d;
          d.index = index;
          try {
            d.text = work.compute(index, simulator).dump();
            d.ok = true;
          } catch (const std::exception& e) {
            d.text = e.what();
          }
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
void Send(int dest, int tag, const std::string& bytes) {
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD);
}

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
        slots_of_(static_cast<size_t>(processes.size()), 0) {}

  bool Run() {
    LocalWork local;
    bool more = true;
    {
      ComputeThreads compute(work_, &local);
      slots_of_[0] = compute.slots();
      StopSignals signals(work_, work_.items - static_cast<long>(work_.todo.size()));
      for (auto& [source, bytes] : processes_.early_requests()) ReadRequest(source, bytes);
      processes_.early_requests().clear();
      while (!Over() || stopped_ < processes_.size() - 1) {
        bool event = false;
        if (!Exhausted() && local.Queued() <= static_cast<size_t>(slots_of_[0])) {
          local.Add(Hand(slots_of_[0]));
          event = true;
        }
        for (Done& d : local.Take()) {
          Deliver(0, std::move(d));
          event = true;
        }
        event = Poll() || event;
        event = Answer() || event;
        if (!event) local.Wait(kPoll);
      }
      more = !stop_;
    }
    if (callback_error_) std::rethrow_exception(callback_error_);
    if (!error_.empty()) throw RuntimeError(error_);
    return more;
  }

 private:
  bool Exhausted() const { return stop_ || next_ == work_.todo.size(); }
  bool Over() const { return Exhausted() && out_ == 0; }

  // The next batch for a process running `slots` items at once: at most two
  // per slot, fewer towards the end so that the last items spread over all
  // processes.
  std::vector<long> Hand(int slots) {
    long known = 0;
    for (int s : slots_of_) known += s > 0 ? s : slots_of_[0];
    const long remaining = static_cast<long>(work_.todo.size() - next_);
    const long size = std::max(1L, std::min(2L * slots, (remaining + 2 * known - 1) / (2 * known)));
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
  LocalWork local;
  ComputeThreads compute(work, &local);
  const size_t slots = static_cast<size_t>(compute.slots());
  bool asked = false;  // a request with want_more is unanswered
  for (;;) {
    const std::vector<Done> done = local.Take();
    const bool want = !asked && local.Queued() <= slots;
    if (!done.empty() || want) {
      Writer m;
      m.Int(stage);
      m.Int(static_cast<std::int64_t>(slots));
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
      local.Wait(kPoll);
      continue;
    }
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
    for (int acks = 0; acks < size_ - 1;) {
      if (!Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, &status)) {
        std::this_thread::sleep_for(kPoll);
        continue;
      }
      Receive(status);
      acks += status.MPI_TAG == kTagAck ? 1 : 0;
    }
    return code;
  }
  while (!finished_) {
    if (!Probe(0, MPI_ANY_TAG, &status)) {
      std::this_thread::sleep_for(kPoll);
      continue;
    }
    const std::string bytes = Receive(status);
    if (status.MPI_TAG != kTagFinish) continue;
    Reader r(bytes);
    SetFinished(static_cast<int>(r.Int()));
    Send(0, kTagAck, std::string());
  }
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

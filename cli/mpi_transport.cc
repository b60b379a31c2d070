// Every MPI call of stickslip, between #ifdef STICKSLIP_HAVE_MPI guards.
#include "mpi_transport.h"

#include <chrono>
#include <cstdlib>
#include <thread>

#ifdef STICKSLIP_HAVE_MPI
#include <mpi.h>
#endif

namespace stickslip::cli {

#ifdef STICKSLIP_HAVE_MPI
struct Processes::Pending {
  std::string bytes;
  MPI_Request request{};
};

namespace {

bool Launched() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

}  // namespace

Processes::Processes(int* argc, char*** argv) {
  if (!Launched()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Processes::~Processes() {
  Flush();
  if (mpi_) MPI_Finalize();
}

bool Processes::Available() { return true; }

bool Processes::Agree(const std::string& text, std::string* differs) const {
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
}

bool Processes::AllOk(bool ok) const {
  if (!distributed()) return ok;
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all == 1;
}

bool Processes::RootValue(bool value) const {
  if (!distributed()) return value;
  int v = value ? 1 : 0;
  MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return v == 1;
}

void Processes::Abort(int code) const {
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

void Processes::Send(int dest, int tag, std::string bytes) {
  if (!mpi_) return;
  Reap();
  // MPI_Send would not return before the receiver takes the message (Open
  // MPI spins meanwhile, a millisecond and more when the receiver sleeps
  // between polls): the buffer waits in sends_ instead.
  sends_.push_back(std::make_unique<Pending>());
  Pending& p = *sends_.back();
  p.bytes = std::move(bytes);
  MPI_Isend(p.bytes.data(), static_cast<int>(p.bytes.size()), MPI_BYTE, dest, tag,
            MPI_COMM_WORLD, &p.request);
}

bool Processes::Receive(int source, int tag, Message* m) {
  if (!mpi_) return false;
  int flag = 0, count = 0;
  MPI_Status status;
  MPI_Iprobe(source == kAny ? MPI_ANY_SOURCE : source, tag == kAny ? MPI_ANY_TAG : tag,
             MPI_COMM_WORLD, &flag, &status);
  if (flag == 0) return false;
  MPI_Get_count(&status, MPI_BYTE, &count);
  m->source = status.MPI_SOURCE;
  m->tag = status.MPI_TAG;
  m->bytes.assign(static_cast<size_t>(count), '\0');
  MPI_Recv(m->bytes.data(), count, MPI_BYTE, m->source, m->tag, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return true;
}

void Processes::Reap() {
  for (auto it = sends_.begin(); it != sends_.end();) {
    int done = 0;
    MPI_Test(&(*it)->request, &done, MPI_STATUS_IGNORE);
    it = done ? sends_.erase(it) : std::next(it);
  }
}

#else  // one process, no one to talk to
struct Processes::Pending {};
Processes::Processes(int*, char***) {}
Processes::~Processes() = default;
bool Processes::Available() { return false; }
bool Processes::Agree(const std::string&, std::string*) const { return true; }
bool Processes::AllOk(bool ok) const { return ok; }
bool Processes::RootValue(bool value) const { return value; }
void Processes::Abort(int code) const { std::exit(code); }
void Processes::Send(int, int, std::string) {}
bool Processes::Receive(int, int, Message*) { return false; }
void Processes::Reap() {}
#endif

Processes::Processes() = default;

void Processes::Flush() {
  for (Reap(); !sends_.empty(); Reap()) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

}  // namespace stickslip::cli

// cli/mpi_transport.h — the processes of an MPI run and every MPI call.
//
//   mpirun -np K stickslip run JOB.json --out DIR [--threads T]
//
// starts K copies of stickslip. Rank 0 alone touches the result directory
// and prints progress; ranks 1 .. K-1 read and parse the same job file, take
// part in its distributed stages (executor.h) and write nothing.
//
// Messages are point-to-point byte strings on MPI_COMM_WORLD, sent and
// received only by each process's main thread (MPI_THREAD_FUNNELED);
// compute threads never call MPI. Send never waits for the receiver: the
// bytes are kept until MPI reports them delivered.
//
// Without an MPI launcher (none of OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_SIZE
// in the environment), or in a binary built without MPI (CMake option
// STICKSLIP_MPI off or MPI not found), Processes is a single process, MPI is
// never initialised, and Send and Receive have no one to talk to.
#ifndef STICKSLIP_CLI_MPI_TRANSPORT_H_
#define STICKSLIP_CLI_MPI_TRANSPORT_H_

#include <list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace stickslip::cli {

// A received message.
struct Message {
  int source{0};
  int tag{0};
  std::string bytes;
};

class Processes {
 public:
  static constexpr int kAny = -1;  // Receive: any source, or any tag

  // One process (rank 0 of 1), MPI untouched.
  Processes();
  // Initialises MPI (MPI_THREAD_FUNNELED) if the binary has MPI and an MPI
  // launcher started this process; else a single process.
  Processes(int* argc, char*** argv);
  // Waits until every message sent is delivered, then finalises MPI if it
  // was initialised.
  ~Processes();
  Processes(const Processes&) = delete;
  Processes& operator=(const Processes&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  // More than one process: jobs distribute their stages.
  bool distributed() const { return size_ > 1; }
  // True if this binary was built with MPI.
  static bool Available();

  // Collective. True if every rank passes the same `text`; else false and
  // *differs (on every rank) names the first rank whose text differs from
  // rank 0's and both texts: "rank 2 has X, rank 0 has Y".
  bool Agree(const std::string& text, std::string* differs) const;
  // Collective. The logical AND of `ok` over the ranks.
  bool AllOk(bool ok) const;
  // Collective. Rank 0's `value`, on every rank.
  bool RootValue(bool value) const;
  // Ends every process of the job now with `code` (MPI_Abort): for an
  // error that leaves the ranks out of step. Without MPI: std::exit.
  [[noreturn]] void Abort(int code) const;

  // Sends `bytes` to rank `dest` with `tag` (MPI_Isend) and returns at once.
  void Send(int dest, int tag, std::string bytes);
  // Takes the next message from `source` with `tag` (either may be kAny) if
  // one has arrived: true and *m; false at once otherwise.
  bool Receive(int source, int tag, Message* m);
  // Waits until every message sent is delivered.
  void Flush();

  // The executor's bookkeeping across stages (executor.cc): the number of
  // the last stage begun; requests of a later stage that reached rank 0
  // early; on a worker, rank 0's exit code once the end of the job arrived.
  long stage{0};
  std::vector<Message> early;
  std::optional<int> finish_code;

 private:
  struct Pending;
  void Reap();

  int rank_{0};
  int size_{1};
  bool mpi_{false};
  std::list<std::unique_ptr<Pending>> sends_;
};

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_MPI_TRANSPORT_H_

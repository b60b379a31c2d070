// cli/mpi_protocol.h — the messages of a distributed stage (executor.h) and
// their byte layout.
//
// Every message is a byte string of 64-bit integers (host byte order: the
// ranks of one job run the same binary) and length-prefixed byte strings.
// s is the stage's number (every rank counts its stages from 1):
//   worker -> 0  kTagRequest {s, slots, 4 times [ns], steps, want_more,
//                             n, n x (index, ok, text)}
//   0 -> worker  kTagWork    {s, n, n x index}; n = 0: the stage is over
//   0 -> worker  kTagStop    {s}: the job's budget (limits) is spent
//   0 -> worker  kTagFinish  {exit code}: the job is over
//   worker -> 0  kTagAck     {}: kTagFinish received
#ifndef STICKSLIP_CLI_MPI_PROTOCOL_H_
#define STICKSLIP_CLI_MPI_PROTOCOL_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace stickslip::cli {

enum MessageTag : int {
  kTagRequest = 1,
  kTagWork = 2,
  kTagFinish = 3,
  kTagAck = 4,
  kTagStop = 5,
};

// A finished item: its payload (JSON text) if ok, else the error message.
struct Done {
  long index{0};
  bool ok{false};
  std::string text;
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

std::string EncodeRequest(const Request& r);
// Throws std::logic_error for a message cut short.
Request DecodeRequest(const std::string& bytes);

// kTagWork: a batch of indices (empty: the end of stage `stage`).
std::string EncodeBatch(long stage, const std::vector<long>& indices);
std::vector<long> DecodeBatch(const std::string& bytes);

// kTagStop (a stage) and kTagFinish (an exit code): one integer.
std::string EncodeInt(long value);
long DecodeInt(const std::string& bytes);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_MPI_PROTOCOL_H_

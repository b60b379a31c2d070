// cli/stop_signal.h — rank 0's last line when a signal ends a distributed
// stage (mpirun stopping the job after a rank died, a scheduler's time
// limit, Ctrl-C):
//   error: <label>: stopped by signal S; K of N <noun> are finished and kept
//   in <journal>; run the same command again to resume (if a rank died,
//   mpirun names it)
// after which the signal's default action ends the process.
#ifndef STICKSLIP_CLI_STOP_SIGNAL_H_
#define STICKSLIP_CLI_STOP_SIGNAL_H_

#include <signal.h>

#include <string>

namespace stickslip::cli {

// Handles SIGTERM, SIGINT and SIGHUP while it lives (the previous handlers
// come back at destruction). The handler may use async-signal-safe calls
// only, so the line's text and count live in one static record in
// stop_signal.cc, written before the handlers are installed and, after
// that, only through Finished (an atomic counter): the one mutable global
// of the program's signal handling. One StopNote at a time.
class StopNote {
 public:
  // `finished` of `total` items are in `journal` already.
  StopNote(const std::string& label, const std::string& noun, const std::string& journal,
           long total, long finished);
  ~StopNote();
  StopNote(const StopNote&) = delete;
  StopNote& operator=(const StopNote&) = delete;
  // One more item is finished (kept, or about to be, in the journal).
  void Finished();

 private:
  struct sigaction old_[3];
};

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_STOP_SIGNAL_H_

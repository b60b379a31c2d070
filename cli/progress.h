// cli/progress.h — progress lines on stderr for jobs made of many work items.
//
//   sweep: 120/351 points (34%), 20 resumed, elapsed 10.2 s, ETA 19.7 s
//
// At most two lines a second; on a terminal one line rewritten in place up
// to five times a second. Nothing for the first second (quick jobs stay
// quiet) except the final line.
#ifndef STICKSLIP_CLI_PROGRESS_H_
#define STICKSLIP_CLI_PROGRESS_H_

#include <chrono>
#include <functional>
#include <ostream>
#include <string>

#include "job.h"

namespace stickslip::cli {

class Progress {
 public:
  // `label` starts the line ("sweep"), `noun` names the items ("points").
  // `total` items, of which `resumed` were done before this run. Lines go
  // to ctx.err unless ctx.quiet; every update also goes to ctx.on_progress.
  Progress(const RunContext& ctx, std::string label, std::string noun, long total,
           long resumed);
  // `computed` items done in this run; `final` prints regardless of time.
  void Update(long computed, bool final);

 private:
  std::ostream* err_;
  bool enabled_;
  std::function<void(long, long)> observer_;
  bool tty_;
  std::string label_, noun_;
  long total_, resumed_;
  std::chrono::steady_clock::time_point start_;
  double last_{-1.0};
  bool printed_{false};
};

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_PROGRESS_H_

#include "progress.h"

#include <unistd.h>

#include <iomanip>
#include <sstream>

#include "job_common.h"

namespace stickslip::cli {

Progress::Progress(const RunContext& ctx, std::string label, std::string noun, long total,
                   long resumed)
    : err_(ctx.err),
      enabled_(!ctx.quiet && ctx.err != nullptr),
      observer_(ctx.on_progress),
      tty_(isatty(STDERR_FILENO) != 0),
      label_(std::move(label)),
      noun_(std::move(noun)),
      total_(total),
      resumed_(resumed),
      start_(std::chrono::steady_clock::now()) {}

void Progress::Update(long computed, bool final) {
  if (observer_) observer_(resumed_ + computed, total_);
  if (!enabled_) return;
  const double elapsed = SecondsSince(start_);
  const double interval = tty_ ? 0.2 : 0.5;
  if (!final && elapsed - last_ < interval) return;
  if (!final && !printed_ && elapsed < 1.0) return;  // quick jobs stay quiet
  last_ = elapsed;
  printed_ = true;
  const long done = resumed_ + computed;
  const long remaining = total_ - done;
  std::ostringstream os;
  os << label_ << ": " << done << "/" << total_ << " " << noun_ << " (" << std::fixed
     << std::setprecision(0)
     << 100.0 * static_cast<double>(done) / static_cast<double>(total_ > 0 ? total_ : 1) << "%)";
  if (resumed_ > 0) os << ", " << resumed_ << " resumed";
  os << std::setprecision(1) << ", elapsed " << elapsed << " s";
  if (!final && computed > 0) {
    os << ", ETA " << elapsed / static_cast<double>(computed) * static_cast<double>(remaining)
       << " s";
  }
  if (tty_) {
    *err_ << "\r" << os.str() << "\033[K" << (final ? "\n" : "") << std::flush;
  } else {
    *err_ << os.str() << "\n" << std::flush;
  }
}

}  // namespace stickslip::cli

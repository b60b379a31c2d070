#include "stop_signal.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace stickslip::cli {

namespace {

constexpr int kSignals[3] = {SIGTERM, SIGINT, SIGHUP};

// The line of the header, before and after the signal's number and count.
struct Note {
  char head[512];   // "error: <label>: stopped by signal "
  char tail[4096];  // " <noun> are finished and kept in <journal>; ...\n"
  long total{0};
  std::atomic<long> finished{0};
};
Note g_note;

void Append(char* line, size_t* len, size_t cap, const char* s) {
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
  Append(line, &len, sizeof line, g_note.head);
  AppendNumber(line, &len, sizeof line, sig);
  Append(line, &len, sizeof line, "; ");
  AppendNumber(line, &len, sizeof line, g_note.finished.load());
  Append(line, &len, sizeof line, " of ");
  AppendNumber(line, &len, sizeof line, g_note.total);
  Append(line, &len, sizeof line, g_note.tail);
  ssize_t ignored = write(STDERR_FILENO, line, len);
  (void)ignored;
  signal(sig, SIG_DFL);
  raise(sig);
}

}  // namespace

StopNote::StopNote(const std::string& label, const std::string& noun,
                   const std::string& journal, long total, long finished) {
  std::snprintf(g_note.head, sizeof g_note.head, "error: %s: stopped by signal ", label.c_str());
  std::snprintf(g_note.tail, sizeof g_note.tail,
                " %s are finished and kept in %s; run the same command again to resume "
                "(if a rank died, mpirun names it)\n",
                noun.c_str(), journal.c_str());
  g_note.total = total;
  g_note.finished = finished;
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &sa, &old_[i]);
}

StopNote::~StopNote() {
  for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &old_[i], nullptr);
}

void StopNote::Finished() { ++g_note.finished; }

}  // namespace stickslip::cli

#include "fault.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <string>

namespace stickslip::cli {

namespace {

struct CrashSpec {
  std::string point;  // empty: no crash point armed
  long count{1};
};

const CrashSpec& Spec() {
  static const CrashSpec spec = [] {
    CrashSpec s;
    const char* env = std::getenv("STICKSLIP_CRASH_AT");
    if (env == nullptr || *env == '\0') return s;
    s.point = env;
    const size_t colon = s.point.find(':');
    if (colon != std::string::npos) {
      s.count = std::max(1L, std::atol(s.point.c_str() + colon + 1));
      s.point.resize(colon);
    }
    return s;
  }();
  return spec;
}

}  // namespace

void CrashPoint(const char* point) {
  const CrashSpec& spec = Spec();
  if (spec.point.empty() || spec.point != point) return;
  static std::atomic<long> passes{0};
  if (++passes == spec.count) {
    ::kill(::getpid(), SIGKILL);
    ::_exit(137);  // not reached
  }
}

}  // namespace stickslip::cli

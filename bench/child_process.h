// bench/child_process.h — peak memory of a program run in a fresh process.
//
// ru_maxrss is a high-water mark: inside one process the first large run
// would hide the others, so each memory benchmark runs its workload in a
// child process and reads the child's peak resident set size from wait4().
#ifndef STICKSLIP_BENCH_CHILD_PROCESS_H_
#define STICKSLIP_BENCH_CHILD_PROCESS_H_

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

namespace stickslip::bench {

// Runs `program` with `args` (argv[1...]) and waits for it. True if it
// exited with status 0; then *peak_rss_kib is its peak resident set size
// [KiB] (Linux ru_maxrss). Else *error says why. stdout and stderr of the
// child go to /dev/null when `quiet`.
inline bool RunChildPeakRss(const std::string& program, const std::vector<std::string>& args,
                            bool quiet, long* peak_rss_kib, std::string* error) {
  std::vector<std::string> storage = {program};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    return false;
  }
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    if (quiet) {
      const int devnull = open("/dev/null", O_WRONLY);
      dup2(devnull, STDOUT_FILENO);
      dup2(devnull, STDERR_FILENO);
    }
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  struct rusage usage {};
  if (wait4(pid, &status, 0, &usage) != pid) {
    *error = std::string("wait4: ") + std::strerror(errno);
    return false;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    *error = program + " failed, wait status " + std::to_string(status);
    return false;
  }
  *peak_rss_kib = usage.ru_maxrss;  // Linux: kibibytes
  return true;
}

}  // namespace stickslip::bench

#endif  // STICKSLIP_BENCH_CHILD_PROCESS_H_

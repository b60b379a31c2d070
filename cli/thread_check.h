// cli/thread_check.h — whether this process can start the threads a job asks for.
//
// OpenMP (libgomp) ends the whole process with its own message when it
// cannot create a team's thread (exit 1, a staging directory left behind),
// and Ceres's thread pool throws from inside a solve. A process under an
// address-space limit (`ulimit -v`: each thread reserves a stack of
// RLIMIT_STACK, 8 MiB by default) or a process-count limit can start far
// fewer threads than the 4096 `--threads` accepts, so a run checks first,
// before its output directory exists, and refuses the request as bad input.
#ifndef STICKSLIP_CLI_THREAD_CHECK_H_
#define STICKSLIP_CLI_THREAD_CHECK_H_

namespace stickslip::cli {

// Starts up to `wanted` threads with the default attributes (the stack size
// OpenMP's and the C++ library's threads get when OMP_STACKSIZE is unset),
// each waiting until all are started or one could not be, then joins them.
// Returns how many started (0 <= result <= wanted).
int StartableThreads(int wanted);

// Throws InputError "<what> = <threads>: this process can start only K more
// threads ..." when fewer than threads + 1 threads can be started (the
// job's workers and one helper: a budget watcher, a progress thread).
// threads = 0 stands for all cores (std::thread::hardware_concurrency()).
// `what` names the setting ("--threads" or the job's field).
void CheckThreadsCanStart(int threads, const char* what);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_THREAD_CHECK_H_

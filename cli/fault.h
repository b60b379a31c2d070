// cli/fault.h — crash points for tests of what a kill -9 leaves behind.
//
// The environment variable STICKSLIP_CRASH_AT=<point>[:<n>] makes the
// process kill itself with SIGKILL (as kill -9 would, no clean-up of any
// kind) the n-th time (default 1) it passes CrashPoint(<point>). Points:
//   commit-marked     the staging directory is marked complete
//   commit-moved-old  an earlier DIR has been renamed to DIR.old
//   commit-moved-new  DIR.partial has been renamed to DIR (DIR.old not yet removed)
//   remove-entry      one entry of a directory being removed (DIR.old, a stale
//                     DIR.partial) is gone; its stamp is removed last
//   journal-record    a journal record (a sweep point, ...) has been written
//   stamp-written     a directory's stamp is written to its ".tmp" file, not
//                     yet renamed into place (first pass: a fresh DIR.partial)
// Unset, as for every user, a crash point costs one branch on a cached
// flag. The tests in tests/cli/crash_recovery_test.cc use it.
#ifndef STICKSLIP_CLI_FAULT_H_
#define STICKSLIP_CLI_FAULT_H_

namespace stickslip::cli {

// Kills the process here if STICKSLIP_CRASH_AT names `point` and this is
// its n-th pass. Thread-safe.
void CrashPoint(const char* point);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_FAULT_H_

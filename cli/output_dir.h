// cli/output_dir.h — result directories that appear complete or not at all,
// and never remove what stickslip did not make.
//
// A job writes into a staging directory beside the target, "DIR.partial",
// and Commit() moves it into place: an existing DIR is renamed to "DIR.old",
// DIR.partial renamed to DIR, and DIR.old removed. A run that fails or is
// killed never leaves a half-written DIR; a killed sweep leaves DIR.partial,
// from which the next run of the same job resumes.
//
// Ownership: every directory this class makes holds a stamp file, kStampFile,
// whose first line is kStampText and whose second line is "state: staging"
// or "state: complete" (written just before the commit renames). A
// DIR.partial or DIR.old is only ever removed or reused if it holds the stamp
// or is empty (or holds nothing but the stamp's ".tmp" file, which a kill
// leaves while a new directory's first stamp is written); anything else
// there is the user's, and the constructor
// refuses it (InputError, exit code 2) before anything is written.
//
// Crash recovery (Recover(), at the start of every run): a kill between the
// renames of a commit leaves DIR.old and, possibly, DIR.partial:
//   DIR.old and DIR               the commit had finished: DIR.old is removed
//   DIR.old and a complete DIR.partial, no DIR
//                                 the commit is finished (DIR.partial -> DIR)
//                                 and DIR.old removed
//   DIR.old, no complete DIR.partial, no DIR
//                                 DIR.old goes back to DIR
// so that no result is lost and no stray directory stays behind.
#ifndef STICKSLIP_CLI_OUTPUT_DIR_H_
#define STICKSLIP_CLI_OUTPUT_DIR_H_

#include <filesystem>
#include <ostream>
#include <string>

namespace stickslip::cli {

class OutputDirectory {
 public:
  // Name of the stamp file in every directory made here.
  static constexpr const char* kStampFile = ".stickslip-dir";
  // Its first line.
  static constexpr const char* kStampText =
      "stickslip result directory (the stickslip command may replace or remove it)";

  // Throws InputError if `final_dir` cannot name a result directory ("",
  // ".", "/", a path below a file, a path the system cannot look up (too
  // long, a loop of symbolic links, a name longer than the filesystem
  // holds, below parents still to be made too), an existing non-directory, a non-empty
  // directory without the stamp, which a run would otherwise replace), or
  // if DIR.partial or DIR.old exists and is neither
  // empty nor stamped. Touches nothing.
  explicit OutputDirectory(const std::filesystem::path& final_dir);

  const std::filesystem::path& final_dir() const { return final_; }
  const std::filesystem::path& staging_dir() const { return staging_; }

  // Completes or undoes a commit that a crash interrupted (see above); a
  // note for each action goes to `notes` (may be nullptr). Throws
  // RuntimeError if a rename fails.
  void Recover(std::ostream* notes) const;
  // Creates an empty, stamped staging directory (and the parents of DIR),
  // removing an earlier one. Throws RuntimeError.
  void CreateFresh() const;
  // Creates the staging directory if missing, keeping what is in it, and
  // stamps it "state: staging".
  void CreateOrKeep() const;
  // Marks the staging directory complete and moves it into place as
  // described above. Throws RuntimeError.
  void Commit() const;
  // Removes the staging directory, ignoring errors.
  void Discard() const;

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  std::filesystem::path old_;
};

// Writes `content` to `path` (truncating); throws RuntimeError on failure,
// with the system's reason.
void WriteTextFile(const std::filesystem::path& path, const std::string& content);

// Makes a write beyond the process's file-size limit (ulimit -f) fail with
// EFBIG, reported as any failed write is (exit code 1, one line, the staging
// directory removed), instead of SIGXFSZ ending the process silently.
void FailOversizeWrites();

// Flushes standard output and returns `code`; if anything written to it was
// lost (a full disk, /dev/full, a closed descriptor) writes one line to `err`
// and returns kExitRuntimeFailure instead of kExitOk (a failure code is
// kept): what a command prints is part of its result.
int CheckStandardOutput(int code, std::ostream& err);

// Crash points for tests of what a kill -9 leaves behind: the environment
// variable STICKSLIP_CRASH_AT=<point>[:<n>] makes the process kill itself
// with SIGKILL (as kill -9 would, no clean-up of any kind) the n-th time
// (default 1) it passes CrashPoint(<point>). Points:
//   commit-marked     the staging directory is marked complete
//   commit-moved-old  an earlier DIR has been renamed to DIR.old
//   commit-moved-new  DIR.partial has been renamed to DIR (DIR.old not yet removed)
//   remove-entry      one entry of a directory being removed (DIR.old, a stale
//                     DIR.partial) is gone; its stamp is removed last
//   journal-record    a journal record (a sweep point, ...) has been written
//   stamp-written     a directory's stamp is written to its ".tmp" file, not
//                     yet renamed into place (first pass: a fresh DIR.partial)
// Unset, as for every user, a crash point costs a branch on a cached value.
// The tests in tests/cli/crash_recovery_test.cc use it. Thread-safe.
void CrashPoint(const char* point);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_OUTPUT_DIR_H_

#include "output_dir.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <system_error>
#include <vector>

#include "errors.h"
#include "message.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kStaging = "state: staging";
constexpr const char* kComplete = "state: complete";

std::string Shown(const fs::path& p) { return Quoted(p.string(), 2 * kQuotedChars); }

[[noreturn]] void Fail(const std::string& what, const fs::path& path,
                       const std::error_code& ec) {
  throw RuntimeError("cannot " + what + " " + Shown(path) + ": " + ec.message());
}

// ": <the system's reason>" for a nonzero errno value, else "".
std::string Reason(int error) {
  return error != 0 ? ": " + std::generic_category().message(error) : "";
}

// The stamp's second line, or "" if `dir` holds no stamp of ours.
std::string StampState(const fs::path& dir) {
  std::ifstream in(dir / OutputDirectory::kStampFile, std::ios::binary);
  std::string first, second;
  if (!in || !std::getline(in, first) || first != OutputDirectory::kStampText) return "";
  std::getline(in, second);
  return second.empty() ? kStaging : second;
}

// True if `dir` may be removed or reused: it is ours (stamped), or a
// directory holding nothing, or nothing but a stamp being written
// (".stickslip-dir.tmp": a kill after a fresh directory was made and before
// its first stamp was renamed into place leaves just that).
bool IsOurs(const fs::path& dir) {
  if (!StampState(dir).empty()) return true;
  std::error_code ec;
  if (!fs::is_directory(dir, ec) || ec) return false;
  const std::string tmp = std::string(OutputDirectory::kStampFile) + ".tmp";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename() != tmp) return false;
  }
  return !ec;
}

// Writes the stamp with `state` into `dir`, replacing any (atomically: a
// crash leaves the old stamp or the new one).
void WriteStamp(const fs::path& dir, const char* state) {
  const fs::path tmp = dir / (std::string(OutputDirectory::kStampFile) + ".tmp");
  WriteTextFile(tmp, std::string(OutputDirectory::kStampText) + "\n" + state + "\n");
  CrashPoint("stamp-written");
  std::error_code ec;
  fs::rename(tmp, dir / OutputDirectory::kStampFile, ec);
  if (ec) Fail("stamp", dir, ec);
}

// Removes our directory `dir` so that a kill at any moment leaves it ours:
// everything but the stamp first, the stamp last (an empty directory is
// ours too), then the directory. Errors in *ec.
void RemoveOwned(const fs::path& dir, std::error_code* ec) {
  std::vector<fs::path> entries;
  for (fs::directory_iterator it(dir, *ec), end; !*ec && it != end; it.increment(*ec)) {
    entries.push_back(it->path());
  }
  if (*ec) return;
  const fs::path stamp = dir / OutputDirectory::kStampFile;
  for (const fs::path& e : entries) {
    if (e == stamp) continue;
    fs::remove_all(e, *ec);
    if (*ec) return;
    CrashPoint("remove-entry");
  }
  fs::remove(stamp, *ec);
  if (!*ec) fs::remove(dir, *ec);
}

// Removes `dir` (and everything in it) if it is ours; true if it is gone.
bool RemoveIfOurs(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir, ec))) return true;
  if (!IsOurs(dir)) return false;
  RemoveOwned(dir, &ec);
  if (ec) Fail("remove", dir, ec);
  return true;
}

}  // namespace

OutputDirectory::OutputDirectory(const fs::path& final_dir) {
  const std::string option = "--out " + Shown(final_dir);
  const auto refuse = [&](const std::string& why) { throw InputError(option + ": " + why); };
  const auto cannot_use = [&](const fs::path& q, const std::error_code& ec) {
    refuse("cannot use " + Shown(q) + ": " + ec.message());
  };
  // What is at `q`; a path that cannot be looked up at all is refused.
  const auto status = [&](const fs::path& q) {
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(q, ec);
    if (ec && ec != std::errc::no_such_file_or_directory) cannot_use(q, ec);
    return st;
  };
  fs::path p = final_dir.lexically_normal();
  // "out/x/" normalises to "out/x/" with an empty filename; drop it.
  if (!p.empty() && p.filename().empty()) p = p.parent_path();
  const std::string name = p.filename().string();
  if (p.empty() || name.empty() || name == "." || name == "..") {
    refuse("must name a directory to create (e.g. out/run1)");
  }
  final_ = p;
  staging_ = p.string() + ".partial";
  old_ = p.string() + ".old";
  // The nearest existing ancestor must be a directory ("--out FILE/sub").
  fs::path existing = ".";
  for (fs::path a = p.parent_path(); !a.empty(); a = a.parent_path()) {
    std::error_code ec;
    const fs::file_status st = fs::status(a, ec);
    if (ec == std::errc::not_a_directory || ec == std::errc::no_such_file_or_directory) {
      if (a == a.parent_path()) break;
      continue;
    }
    if (ec) cannot_use(a, ec);
    if (!fs::is_directory(st)) refuse(Shown(a) + " is not a directory");
    existing = a;
    break;
  }
  // The names still to be made, parents included, must fit the filesystem.
  // Below a missing parent the lookups that follow find nothing instead of
  // a name too long, and making the directories would make the parents and
  // then fail.
  const long name_max = ::pathconf(existing.c_str(), _PC_NAME_MAX);
  for (const fs::path& made : {staging_, old_}) {
    for (const fs::path& part : made.lexically_relative(existing)) {
      if (name_max > 0 && part.native().size() > static_cast<size_t>(name_max)) {
        cannot_use(p, std::make_error_code(std::errc::filename_too_long));
      }
    }
  }
  const fs::file_status st = status(p);
  status(staging_);  // a name too long once ".partial" is added
  if (fs::exists(st) && !fs::is_directory(st)) refuse("exists and is not a directory");
  // Replacing DIR deletes what was in it: only ever replace a result this
  // program made (stamped) or an empty directory, never, say, "--out
  // configs", nor a directory that merely holds a file named result.json.
  if (fs::is_directory(st) && !IsOurs(p)) {
    refuse(std::string("exists and is not a stickslip result directory (no ") + kStampFile +
           " in it); refusing to replace it (move it away)");
  }
  for (const fs::path& side : {staging_, old_}) {
    const fs::file_status s = status(side);
    if (fs::exists(s) && (!fs::is_directory(s) || !IsOurs(side))) {
      refuse(Shown(side) + " exists and was not made by stickslip (no " + kStampFile +
             " in it); refusing to remove it (move it away)");
    }
  }
}

void OutputDirectory::Recover(std::ostream* notes) const {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(old_, ec))) return;
  if (fs::exists(fs::symlink_status(final_, ec))) {
    // Killed after the second rename: DIR is the new result.
    RemoveIfOurs(old_);
    if (notes) *notes << "note: removed " << Shown(old_) << " left by an interrupted commit\n";
    return;
  }
  if (StampState(staging_) == kComplete) {
    // Killed between the renames: finish the commit.
    fs::rename(staging_, final_, ec);
    if (ec) Fail("move results into", final_, ec);
    RemoveIfOurs(old_);
    if (notes) {
      *notes << "note: finished the interrupted commit of " << Shown(final_) << "\n";
    }
    return;
  }
  // No complete new result: the earlier one goes back.
  fs::rename(old_, final_, ec);
  if (ec) Fail("restore", final_, ec);
  if (notes) *notes << "note: restored " << Shown(final_) << " from " << Shown(old_) << "\n";
}

void OutputDirectory::CreateFresh() const {
  if (!RemoveIfOurs(staging_)) {
    throw RuntimeError("cannot remove " + Shown(staging_) + ": not made by stickslip");
  }
  CreateOrKeep();
}

void OutputDirectory::CreateOrKeep() const {
  std::error_code ec;
  fs::create_directories(staging_, ec);
  if (ec) Fail("create directory", staging_, ec);
  WriteStamp(staging_, kStaging);
}

void OutputDirectory::Commit() const {
  WriteStamp(staging_, kComplete);
  CrashPoint("commit-marked");
  std::error_code ec;
  const bool replacing = fs::exists(fs::symlink_status(final_, ec));
  // DIR was vetted as replaceable; it is stamped so that, as DIR.old, a
  // crash recovery knows it for ours. A stamp this commit adds is taken
  // back if DIR stays where it is (a mount point cannot be renamed).
  const bool stamped_here = replacing && StampState(final_).empty();
  if (stamped_here) WriteStamp(final_, kComplete);
  const auto unstamp = [&] {
    std::error_code ignored;
    if (stamped_here) fs::remove(final_ / kStampFile, ignored);
  };
  if (replacing) {
    if (!RemoveIfOurs(old_)) {
      unstamp();
      throw RuntimeError("cannot remove " + Shown(old_) + ": not made by stickslip");
    }
    fs::rename(final_, old_, ec);
    if (ec) {
      unstamp();
      Fail("move aside", final_, ec);
    }
    CrashPoint("commit-moved-old");
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    std::error_code restore;
    if (replacing) fs::rename(old_, final_, restore);
    if (!restore) unstamp();
    Fail("move results into", final_, ec);
  }
  CrashPoint("commit-moved-new");
  if (replacing) {
    std::error_code ignored;
    RemoveOwned(old_, &ignored);  // the new results are in place; a leftover
                                  // DIR.old is removed by the next Recover
  }
}

void OutputDirectory::Discard() const {
  try {
    RemoveIfOurs(staging_);
  } catch (const RuntimeError&) {
    // Best effort: a staging directory that cannot be removed is stamped,
    // so the next run removes it.
  }
}

void WriteTextFile(const fs::path& path, const std::string& content) {
  errno = 0;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << content;
  out.flush();
  const int reason = out ? 0 : errno;
  out.close();
  if (!out) throw RuntimeError("cannot write " + Shown(path) + Reason(reason));
}

void FailOversizeWrites() { std::signal(SIGXFSZ, SIG_IGN); }

int CheckStandardOutput(int code, std::ostream& err) {
  errno = 0;
  std::cout.flush();
  const bool flushed = std::fflush(stdout) == 0;
  const int reason = errno;
  if (flushed && !std::ferror(stdout) && std::cout.good()) return code;
  err << MessageLine("error: cannot write to standard output" + Reason(reason)) << "\n";
  return code == kExitOk ? kExitRuntimeFailure : code;
}

void CrashPoint(const char* point) {
  static const char* const env = std::getenv("STICKSLIP_CRASH_AT");
  if (env == nullptr || *env == '\0') return;
  static const std::string spec = env;
  static const size_t colon = spec.find(':');
  static const long count =
      colon == std::string::npos ? 1 : std::max(1L, std::atol(env + colon + 1));
  if (spec.compare(0, colon, point) != 0) return;
  static std::atomic<long> passes{0};
  if (++passes == count) {
    ::kill(::getpid(), SIGKILL);
    ::_exit(137);  // not reached
  }
}

}  // namespace stickslip::cli

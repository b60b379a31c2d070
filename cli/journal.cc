#include "journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "errors.h"
#include "output_dir.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

// The keys of `first`, then those of `rest` (both objects), as one line.
std::string Line(const Json& first, const Json& rest) {
  const auto compact = [](const Json& j) {
    return j.dump(-1, ' ', false, Json::error_handler_t::replace);
  };
  std::string line = compact(first);
  if (!rest.empty()) {
    line.back() = ',';
    line.append(compact(rest), 1);
  }
  return line + "\n";
}

// Writes all of `text` to `fd`, retrying short writes and EINTR.
bool WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

Journal::Journal(fs::path path, Identity identity)
    : path_(std::move(path)), identity_(std::move(identity)) {
  if (identity_.fingerprint.empty() || identity_.items < 0 || !identity_.header.is_object() ||
      identity_.header.contains("format") || identity_.header.contains("fingerprint")) {
    throw std::logic_error("Journal: invalid identity for " + path_.string());
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

std::vector<Journal::Record> Journal::Open(const Accept& accept, std::ostream* notes) {
  std::vector<Record> kept;
  OpenStreaming(
      [&](const Record& r) {
        if (accept && !accept(r)) return false;
        kept.push_back(r);
        return true;
      },
      notes);
  return kept;
}

long Journal::OpenStreaming(const Accept& accept, std::ostream* notes) {
  if (fd_ >= 0) throw std::logic_error("Journal::Open called twice for " + path_.string());
  const std::string where = path_.string();
  // The kept records are copied to a temporary file as they are read (a
  // cut-off last line must not be appended to), which is then renamed over
  // the journal: the file is whole at every moment.
  fs::path tmp = path_;
  tmp += ".tmp";
  const int out = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  bool written = out >= 0 && WriteAll(out, Line(Json{{"format", identity_.format},
                                                      {"fingerprint", identity_.fingerprint}},
                                                 identity_.header));
  long kept = 0, dropped = 0;
  std::ifstream in(path_, std::ios::binary);
  std::string line;
  bool same = false;  // the file is this job's journal
  if (written && in && std::getline(in, line)) {
    const Json header = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    const Json fingerprint = header.is_object() ? header.value("fingerprint", Json()) : Json();
    const std::string found =
        fingerprint.is_string() ? fingerprint.get<std::string>() : std::string("unreadable");
    same = found == identity_.fingerprint;
    if (!same && notes) {
      *notes << "note: " << where << " is from a different job (fingerprint " << found
             << ", this job " << identity_.fingerprint << "); starting over\n";
    }
  }
  std::vector<char> taken(same ? static_cast<size_t>(identity_.items) : 0, 0);
  while (same && written && std::getline(in, line)) {
    if (line.empty()) continue;
    Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    const Json index = j.is_object() ? j.value("index", Json()) : Json();
    Record r{index.is_number_integer() ? index.get<long>() : -1, std::move(j)};
    if (r.index >= 0) r.payload.erase("index");
    if (r.index < 0 || r.index >= identity_.items || taken[static_cast<size_t>(r.index)] ||
        (accept && !accept(r))) {
      ++dropped;
      continue;
    }
    taken[static_cast<size_t>(r.index)] = 1;
    written = WriteAll(out, line + "\n");
    ++kept;
  }
  if (dropped > 0 && notes) {
    *notes << "note: " << where << ": ignored " << dropped
           << " incomplete or stray line(s) (e.g. cut off by a kill); those " << identity_.noun
           << " are computed again\n";
  }
  in.close();
  written = written && ::fsync(out) == 0;
  if (out >= 0) ::close(out);
  if (!written) throw RuntimeError("cannot write \"" + tmp.string() + "\"");
  if (kept > 0 && notes) {
    *notes << "note: resuming: " << kept << " of " << identity_.items << " " << identity_.noun
           << " already done in " << path_.parent_path().string() << "\n";
  }
  std::error_code ec;
  fs::rename(tmp, path_, ec);
  if (ec) {
    throw RuntimeError("cannot move \"" + tmp.string() + "\" to \"" + where + "\": " +
                       ec.message());
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw RuntimeError("cannot append to \"" + where + "\"");
  return kept;
}

bool Journal::Append(long index, const Json& payload) {
  if (!payload.is_object() || payload.contains("index") || index < 0 ||
      index >= identity_.items) {
    throw std::logic_error("Journal::Append: bad record for index " + std::to_string(index));
  }
  const std::string line = Line(Json{{"index", index}}, payload);
  std::lock_guard<std::mutex> lock(mutex_);
  failed_ = failed_ || fd_ < 0 || !WriteAll(fd_, line);
  if (!failed_) CrashPoint("journal-record");
  return !failed_;
}

bool Journal::failed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failed_;
}

void Journal::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ >= 0) {
    if (::close(fd_) != 0) failed_ = true;
    fd_ = -1;
  }
  if (failed_) throw RuntimeError("cannot append to \"" + path_.string() + "\"");
}

}  // namespace stickslip::cli

// cli/journal.h — a resume journal: one JSON line per finished work item.
//
// A job made of many independent work items (sweep points, ensemble members,
// the starts of a multi-start fit, the candidates of a design search, the
// ranks of a distributed run) appends one record to a Journal as each item
// finishes. A run that is killed, even with kill -9, leaves the journal
// behind; the next run of the same job opens it, gets back every record
// that was completely written, and computes only the items that are missing.
//
// The file is JSON Lines. Its first line is the header
//   {"format": <format>, "fingerprint": <fingerprint>, <header keys...>}
// and every further line is one record
//   {"index": <work-item index>, <payload keys...>}
// written by a single write(2) on a descriptor opened with O_APPEND, so a
// kill -9 loses at most the record being written: the line is either whole
// in the file or cut short, and a cut line (necessarily the last) is ignored
// on resume. Records are written in the order items finish; on resume each
// index is taken from its first valid line, so a record written twice does
// no harm.
//
// The fingerprint identifies the work: a journal whose header carries
// another fingerprint (another job, other numbers) is never reused; its
// records are dropped with a note. Hash whatever can change an item's
// result (Fingerprint() in job.h), and nothing that cannot (thread counts,
// plot settings), so that a resumed run may use another thread count.
//
// Usage:
//   Journal journal(staging / "points.jsonl", identity);
//   for (const Journal::Record& r : journal.Open(accept, &std::cerr)) Skip(r.index);
//   ... for each finished item, from any thread: journal.Append(i, payload);
//   journal.Close();  // throws if a record could not be written
#ifndef STICKSLIP_CLI_JOURNAL_H_
#define STICKSLIP_CLI_JOURNAL_H_

#include <filesystem>
#include <functional>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

#include "json_reader.h"

namespace stickslip::cli {

class Journal {
 public:
  // What the journal is a journal of.
  struct Identity {
    // Names the meaning of a record line ("stickslip-sweep-points-1");
    // change it whenever the payload's meaning changes. Written to the
    // header; informative (the fingerprint decides reuse).
    std::string format;
    // Identifies the work whose items are recorded (16 hex digits from
    // Fingerprint(), or any string). Required: non-empty.
    std::string fingerprint;
    // Further header keys, after "format" and "fingerprint" (a JSON object,
    // may be empty; must not hold "format" or "fingerprint").
    Json header = Json::object();
    // Number of work items; indices run from 0 to items - 1. >= 0.
    long items{0};
    // Plural noun for the items in notes: "resuming: 3 of 9 points ...".
    std::string noun{"items"};
  };

  // One finished work item: its index and the payload given to Append (the
  // record line without its "index" key).
  struct Record {
    long index{0};
    Json payload;
  };

  // Decides whether a record read back on resume is still valid (e.g. its
  // payload parses and names the item it claims to). Called at most once per
  // index, in file order, for records whose index is in [0, items) and not
  // yet taken; a record it rejects is dropped and counted as stray.
  using Accept = std::function<bool(const Record&)>;

  // Touches nothing. `path`'s directory must exist when Open is called.
  // Throws std::logic_error for an invalid identity.
  Journal(std::filesystem::path path, Identity identity);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Reads the records an interrupted run of the same work left in `path`
  // (none if the file is missing, empty or has another fingerprint), keeps
  // the valid ones, then rewrites the file as the header plus the kept
  // records (through a temporary file renamed over it, so the file is whole
  // at every moment) and opens it for appending. Returns the kept records in
  // file order. `accept` may be empty (every well-formed record is valid).
  // Notes go to `notes` (may be nullptr), one line each:
  //   note: <path> is from a different job (fingerprint F, this job G); starting over
  //   note: <path>: ignored N incomplete or stray line(s) (e.g. cut off by a kill); those <noun> are computed again
  //   note: resuming: K of <items> <noun> already done in <directory of path>
  // Throws RuntimeError if the file cannot be written; InputError never.
  // Call once.
  std::vector<Record> Open(const Accept& accept, std::ostream* notes);

  // Open for journals too large to hold in memory (an ensemble's samples
  // with their episodes): the same reading, rewriting and notes, but each
  // kept record is only handed to `accept` (which keeps what it needs and
  // returns whether the record is valid) and none is returned. Kept lines
  // are copied verbatim. Returns the number of records kept. Call once, and
  // not together with Open.
  long OpenStreaming(const Accept& accept, std::ostream* notes);

  // Appends the record {"index": index, payload's keys...} as one line.
  // `payload` must be a JSON object without an "index" key and `index` in
  // [0, items) (std::logic_error otherwise). Returns false if the record
  // could not be written in full; after a failure nothing more is written
  // and every later Append returns false too. Never throws for a write
  // failure, so it may be called where exceptions must not escape (a
  // parallel region). Safe to call from several threads at once.
  bool Append(long index, const Json& payload);

  // True once an Append has failed.
  bool failed() const;

  // Closes the file. Throws RuntimeError "cannot append to "<path>"" if an
  // Append failed. Called by the destructor (without throwing) if not before.
  void Close();

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  Identity identity_;
  mutable std::mutex mutex_;
  int fd_{-1};
  bool failed_{false};
};

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JOURNAL_H_

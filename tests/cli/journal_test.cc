// The resume journal (cli/journal.h): records come back exactly as
// appended, a kill -9 in the middle of appending loses nothing that was
// acknowledged, torn and stray lines are dropped and counted, a journal of
// other work is never reused, and a failed write is reported, not hidden.
#include "journal.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "errors.h"
#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

Journal::Identity TestIdentity(long items, const std::string& fingerprint = "0123456789abcdef") {
  Journal::Identity id;
  id.format = "stickslip-test-records-1";
  id.fingerprint = fingerprint;
  id.header = Json{{"items_total", items}, {"what", "test"}};
  id.items = items;
  id.noun = "things";
  return id;
}

// A payload that names its index, so a record read back can be checked
// against the one written; `filler` characters make the line long.
Json Payload(long index, size_t filler = 0) {
  return Json{{"value", 1.0 / static_cast<double>(index + 3)},
              {"tiny", 1e-300 * static_cast<double>(index)},
              {"name", "item " + std::to_string(index)},
              {"filler", std::string(filler, static_cast<char>('a' + index % 26))}};
}

// Opens a journal at `path` and returns its records; notes go to *notes.
std::vector<Journal::Record> Reopen(const fs::path& path, const Journal::Identity& id,
                                    std::string* notes = nullptr,
                                    const Journal::Accept& accept = {}) {
  Journal j(path, id);
  std::ostringstream os;
  std::vector<Journal::Record> r = j.Open(accept, &os);
  j.Close();
  if (notes != nullptr) *notes = os.str();
  return r;
}

TEST(Journal, RecordsComeBackExactlyAsAppended) {
  ScratchDir dir("journal_roundtrip");
  const fs::path path = dir / "j.jsonl";
  {
    Journal j(path, TestIdentity(10));
    std::ostringstream notes;
    EXPECT_TRUE(j.Open({}, &notes).empty());  // no file yet: nothing to resume
    EXPECT_EQ(notes.str(), "");
    for (long i : {4, 0, 7}) EXPECT_TRUE(j.Append(i, Payload(i)));
    j.Close();
  }
  // Header first, its keys in order, then one line per record.
  const std::vector<std::string> lines = Lines(ReadFile(path));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0],
            R"({"format":"stickslip-test-records-1","fingerprint":"0123456789abcdef",)"
            R"("items_total":10,"what":"test"})");
  EXPECT_EQ(lines[1].rfind(R"({"index":4,"value":)", 0), 0u) << lines[1];

  std::string notes;
  const std::vector<Journal::Record> r = Reopen(path, TestIdentity(10), &notes);
  ASSERT_EQ(r.size(), 3u);
  const long order[] = {4, 0, 7};  // file order, which is the order of appending
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(r[k].index, order[k]);
    // Bit for bit: doubles are written shortest round-trip.
    EXPECT_EQ(r[k].payload, Payload(order[k]));
  }
  EXPECT_EQ(notes, "note: resuming: 3 of 10 things already done in " + dir.path().string() + "\n");
  // The resume rewrote the file to the same lines.
  EXPECT_EQ(Lines(ReadFile(path)), lines);
}

TEST(Journal, TornLastLineIsDroppedAndTheFileRepaired) {
  ScratchDir dir("journal_torn");
  const fs::path path = dir / "j.jsonl";
  {
    Journal j(path, TestIdentity(5));
    j.Open({}, nullptr);
    for (long i = 0; i < 3; ++i) j.Append(i, Payload(i));
    j.Close();
  }
  const std::string text = ReadFile(path);
  WriteFile(path, text.substr(0, text.size() - 7));  // a kill in mid-line
  std::string notes;
  {
    Journal j(path, TestIdentity(5));
    std::ostringstream os;
    const std::vector<Journal::Record> r = j.Open({}, &os);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[1].payload, Payload(1));
    EXPECT_NE(os.str().find(": ignored 1 incomplete or stray line(s)"), std::string::npos)
        << os.str();
    EXPECT_NE(os.str().find("those things are computed again"), std::string::npos);
    // Appending after the repair gives a whole line, not one glued to the
    // torn rest.
    EXPECT_TRUE(j.Append(2, Payload(2)));
    j.Close();
  }
  EXPECT_EQ(ReadFile(path), text);
  EXPECT_EQ(Reopen(path, TestIdentity(5), &notes).size(), 3u);
  EXPECT_EQ(notes.find("ignored"), std::string::npos) << notes;
}

TEST(Journal, StreamingOpenHandsOverEachRecordAndKeepsTheLinesVerbatim) {
  ScratchDir dir("journal_streaming");
  const fs::path path = dir / "j.jsonl";
  {
    Journal j(path, TestIdentity(6));
    j.Open({}, nullptr);
    for (long i : {5, 1, 3, 0}) j.Append(i, Payload(i, 100));
    j.Close();
  }
  const std::string text = ReadFile(path);
  WriteFile(path, text.substr(0, text.size() - 30));  // record 0 cut by a kill
  std::vector<long> seen;
  Journal j(path, TestIdentity(6));
  std::ostringstream notes;
  // Records arrive in file order; the accept function may reject some.
  const long kept = j.OpenStreaming(
      [&](const Journal::Record& r) {
        EXPECT_EQ(r.payload, Payload(r.index, 100));
        seen.push_back(r.index);
        return r.index != 1;
      },
      &notes);
  j.Close();
  EXPECT_EQ(seen, (std::vector<long>{5, 1, 3}));
  EXPECT_EQ(kept, 2);
  EXPECT_NE(notes.str().find("ignored 2 incomplete or stray"), std::string::npos) << notes.str();
  EXPECT_NE(notes.str().find("resuming: 2 of 6 things"), std::string::npos) << notes.str();
  // The file is now the header and the two kept lines, byte for byte as written.
  const std::vector<std::string> before = Lines(text), after = Lines(ReadFile(path));
  ASSERT_EQ(after.size(), 3u);
  EXPECT_EQ(after[0], before[0]);
  EXPECT_EQ(after[1], before[1]);  // index 5
  EXPECT_EQ(after[2], before[3]);  // index 3
}

TEST(Journal, JournalOfOtherWorkIsNotReused) {
  ScratchDir dir("journal_other");
  const fs::path path = dir / "j.jsonl";
  {
    Journal j(path, TestIdentity(5, "aaaaaaaaaaaaaaaa"));
    j.Open({}, nullptr);
    j.Append(0, Payload(0));
    j.Close();
  }
  std::string notes;
  EXPECT_TRUE(Reopen(path, TestIdentity(5, "bbbbbbbbbbbbbbbb"), &notes).empty());
  EXPECT_EQ(notes, "note: " + path.string() +
                       " is from a different job (fingerprint aaaaaaaaaaaaaaaa, this job "
                       "bbbbbbbbbbbbbbbb); starting over\n");
  // Only the new header is left.
  EXPECT_EQ(Lines(ReadFile(path)).size(), 1u);
  // A header that does not parse counts as other work.
  WriteFile(path, "{\"format\": \"stick\n");
  EXPECT_TRUE(Reopen(path, TestIdentity(5), &notes).empty());
  EXPECT_NE(notes.find("(fingerprint unreadable, this job"), std::string::npos) << notes;
}

TEST(Journal, StrayLinesAreDroppedAndCounted) {
  ScratchDir dir("journal_stray");
  const fs::path path = dir / "j.jsonl";
  const std::string header = R"({"format":"x","fingerprint":"0123456789abcdef"})";
  WriteFile(path, header + "\n" +
                      R"({"index":1,"v":"first"})" "\n"
                      R"({"index":1,"v":"second"})" "\n"   // repeated index: first wins
                      R"({"index":5,"v":"out of range"})" "\n"
                      R"({"index":-1,"v":"negative"})" "\n"
                      R"({"index":2.5,"v":"not an integer"})" "\n"
                      R"({"v":"no index"})" "\n"
                      R"([1, 2, 3])" "\n"
                      "\n"                                  // blank: skipped, not counted
                      R"({"index":3,"v":"rejected"})" "\n"
                      R"({"index":0,"v":"fine"})" "\n");
  std::string notes;
  const std::vector<Journal::Record> r =
      Reopen(path, TestIdentity(5), &notes,
             [](const Journal::Record& rec) { return rec.payload["v"] != "rejected"; });
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].index, 1);
  EXPECT_EQ(r[0].payload, Json({{"v", "first"}}));
  EXPECT_EQ(r[1].index, 0);
  // 7 dropped: second, out of range, negative, 2.5, no index, array, rejected.
  EXPECT_NE(notes.find(": ignored 7 incomplete or stray line(s)"), std::string::npos) << notes;
}

TEST(Journal, ConcurrentAppendsKeepEveryLineWhole) {
  ScratchDir dir("journal_threads");
  const fs::path path = dir / "j.jsonl";
  constexpr long kThreads = 4, kPerThread = 250;
  {
    Journal j(path, TestIdentity(kThreads * kPerThread));
    j.Open({}, nullptr);
    std::vector<std::thread> threads;
    for (long t = 0; t < kThreads; ++t) {
      threads.emplace_back([&j, t] {
        // Lines of 0 to 20 kB, so that unsynchronised writes would interleave.
        for (long i = t; i < kThreads * kPerThread; i += kThreads) {
          j.Append(i, Payload(i, static_cast<size_t>(i % 7) * 3000));
        }
      });
    }
    for (std::thread& t : threads) t.join();
    j.Close();
  }
  std::string notes;
  const std::vector<Journal::Record> r = Reopen(path, TestIdentity(kThreads * kPerThread), &notes);
  ASSERT_EQ(r.size(), static_cast<size_t>(kThreads * kPerThread)) << notes;
  for (const Journal::Record& rec : r) {
    EXPECT_EQ(rec.payload, Payload(rec.index, static_cast<size_t>(rec.index % 7) * 3000));
  }
}

// A child process appends records of 256 kB and acknowledges each finished
// Append through a pipe; it is killed with SIGKILL after a number of
// acknowledgements. Every acknowledged record must be back, intact, and at
// most the one line being written when the signal came may be torn.
TEST(Journal, KillDuringAppendsLosesAtMostTheRecordBeingWritten) {
  ScratchDir dir("journal_kill");
  const fs::path path = dir / "j.jsonl";
  constexpr long kItems = 200;  // at most 50 MB
  constexpr size_t kFiller = 256 * 1024;
  for (int acknowledged : {1, 17, 40}) {
    SCOPED_TRACE(acknowledged);
    fs::remove(path);
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      Journal j(path, TestIdentity(kItems));
      j.Open({}, nullptr);
      for (long i = 0; i < kItems; ++i) {
        if (!j.Append(i, Payload(i, kFiller))) _exit(3);
        const char byte = 1;
        if (write(fds[1], &byte, 1) != 1) _exit(4);
      }
      for (;;) pause();  // all written: wait for the signal
    }
    close(fds[1]);
    char byte = 0;
    int got = 0;
    while (got < acknowledged && read(fds[0], &byte, 1) == 1) ++got;
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    close(fds[0]);
    ASSERT_EQ(got, acknowledged);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

    std::string notes;
    const std::vector<Journal::Record> r = Reopen(path, TestIdentity(kItems), &notes);
    ASSERT_GE(r.size(), static_cast<size_t>(acknowledged)) << notes;
    for (size_t k = 0; k < r.size(); ++k) {
      EXPECT_EQ(r[k].index, static_cast<long>(k));
      EXPECT_EQ(r[k].payload, Payload(static_cast<long>(k), kFiller));
    }
    EXPECT_TRUE(notes.find("ignored") == std::string::npos ||
                notes.find(": ignored 1 incomplete") != std::string::npos)
        << notes;
  }
}

// Writes fail once the file reaches a size limit (RLIMIT_FSIZE, with
// SIGXFSZ ignored so the write returns EFBIG): Append reports it, writes
// nothing more, and Close throws. Runs in a child so the limit stays there.
TEST(Journal, FailedAppendIsReportedAndStopsWriting) {
  ScratchDir dir("journal_full");
  const fs::path path = dir / "j.jsonl";
  EXPECT_EXIT(
      {
        signal(SIGXFSZ, SIG_IGN);
        Journal j(path, TestIdentity(10));
        j.Open({}, nullptr);
        bool ok = j.Append(0, Payload(0));
        rlimit limit{};
        getrlimit(RLIMIT_FSIZE, &limit);
        const rlimit saved = limit;
        limit.rlim_cur = static_cast<rlim_t>(fs::file_size(path) + 100);
        setrlimit(RLIMIT_FSIZE, &limit);
        ok = ok && !j.Append(1, Payload(1, 4000));  // crosses the limit
        ok = ok && !j.Append(2, Json::object());    // would fit; not written
        ok = ok && j.failed();
        try {
          j.Close();
          ok = false;
        } catch (const RuntimeError& e) {
          ok = ok && std::string(e.what()) == "cannot append to \"" + path.string() + "\"";
        }
        setrlimit(RLIMIT_FSIZE, &saved);
        std::string notes;
        const std::vector<Journal::Record> r = Reopen(path, TestIdentity(10), &notes);
        ok = ok && r.size() == 1 && r[0].index == 0;
        _exit(ok ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(Journal, OpenInAMissingDirectoryThrowsRuntimeError) {
  ScratchDir dir("journal_missing");
  Journal j(dir / "no/such/dir/j.jsonl", TestIdentity(3));
  EXPECT_THROW(j.Open({}, nullptr), RuntimeError);
}

TEST(Journal, MisuseIsALogicError) {
  ScratchDir dir("journal_misuse");
  EXPECT_THROW(Journal(dir / "j.jsonl", TestIdentity(3, "")), std::logic_error);
  Journal::Identity id = TestIdentity(3);
  id.header["fingerprint"] = "x";
  EXPECT_THROW(Journal(dir / "j.jsonl", id), std::logic_error);
  Journal j(dir / "j.jsonl", TestIdentity(3));
  j.Open({}, nullptr);
  EXPECT_THROW(j.Append(3, Json::object()), std::logic_error);           // out of range
  EXPECT_THROW(j.Append(0, Json{{"index", 0}}), std::logic_error);       // "index" is the key
  EXPECT_THROW(j.Append(0, Json::array()), std::logic_error);            // not an object
  EXPECT_TRUE(j.Append(0, Json::object()));
  j.Close();
}

}  // namespace
}  // namespace stickslip::cli::testing

#include "output_dir.h"

#include <fstream>
#include <system_error>

#include "errors.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {
[[noreturn]] void Fail(const std::string& what, const fs::path& path,
                       const std::error_code& ec) {
  throw RuntimeError("cannot " + what + " \"" + path.string() + "\": " +
                     ec.message());
}
}  // namespace

OutputDirectory::OutputDirectory(const fs::path& final_dir) {
  fs::path p = final_dir.lexically_normal();
  // "out/x/" normalises to "out/x/" with an empty filename; drop it.
  if (!p.empty() && p.filename().empty()) p = p.parent_path();
  const std::string name = p.filename().string();
  if (p.empty() || name.empty() || name == "." || name == "..") {
    throw InputError("--out \"" + final_dir.string() +
                     "\": must name a directory to create (e.g. out/run1)");
  }
  std::error_code ec;
  if (fs::exists(p, ec) && !fs::is_directory(p, ec)) {
    throw InputError("--out \"" + final_dir.string() +
                     "\": exists and is not a directory");
  }
  // Replacing DIR deletes what was in it: only ever replace an earlier
  // result (or an empty directory), never, say, "--out configs".
  if (fs::is_directory(p, ec) && !fs::is_empty(p, ec) &&
      !fs::exists(p / "result.json", ec)) {
    throw InputError("--out \"" + final_dir.string() +
                     "\": exists and is not a stickslip result directory (no "
                     "result.json in it); refusing to replace it");
  }
  final_ = p;
  staging_ = p;
  staging_ += ".partial";
  old_ = p;
  old_ += ".old";
}

void OutputDirectory::CreateFresh() const {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (ec) Fail("remove", staging_, ec);
  CreateOrKeep();
}

void OutputDirectory::CreateOrKeep() const {
  std::error_code ec;
  if (fs::exists(staging_, ec) && !fs::is_directory(staging_, ec)) {
    fs::remove(staging_, ec);
    if (ec) Fail("remove", staging_, ec);
  }
  fs::create_directories(staging_, ec);
  if (ec) Fail("create directory", staging_, ec);
}

void OutputDirectory::Commit() const {
  std::error_code ec;
  const bool replacing = fs::exists(final_, ec);
  if (replacing) {
    fs::remove_all(old_, ec);
    if (ec) Fail("remove", old_, ec);
    fs::rename(final_, old_, ec);
    if (ec) Fail("move aside", final_, ec);
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    std::error_code restore;
    if (replacing) fs::rename(old_, final_, restore);
    Fail("move results into", final_, ec);
  }
  if (replacing) {
    fs::remove_all(old_, ec);  // the new results are in place; a leftover
                               // DIR.old is only clutter
  }
}

void OutputDirectory::Discard() const {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void WriteTextFile(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << content;
  out.close();
  if (!out) throw RuntimeError("cannot write \"" + path.string() + "\"");
}

}  // namespace stickslip::cli

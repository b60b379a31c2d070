// cli/output_dir.h — result directories that appear complete or not at all.
//
// A job writes into a staging directory beside the target, "DIR.partial",
// and Commit() renames it into place: an existing DIR is first renamed to
// "DIR.old", the staging directory renamed to DIR, and DIR.old removed. A run
// that fails or is killed never leaves a half-written DIR; a killed sweep
// leaves DIR.partial, from which the next run of the same job resumes.
#ifndef STICKSLIP_CLI_OUTPUT_DIR_H_
#define STICKSLIP_CLI_OUTPUT_DIR_H_

#include <filesystem>
#include <string>

namespace stickslip::cli {

class OutputDirectory {
 public:
  // Throws InputError if `final_dir` cannot name a result directory ("",
  // ".", "/", an existing non-directory, or a non-empty directory without a
  // result.json, which a run would otherwise replace). Touches nothing.
  explicit OutputDirectory(const std::filesystem::path& final_dir);

  const std::filesystem::path& final_dir() const { return final_; }
  const std::filesystem::path& staging_dir() const { return staging_; }

  // Creates an empty staging directory (and the parents of DIR), removing a
  // stale one. Throws RuntimeError.
  void CreateFresh() const;
  // Creates the staging directory if missing, keeping what is in it.
  void CreateOrKeep() const;
  // Moves the staging directory into place as described above.
  void Commit() const;
  // Removes the staging directory, ignoring errors.
  void Discard() const;

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  std::filesystem::path old_;
};

// Writes `content` to `path` (truncating); throws RuntimeError on failure.
void WriteTextFile(const std::filesystem::path& path, const std::string& content);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_OUTPUT_DIR_H_

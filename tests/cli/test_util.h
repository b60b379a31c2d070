// tests/cli/test_util.h — scratch directories and running the built CLI.
#ifndef STICKSLIP_TESTS_CLI_TEST_UTIL_H_
#define STICKSLIP_TESTS_CLI_TEST_UTIL_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace stickslip::cli::testing {

namespace fs = std::filesystem;

// A fresh directory under the system temp dir, removed at scope exit.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    static int counter = 0;
    path_ = fs::temp_directory_path() /
            ("stickslip_cli_" + tag + "_" + std::to_string(getpid()) + "_" +
             std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

struct CliResult {
  int exit_code{-1};
  std::string out;
  std::string err;
};

// Runs the built `stickslip` with `args` (already shell-quoted where needed)
// in directory `cwd`; `env` is prepended ("PATH=/nonexistent").
inline CliResult RunCli(const fs::path& cwd, const std::string& args,
                        const std::string& env = "") {
  const fs::path out = cwd / ".cli_stdout", err = cwd / ".cli_stderr";
  const std::string command = "cd '" + cwd.string() + "' && " + env + " '" +
                              std::string(STICKSLIP_CLI_PATH) + "' " + args +
                              " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

// Every entry of `dir` except the CLI's captured output files.
inline std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != ".cli_stdout" && name != ".cli_stderr") names.push_back(name);
  }
  return names;
}

}  // namespace stickslip::cli::testing

#endif  // STICKSLIP_TESTS_CLI_TEST_UTIL_H_

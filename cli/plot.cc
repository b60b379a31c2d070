#include "plot.h"

#include <algorithm>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "csv.h"

extern char** environ;

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

// posix_spawn file actions, freed on every path out.
class FileActions {
 public:
  FileActions() { posix_spawn_file_actions_init(&actions_); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
  posix_spawn_file_actions_t* get() { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_;
};

// posix_spawn attributes: gnuplot starts with no signal blocked and the
// default action for the signals that end a program, whatever the spawning
// thread blocks or its process ignores (a host's worker thread blocks them,
// Python ignores SIGPIPE).
class SpawnAttributes {
 public:
  SpawnAttributes() {
    initialized_ = posix_spawnattr_init(&attributes_) == 0;
    if (!initialized_) return;
    sigset_t none, defaults;
    sigemptyset(&none);
    sigemptyset(&defaults);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) sigaddset(&defaults, sig);
    ok_ = posix_spawnattr_setsigmask(&attributes_, &none) == 0 &&
          posix_spawnattr_setsigdefault(&attributes_, &defaults) == 0 &&
          posix_spawnattr_setflags(&attributes_, POSIX_SPAWN_SETSIGMASK |
                                                     POSIX_SPAWN_SETSIGDEF) == 0;
  }
  ~SpawnAttributes() {
    if (initialized_) posix_spawnattr_destroy(&attributes_);
  }
  SpawnAttributes(const SpawnAttributes&) = delete;
  SpawnAttributes& operator=(const SpawnAttributes&) = delete;
  const posix_spawnattr_t* get() const { return ok_ ? &attributes_ : nullptr; }

 private:
  posix_spawnattr_t attributes_;
  bool initialized_{false};
  bool ok_{false};
};

std::string FirstLine(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  // gnuplot's most useful line is usually the last non-empty one.
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

}  // namespace

bool RunGnuplot(const fs::path& dir, const std::string& script,
                std::ostream& warn) {
  const fs::path log = dir / "gnuplot.log";
  const std::string dir_string = dir.string();
  const std::string log_name = "gnuplot.log";
  FileActions actions;
  // Order matters: change directory first, then open the log there.
  if (posix_spawn_file_actions_addchdir_np(actions.get(), dir_string.c_str()) != 0 ||
      posix_spawn_file_actions_addopen(actions.get(), STDOUT_FILENO,
                                       log_name.c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644) != 0 ||
      posix_spawn_file_actions_adddup2(actions.get(), STDOUT_FILENO,
                                       STDERR_FILENO) != 0 ||
      posix_spawn_file_actions_addopen(actions.get(), STDIN_FILENO, "/dev/null",
                                       O_RDONLY, 0) != 0) {
    warn << "warning: cannot set up gnuplot; no " << fs::path(script).stem().string()
         << ".png written\n";
    return false;
  }
  std::string program = "gnuplot";
  std::vector<char*> argv = {program.data(), const_cast<char*>(script.c_str()),
                             nullptr};
  pid_t pid = 0;
  const SpawnAttributes attributes;
  const int spawn_error = posix_spawnp(&pid, program.c_str(), actions.get(), attributes.get(),
                                       argv.data(), environ);
  const std::string png = fs::path(script).stem().string() + ".png";
  if (spawn_error != 0) {
    std::error_code ec;
    fs::remove(log, ec);
    if (spawn_error == ENOENT) {
      warn << "warning: gnuplot not found on PATH; skipping " << png
           << " (install gnuplot-nox)\n";
    } else {
      warn << "warning: cannot run gnuplot (" << std::strerror(spawn_error)
           << "); skipping " << png << "\n";
    }
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      warn << "warning: lost track of gnuplot; " << png << " may be missing\n";
      return false;
    }
  }
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::error_code ec;
  if (ok) {
    if (fs::exists(log, ec) && fs::file_size(log, ec) == 0) fs::remove(log, ec);
    return true;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    fs::remove(log, ec);
    warn << "warning: gnuplot not found on PATH; skipping " << png
         << " (install gnuplot-nox)\n";
    return false;
  }
  fs::remove(dir / png, ec);  // gnuplot may have left a partial image
  warn << "warning: gnuplot failed on " << script << " (" << FirstLine(log)
       << "); see gnuplot.log in the result directory; no " << png << "\n";
  return false;
}

std::string GnuplotQuote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

std::vector<std::pair<double, double>> StickShades(
    const std::vector<StickEpisode>& episodes, double t0, double t1) {
  const double pixel = (t1 - t0) / 1700.0;
  std::vector<std::pair<double, double>> shades;
  for (const StickEpisode& e : episodes) {
    if (e.end < t0 || e.start > t1) continue;
    const double a = e.start, b = std::max(e.end, e.start + pixel);
    if (!shades.empty() && a - shades.back().second < pixel) {
      shades.back().second = std::max(shades.back().second, b);
    } else {
      shades.emplace_back(a, b);
    }
  }
  return shades;
}

void WriteShadedTimePlotHeader(std::ostream& gp, const std::string& name, int height,
                               double t0, double t1,
                               const std::vector<StickEpisode>& episodes) {
  gp << "# gnuplot script written by stickslip; redraw with: gnuplot " << name << ".gp\n"
     << "set terminal pngcairo size 1800," << height << " noenhanced font \"Sans,11\"\n"
     << "set output \"" << name << ".png\"\n"
     << "set datafile separator \",\"\n"
     << "set xrange [" << FormatNumber(t0) << ":" << FormatNumber(t1) << "]\n"
     << "set grid lc rgb \"#dddddd\"\n"
     << "set lmargin at screen 0.07\nset rmargin at screen 0.98\n"
     << "set style rectangle fillcolor rgb \"#f4a582\" fillstyle solid 0.6 noborder\n";
  int id = 1;
  for (const auto& [a, b] : StickShades(episodes, t0, t1)) {
    gp << "set object " << id++ << " rectangle from first " << FormatNumber(a)
       << ", graph 0 to first " << FormatNumber(b) << ", graph 1 behind\n";
  }
}

}  // namespace stickslip::cli

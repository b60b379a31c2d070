#include "plot.h"

#include <algorithm>
#include <utility>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

#include "output_dir.h"
#include "stickslip/format.h"

extern char** environ;

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

std::string FirstLine(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  // gnuplot's most useful line is usually the last non-empty one.
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

bool RunGnuplot(const fs::path& dir, const std::string& script,
                std::ostream& warn) {
  const fs::path log = dir / "gnuplot.log";
  const std::string dir_string = dir.string();
  const std::string png = fs::path(script).stem().string() + ".png";
  const auto not_found = [&] {
    warn << "warning: gnuplot not found on PATH; skipping " << png << " (install gnuplot-nox)\n";
    return false;
  };
  // posix_spawn's file actions and attributes, freed on every path out.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::unique_ptr<posix_spawn_file_actions_t, int (*)(posix_spawn_file_actions_t*)>
      free_actions(&actions, posix_spawn_file_actions_destroy);
  // Order matters: change directory first, then open the log there.
  if (posix_spawn_file_actions_addchdir_np(&actions, dir_string.c_str()) != 0 ||
      posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "gnuplot.log",
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644) != 0 ||
      posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO) != 0 ||
      posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0) != 0) {
    warn << "warning: cannot set up gnuplot; no " << png << " written\n";
    return false;
  }
  // gnuplot starts with no signal blocked and the default action for the
  // signals that end a program, whatever the spawning thread blocks or its
  // process ignores (a host's worker thread blocks them, Python ignores
  // SIGPIPE); without such attributes, as the system gives.
  posix_spawnattr_t attributes;
  const bool attributes_made = posix_spawnattr_init(&attributes) == 0;
  const std::unique_ptr<posix_spawnattr_t, int (*)(posix_spawnattr_t*)> free_attributes(
      attributes_made ? &attributes : nullptr, posix_spawnattr_destroy);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) sigaddset(&defaults, sig);
  const bool attributes_set =
      attributes_made && posix_spawnattr_setsigmask(&attributes, &none) == 0 &&
      posix_spawnattr_setsigdefault(&attributes, &defaults) == 0 &&
      posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF) == 0;
  std::string program = "gnuplot";
  std::vector<char*> argv = {program.data(), const_cast<char*>(script.c_str()), nullptr};
  pid_t pid = 0;
  const int spawn_error =
      posix_spawnp(&pid, program.c_str(), &actions, attributes_set ? &attributes : nullptr,
                   argv.data(), environ);
  std::error_code ec;
  if (spawn_error != 0) {
    fs::remove(log, ec);
    if (spawn_error == ENOENT) return not_found();
    warn << "warning: cannot run gnuplot (" << std::strerror(spawn_error) << "); skipping " << png
         << "\n";
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      warn << "warning: lost track of gnuplot; " << png << " may be missing\n";
      return false;
    }
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    if (fs::exists(log, ec) && fs::file_size(log, ec) == 0) fs::remove(log, ec);
    return true;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    fs::remove(log, ec);
    return not_found();
  }
  fs::remove(dir / png, ec);  // gnuplot may have left a partial image
  warn << "warning: gnuplot failed on " << script << " (" << FirstLine(log)
       << "); see gnuplot.log in the result directory; no " << png << "\n";
  return false;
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

}  // namespace

bool WriteAndRunGnuplot(const fs::path& dir, const std::string& name, const std::string& script,
                        std::ostream& warn) {
  WriteTextFile(dir / (name + ".gp"), script);
  return RunGnuplot(dir, name + ".gp", warn);
}

std::string GnuplotHeader(const std::string& name, int width, int height, int font) {
  return "# gnuplot script written by stickslip; redraw with: gnuplot " + name + ".gp\n" +
         "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
         " noenhanced font \"Sans," + std::to_string(font) + "\"\nset output \"" + name +
         ".png\"\n";
}

std::string GnuplotQuote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

void WriteShadedTimePlotHeader(std::ostream& gp, const std::string& name, int height,
                               double t0, double t1,
                               const std::vector<StickEpisode>& episodes) {
  gp << GnuplotHeader(name, 1800, height, 11) << "set datafile separator \",\"\n"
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

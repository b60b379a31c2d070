// The identify job's profile-likelihood figures (json_identify.h).
#include <cmath>
#include <sstream>

#include "json_identify.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/format.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

// gnuplot's expression for the covariance's quadratic in x: 1/2 ((x - est)
// / se)^2, in the fitted coordinate (ln x for a log-space parameter).
std::string Quadratic(const identify::ParameterEstimate& p) {
  std::ostringstream q;
  q.precision(17);
  if (p.log_space) {
    const double se_z = p.std_error / p.estimate;
    q << "0.5*((log(x) - log(" << p.estimate << "))/" << se_z << ")**2";
  } else {
    q << "0.5*((x - " << p.estimate << ")/" << p.std_error << ")**2";
  }
  return q.str();
}

std::string Script(const identify::ParameterProfile& pr, const identify::ParameterEstimate* est,
                   const std::string& name) {
  std::ostringstream gp;
  gp.precision(17);
  gp << GnuplotHeader(name, 1000, 700, 11) << "set grid lc rgb \"#dddddd\"\n"
     << "set key top center opaque\n"
     << "set title " << GnuplotQuote("profile likelihood of " + pr.name) << "\n"
     << "set xlabel " << GnuplotQuote(pr.name) << "\n"
     << "set ylabel \"(C_p - C_min) / s^2\"\n"
     << "set yrange [0:*]\n";
  const auto vline = [&](double x, const char* colour) {
    if (std::isfinite(x)) {
      gp << "set arrow from " << x << ", graph 0 to " << x << ", graph 1 nohead lc rgb \""
         << colour << "\" dt 2\n";
    }
  };
  if (!pr.low_open) vline(pr.ci95_low, "#2166ac");
  if (!pr.high_open) vline(pr.ci95_high, "#2166ac");
  vline(pr.covariance_low, "#b2182b");
  vline(pr.covariance_high, "#b2182b");
  gp << "plot \"" << name << ".dat\" using 1:2 with linespoints pt 7 lw 1.5 lc rgb \"#2166ac\" "
        "title \"profile (re-optimised; dashed: its 95% interval)\"";
  if (est != nullptr && std::isfinite(est->std_error) && est->std_error > 0.0) {
    gp << ", \\\n     " << Quadratic(*est)
       << " with lines lw 1 lc rgb \"#b2182b\" title \"covariance quadratic (dashed: its 95% interval)\"";
  }
  gp << ", \\\n     1.9207294103470618 with lines lc rgb \"#444444\" title \"chi^2_1(0.95)/2\"\n";
  return gp.str();
}

}  // namespace

std::vector<std::string> WriteProfilePlots(const fs::path& dir, const identify::FitReport& r,
                                           bool plot, std::ostream& warn) {
  std::vector<std::string> files;
  for (const identify::ParameterProfile& pr : r.profiles) {
    if (pr.points.empty()) continue;
    const std::string name = ProfilePlotName(pr.name);
    std::string dat = "# " + pr.name + ", (C_p - C_min) / s^2\n";
    for (const identify::ProfilePoint& q : pr.points) {
      if (q.ok) dat += FormatNumber(q.value) + " " + FormatNumber(q.delta_cost) + "\n";
    }
    WriteTextFile(dir / (name + ".dat"), dat);
    files.push_back(name + ".dat");
    if (!plot) continue;
    const identify::ParameterEstimate* est = nullptr;
    for (const identify::ParameterEstimate& p : r.parameters) {
      if (p.name == pr.name) est = &p;
    }
    const bool drawn = WriteAndRunGnuplot(dir, name, Script(pr, est, name), warn);
    files.push_back(name + ".gp");
    if (drawn) files.push_back(name + ".png");
  }
  return files;
}

}  // namespace stickslip::cli

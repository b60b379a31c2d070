#include "bifurcation_output.h"

#include <fstream>
#include <sstream>

#include "errors.h"
#include "job_common.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/format.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

void WritePoincareCsv(const fs::path& staging, const std::vector<SweepPoint>& points,
                      const std::vector<SweepAxis>& axes) {
  const fs::path path = staging / "poincare.csv";
  std::ofstream out(path, std::ios::binary);
  out << "index";
  for (const SweepAxis& a : axes) out << "," << a.name;
  out << ",k,t,omega,alpha_mod,c\n";
  for (const SweepPoint& p : points) {
    std::string prefix = std::to_string(p.index);
    for (double v : p.values) prefix += "," + FormatNumber(v);
    for (size_t k = 0; k < p.strobe.size(); ++k) {
      const StrobeSample& s = p.strobe[k];
      out << prefix << "," << k << "," << FormatNumber(s.t) << "," << FormatNumber(s.omega)
          << "," << FormatNumber(s.alpha_mod) << "," << FormatNumber(s.c) << "\n";
    }
  }
  out.close();
  if (!out) throw RuntimeError("cannot write \"" + path.string() + "\"");
}

}  // namespace

void WriteBifurcationOutputs(const fs::path& staging, const std::vector<SweepPoint>& points,
                             const std::vector<SweepAxis>& axes, const SweepOptions& options,
                             const Scenario& scenario, bool plot, std::ostream& warn) {
  if (options.poincare.enabled) WritePoincareCsv(staging, points, axes);
  if (!plot || axes.size() != 1) return;
  std::string lyapunov;
  for (const SweepPoint& p : points) {
    if (p.lyapunov_estimated) {
      lyapunov += FormatNumber(p.values[0]) + " " + FormatNumber(p.lyapunov_exponent) + " " +
                  FormatNumber(p.lyapunov_std_error) + "\n";
    }
  }
  const bool strobe = options.poincare.enabled, lyap = options.lyapunov;
  std::ostringstream gp;
  gp << GnuplotHeader("bifurcation", 1400, (strobe ? 900 : 0) + (lyap ? 450 : 0), 12)
     << "set grid lc rgb \"#dddddd\"\nset autoscale xfix\nunset key\n"
     << "set xlabel " << GnuplotQuote(AxisLabel(axes[0].name)) << "\n";
  if (strobe || lyap) gp << "set multiplot layout " << (strobe ? 2 : 0) + (lyap ? 1 : 0) << ",1\n";
  const std::string title = DescribeVoltage(scenario.voltage) + ", t_a = " +
                            FormatNumber(scenario.t_a) + " s";
  if (strobe) {
    gp << "set datafile separator \",\"\n"
       << "set title " << GnuplotQuote("Bifurcation diagram: omega at t = t_skip + k T (t_skip = " +
                                       FormatNumber(options.poincare.t_skip) + " s; " + title + ")")
       << "\nset ylabel \"omega at the strobe times [rad/s]\"\n"
       << "plot \"poincare.csv\" using 2:5 skip 1 with dots lc rgb \"#08306b\"\n"
       << "set title \"the same for alpha mod 2 pi (where a stick froze the angle, omega is 0)\"\n"
       << "set ylabel \"alpha mod 2 pi at the strobe times [rad]\"\nset yrange [0:2*pi]\n"
       << "plot \"poincare.csv\" using 2:6 skip 1 with dots lc rgb \"#08306b\"\n"
       << "set autoscale y\nset datafile separator whitespace\n";
  }
  if (lyap) {
    WriteTextFile(staging / "lyapunov.dat", lyapunov);
    const LyapunovOptions& lo = options.sensitivity.lyapunov;
    gp << "set title " << GnuplotQuote("Largest Lyapunov exponent +- 2 SE (renormalised pair, "
                                       "averaged over [" + FormatNumber(lo.transient) + ", " +
                                       FormatNumber(lo.transient + lo.DurationFor(scenario.t_a)) +
                                       "] s; " + title + ")")
       << "\nset ylabel \"lambda [1/s]\"\n"
       << "set style fill solid 0.35 noborder\n"
       << "plot \"lyapunov.dat\" using 1:($2 > 0 ? $2 : 0) with filledcurves y=0 lc rgb \"#d6604d\", \\\n"
       << "     \"lyapunov.dat\" using 1:2:(2*$3) with yerrorbars pt 7 ps 0.4 lw 1 lc rgb \"#2166ac\", \\\n"
       << "     \"lyapunov.dat\" using 1:2 with lines lw 1 lc rgb \"#2166ac\", \\\n"
       << "     0 with lines lc rgb \"black\"\n";
  }
  gp << "unset multiplot\n";
  WriteAndRunGnuplot(staging, "bifurcation", gp.str(), warn);
}

}  // namespace stickslip::cli

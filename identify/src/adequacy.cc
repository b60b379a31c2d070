// Adequacy of a fit (adequacy.h): per channel, against the stated noise and
// for structure, and around the simulated stick exits.
//
//   chi^2       sum of squared weighted residuals against effective samples
//               minus the channel's share of the fitted parameters (only
//               with a stated sigma: an estimated one makes it fit by
//               construction);
//   Ljung–Box   Q = N (N + 2) sum_{k <= L} rho_k^2 / (N - k) of the residuals
//               in time order, ~chi^2_L for white residuals whatever sigma
//               is; an encoder's run of identical readings is one value;
//   runs        Wald–Wolfowitz on the signs: too few sign changes = slowly
//               varying residuals;
//   stick exits mean square within stick_window of the simulated stick exits
//               over the mean square elsewhere (ln of the ratio ~ normal
//               with variance 2/n_in + 2/n_out for Gaussian residuals):
//               a misfit of the stick threshold (mu_s != mu) or of the
//               friction law shows there first.
// Each test fails below FitOptions::adequacy_alpha. On an encoder's angle
// the first three are judged against the exact quantiser's null
// (adequacy.h, QuantiserNull).
#include "adequacy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "fit_stages.h"
#include "stickslip/format.h"
#include "stickslip/identify/random.h"

namespace stickslip::identify::internal {

double ChiSquareTail(double x, double nu) {
  if (!(nu > 0.0)) return 1.0;
  const double h = 2.0 / (9.0 * nu);
  const double z = (std::cbrt(std::max(x, 0.0) / nu) - (1.0 - h)) / std::sqrt(h);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

namespace {

double NormalTail(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

// One value per observation, in time order: residuals, a run of identical
// encoder readings collapsed into one (sum / sqrt(n) = the run's error /
// sigma). w: the residuals' weights.
std::vector<double> Observations(const double* r, const double* w, int n) {
  std::vector<double> out;
  out.reserve(static_cast<size_t>(n));
  int i = 0;
  while (i < n) {
    const int len = static_cast<int>(std::lround(1.0 / (w[i] * w[i])));
    double sum = 0.0;
    int k = 0;
    for (; k < std::max(len, 1) && i + k < n; ++k) sum += r[i + k];
    out.push_back(sum / std::sqrt(static_cast<double>(k)));
    i += k;
  }
  return out;
}

// Ljung–Box Q over lags 1..lags of y; 0 for constant y.
double LjungBoxQ(const std::vector<double>& y, int lags) {
  const size_t n = y.size();
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(n);
  double c0 = 0.0;
  for (double v : y) c0 += (v - mean) * (v - mean);
  if (!(c0 > 0.0)) return 0.0;
  double q = 0.0;
  for (int k = 1; k <= lags; ++k) {
    double ck = 0.0;
    for (size_t i = static_cast<size_t>(k); i < n; ++i) ck += (y[i] - mean) * (y[i - k] - mean);
    const double rho = ck / c0;
    q += rho * rho / static_cast<double>(n - static_cast<size_t>(k));
  }
  return static_cast<double>(n) * (static_cast<double>(n) + 2.0) * q;
}

// Wald–Wolfowitz z of the signs of y; 0 with fewer than 2 of either sign.
double RunsZ(const std::vector<double>& y) {
  double np = 0, nm = 0, runs = 0;
  int last = 0;
  for (double v : y) {
    const int s = v > 0.0 ? 1 : v < 0.0 ? -1 : 0;
    if (s == 0) continue;
    (s > 0 ? np : nm) += 1;
    if (s != last) runs += 1;
    last = s;
  }
  const double n = np + nm;
  if (np < 2 || nm < 2) return 0.0;
  const double mean = 2.0 * np * nm / n + 1.0;
  const double var = 2.0 * np * nm * (2.0 * np * nm - n) / (n * n * (n - 1.0));
  return var > 0.0 ? (runs - mean) / std::sqrt(var) : 0.0;
}

// The quantiser's null (ChannelFit::null_replicates, adequacy.h): the
// statistics of kReplicates synthetic encoder records of the fitted angle.
// `model` the fitted angle before the encoder (the sensed angle less the
// floor bias), `data_w` the data's weights (0 = a dropped outlier, kept
// dropped), `lags` the data's Ljung–Box lags.
constexpr int kReplicates = 200;
constexpr std::uint64_t kNullSeed = 20261215;
struct NullMoments {
  double chi2_sd{0.0}, q_mean{0.0}, q_sd{0.0}, z_mean{0.0}, z_sd{0.0};
};

NullMoments QuantiserNull(const ExperimentData& x, int c, const std::vector<double>& model,
                          const std::vector<double>& data_w, int lags, std::uint64_t seed) {
  const int n = static_cast<int>(model.size());
  const double q = x.sensors.quantum();
  const bool floor = x.sensors.quantizer == Quantizer::kFloor;
  const double bias = floor ? -0.5 * q : 0.0;
  const double sigma = x.sigma[c];
  const double gauss = std::sqrt(std::max(sigma * sigma - q * q / 12.0, 0.0));
  NormalGenerator rng(seed);
  std::vector<double> reading(static_cast<size_t>(n)), r(static_cast<size_t>(n));
  double s[3][2] = {};  // sums and sums of squares: chi^2, Q, z
  for (int b = 0; b < kReplicates; ++b) {
    // Stratified shifts: one in each 1/kReplicates of a count.
    const double u = q * (b + rng.Uniform()) / kReplicates;
    for (int i = 0; i < n; ++i) {
      const double a = model[static_cast<size_t>(i)] + u +
                       (gauss > 0.0 ? gauss * rng.Normal() : 0.0);
      reading[static_cast<size_t>(i)] = (floor ? std::floor(a / q) : std::round(a / q)) * q - u;
    }
    std::vector<double> w = EncoderRunWeights(reading);
    double chi2 = 0.0;
    for (int i = 0; i < n; ++i) {
      const size_t k = static_cast<size_t>(i);
      if (data_w[k] == 0.0) w[k] = 0.0;
      r[k] = w[k] * (reading[k] - model[k] - bias) / sigma;
      chi2 += r[k] * r[k];
    }
    const std::vector<double> obs = Observations(r.data(), w.data(), n);
    const double stat[3] = {chi2, LjungBoxQ(obs, lags), RunsZ(obs)};
    for (int k = 0; k < 3; ++k) s[k][0] += stat[k], s[k][1] += stat[k] * stat[k];
  }
  auto moments = [&](int k, double* mean, double* sd) {
    *mean = s[k][0] / kReplicates;
    *sd = std::sqrt(std::max(s[k][1] - kReplicates * *mean * *mean, 0.0) / (kReplicates - 1));
  };
  NullMoments m;
  double chi2_mean = 0.0;
  moments(0, &chi2_mean, &m.chi2_sd);
  moments(1, &m.q_mean, &m.q_sd);
  moments(2, &m.z_mean, &m.z_sd);
  return m;
}

// Upper tail of x under a scaled chi^2 g chi^2_h of the given mean and sd.
double ScaledChiSquareTail(double x, double mean, double sd) {
  const double g = sd * sd / (2.0 * mean);
  return ChiSquareTail(x / g, mean / g);
}

// Mean square within the window of stick exits vs elsewhere.
void StickExits(const double* r, const ExperimentData& x, int c, int n, const Sensed& s,
                double window, ChannelFit* ch) {
  std::vector<double> exits;
  for (int i = 1; i < n && i < static_cast<int>(s.samples.size()); ++i) {
    if (s.samples[static_cast<size_t>(i - 1)].mode == Mode::kStick &&
        s.samples[static_cast<size_t>(i)].mode != Mode::kStick) {
      exits.push_back(s.samples[static_cast<size_t>(i)].t);
    }
  }
  if (exits.empty()) return;
  double in = 0, out = 0, n_in = 0, n_out = 0;
  size_t next = 0;
  for (int i = 0; i < n; ++i) {
    const double t = s.samples[static_cast<size_t>(i)].t;
    while (next < exits.size() && exits[next] + window < t) ++next;
    const bool near = next < exits.size() && std::fabs(exits[next] - t) <= window;
    const double w2 = x.Weight(c, i) * x.Weight(c, i);
    (near ? in : out) += r[i] * r[i];
    (near ? n_in : n_out) += w2;
  }
  if (n_in < 5 || n_out < 5 || !(out > 0.0)) return;
  ch->stick_ratio = (in / n_in) / (out / n_out);
  const double z = std::log(ch->stick_ratio) / std::sqrt(2.0 / n_in + 2.0 / n_out);
  ch->stick_p = NormalTail(z);
}

// Likely causes, from what the fit did not include, each with the job key
// that adds it (cli/SCHEMA.md names them).
std::string Causes(const FitReport& report, const ExperimentData& x, int e, bool stick) {
  auto fitted = [&](const std::string& name) {
    for (const ParameterEstimate& p : report.parameters) {
      if (p.scenario_name == name && (p.experiment < 0 || p.experiment == e)) return true;
    }
    return false;
  };
  const bool windows = report.method == FitMethod::kMultipleShooting;
  std::vector<std::string> causes;
  std::vector<std::string> laws;
  if (!fitted("mu_static")) {
    laws.push_back("static friction above the kinetic (add \"mu_static\" to \"fit.parameters\")");
  }
  if (!fitted("c_v")) {
    laws.push_back("viscous cart friction (add \"c_v\" to \"fit.parameters\")");
  }
  if (!fitted("v_stribeck")) {
    laws.push_back("a rate-dependent friction law (set \"v_stribeck\" and add it with "
                   "\"mu_static\" to \"fit.parameters\")");
  }
  laws.push_back("a position-dependent one (a \"friction_field\")");
  std::string friction = "unmodelled friction: ";
  for (size_t i = 0; i < laws.size(); ++i) friction += (i ? ", " : "") + laws[i];
  friction += "; \"fit.candidates\" compares such models";
  std::string sensors;
  for (const std::string& name : SensorParameterNames()) {
    // Multiple shooting fits every window's angle: no angle offset.
    if (!fitted(name) && !(windows && name == "angle_offset")) {
      sensors += (sensors.empty() ? "" : ", ") + name;
    }
  }
  if (stick) causes.push_back(friction);
  if (!sensors.empty()) {
    causes.push_back("a sensor effect not fitted (" + sensors +
                     ": drop them from \"fit.fixed\", or set \"fit.sensor_parameters\": true)");
  }
  if (!windows && (!fitted("alpha0") || !fitted("c0"))) {
    causes.push_back("a wrong initial state (\"start\": \"estimate\" fits alpha0, omega0, c0)");
  }
  if (!stick) causes.push_back(friction);
  if (x.voltage_fit.sigma > 0.0 && !x.voltage_fit.smoothed &&
      x.scenario.voltage.kind == VoltageKind::kPiecewiseLinear) {
    causes.push_back("noise of the recorded voltage (\"voltage_input\": \"smooth\")");
  }
  if (!windows && report.method_choice.checked && report.method_choice.growth > 1.0) {
    causes.push_back("a local minimum of single shooting over a record where perturbations grow "
                     "e^" + FormatNumber(report.method_choice.growth, 3) +
                     "-fold (\"fit\": {\"method\": \"multiple_shooting\"})");
  }
  causes.push_back("sensor noise larger than stated (state \"sigma_current\", \"sigma_angle\" or "
                   "\"estimate\"), or outliers (\"fit\": {\"loss\": \"huber\"})");
  std::string s;
  for (size_t i = 0; i < causes.size(); ++i) s += (i ? "; " : "") + causes[i];
  return s;
}

// The chi^2, Ljung–Box and runs tests of channel c (rc its n weighted
// residuals) against their null (ChannelFit::null_replicates); fills *ch
// and appends the failures to *symptoms. True when the residuals are at
// the integrator's error level (no structure tests).
bool ResidualTests(const ExperimentData& x, int c, int n, const double* rc, const Sensed& sensed,
                   const FitOptions& options, ChannelFit* ch,
                   std::vector<std::string>* symptoms) {
  const double alpha = options.adequacy_alpha;
  // Residuals at the integrator's error level (noise-free data, a model
  // that is the data's own) are structured by nature: the structure
  // tests need residuals above 1e-7 of the channel's range.
  const std::vector<double>& y = x.trace->Of(ch->channel);
  const auto [lo, hi] = std::minmax_element(y.begin(), y.begin() + n);
  const bool numerical = ch->rmse < 1e-7 * std::max(*hi - *lo, std::fabs(*hi));
  std::vector<double> w(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) w[static_cast<size_t>(i)] = x.Weight(c, i);
  const std::vector<double> obs = Observations(rc, w.data(), n);
  ch->ljung_box_lags = std::min<int>(options.ljung_box_lags, static_cast<int>(obs.size() / 4));
  if (ch->ljung_box_lags >= 1) ch->ljung_box = LjungBoxQ(obs, ch->ljung_box_lags);
  ch->runs_z = RunsZ(obs);
  const int lags = std::max(ch->ljung_box_lags, 1);
  // The i.i.d. null's moments, or the quantiser's (each sd at least the
  // i.i.d. one).
  double chi2_sd = std::sqrt(2.0 * ch->chi2_dof), q_mean = lags, q_sd = std::sqrt(2.0 * lags);
  double z_mean = 0.0, z_sd = 1.0;
  const bool encoder = ch->channel == Channel::kAngle && x.sensors.quantum() > 0.0 &&
                       static_cast<int>(sensed.angle.size()) >= n && !numerical;
  if (encoder) {
    const double bias = x.sensors.quantizer == Quantizer::kFloor ? -0.5 * x.sensors.quantum() : 0;
    std::vector<double> model(sensed.angle.begin(), sensed.angle.begin() + n);
    for (double& a : model) a -= bias;
    const NullMoments m = QuantiserNull(x, c, model, w, lags, kNullSeed + ch->experiment);
    ch->null_replicates = kReplicates;
    chi2_sd = std::max(chi2_sd, m.chi2_sd);
    q_mean = std::max(q_mean, m.q_mean);
    q_sd = std::max(q_sd, m.q_sd);
    z_mean = m.z_mean;
    z_sd = std::max(z_sd, m.z_sd);
  }
  ch->chi2_null_sd = chi2_sd;
  ch->ljung_box_null_mean = q_mean;
  ch->ljung_box_null_sd = q_sd;
  ch->runs_z_null_mean = z_mean;
  ch->runs_z_null_sd = z_sd;
  if (!ch->sigma_estimated) {
    ch->chi2_p = encoder ? ScaledChiSquareTail(ch->chi2, ch->chi2_dof, chi2_sd)
                         : ChiSquareTail(ch->chi2, ch->chi2_dof);
    if (ch->chi2_p < alpha) {
      symptoms->push_back("residuals " + FormatNumber(std::sqrt(ch->chi2 / ch->chi2_dof), 3) +
                          " times the stated noise (chi^2/dof = " +
                          FormatNumber(ch->chi2 / ch->chi2_dof, 4) + ", p = " +
                          FormatNumber(ch->chi2_p, 2) + ")");
    }
  }
  if (ch->ljung_box_lags >= 1 && ch->ljung_box > 0.0) {
    ch->ljung_box_p = encoder ? ScaledChiSquareTail(ch->ljung_box, q_mean, q_sd)
                              : ChiSquareTail(ch->ljung_box, ch->ljung_box_lags);
  }
  ch->runs_p = NormalTail(-(ch->runs_z - z_mean) / z_sd);
  if (numerical) ch->ljung_box_p = 1.0, ch->runs_z = 0.0, ch->runs_p = 0.5;
  if (ch->ljung_box_p < alpha || ch->runs_p < alpha) {
    std::string null = encoder ? " (null of the quantised fitted angle: Q " +
                                     FormatNumber(q_mean, 3) + " +- " + FormatNumber(q_sd, 3) +
                                     ", z " + FormatNumber(z_mean, 3) + " +- " +
                                     FormatNumber(z_sd, 3) + ")"
                               : "";
    symptoms->push_back("structured residuals (Ljung-Box Q = " + FormatNumber(ch->ljung_box, 4) +
                        " over " + std::to_string(ch->ljung_box_lags) + " lags, p = " +
                        FormatNumber(ch->ljung_box_p, 2) + "; runs test z = " +
                        FormatNumber(ch->runs_z, 3) + null + ")");
  }
  return numerical;
}

}  // namespace

void AssessAdequacy(const TraceProblem& problem, const std::vector<double>& r,
                    const std::vector<Sensed>& sensed, const FitOptions& options,
                    FitReport* report) {
  AssessAdequacy(problem.experiments(), problem.num_parameters(), r, sensed, options, report);
}

void AssessAdequacy(const std::vector<ExperimentData>& experiments, int p,
                    const std::vector<double>& r, const std::vector<Sensed>& sensed,
                    const FitOptions& options, FitReport* report) {
  std::vector<int> offset;
  int total = 0;
  for (const ExperimentData& x : experiments) {
    offset.push_back(total);
    total += static_cast<int>(x.trace->size()) * x.num_channels();
  }
  const double alpha = options.adequacy_alpha;
  double total_eff = 0.0;
  for (ChannelFit& ch : report->channels) {
    const ExperimentData& x = experiments[static_cast<size_t>(ch.experiment)];
    const int c = static_cast<int>(ch.channel);
    ch.effective_samples = 0.0;
    for (int i = 0; i < static_cast<int>(x.trace->size()); ++i) {
      ch.effective_samples += x.Weight(c, i) * x.Weight(c, i);
    }
    total_eff += ch.effective_samples;
  }
  report->adequate = true;
  const size_t ne = experiments.size();
  for (ChannelFit& ch : report->channels) {
    const int e = ch.experiment;
    const ExperimentData& x = experiments[static_cast<size_t>(e)];
    const int c = static_cast<int>(ch.channel);
    const int n = static_cast<int>(x.trace->size());
    const double* rc = r.data() + offset[static_cast<size_t>(e)] + n * x.rank(c);
    // r is weighted with the final sigma; the chi^2 test is against the
    // stated one, which the final sigma is when not estimated.
    ch.chi2 = 0.0;
    for (int i = 0; i < n; ++i) ch.chi2 += rc[i] * rc[i];
    ch.chi2_dof = ch.effective_samples * (1.0 - p / std::max(total_eff, 1.0));
    std::vector<std::string> symptoms;
    const bool numerical = ResidualTests(x, c, n, rc, sensed[static_cast<size_t>(e)],
                                         options, &ch, &symptoms);
    if (!numerical) {
      StickExits(rc, x, c, n, sensed[static_cast<size_t>(e)], options.stick_window, &ch);
    }
    const bool stick = ch.stick_p < alpha;
    if (stick) {
      symptoms.push_back("misfit concentrated around the stick exits (mean square within " +
                         FormatNumber(options.stick_window, 3) + " s of them " +
                         FormatNumber(ch.stick_ratio, 3) + " times that elsewhere, p = " +
                         FormatNumber(ch.stick_p, 2) + ")");
    }
    ch.adequate = symptoms.empty();
    if (ch.adequate) continue;
    report->adequate = false;
    std::string w = "the model does not explain the " + std::string(ChannelName(ch.channel)) +
                    (ne > 1 ? " of experiment " + std::to_string(e) : "") + ": ";
    for (size_t i = 0; i < symptoms.size(); ++i) w += (i ? "; " : "") + symptoms[i];
    w += ". Likely causes: " + Causes(*report, x, e, stick);
    report->warnings.push_back(w);
  }
  if (!report->adequate) report->identifiable = false;
}

}  // namespace stickslip::identify::internal

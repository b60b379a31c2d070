#include "job_kinds.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include "errors.h"
#include "executor.h"
#include "job_common.h"
#include "journal.h"
#include "json_libsim.h"
#include "json_uq.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/format.h"
#include "stickslip/uq/statistics.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSamplesFile = "samples.jsonl";
// Changes whenever the meaning of a samples.jsonl line changes.
constexpr const char* kSamplesFormat = "stickslip-ensemble-samples-1";

// The "output" object of an ensemble job.
struct EnsembleOutputOptions {
  std::vector<double> quantiles{0.01, 0.05, 0.1, 0.25, 0.5,
                                0.75, 0.9,  0.95, 0.99};  // probabilities in [0, 1]
  bool plot{true};                // stick_time.png, convergence.png, episodes.png
  bool episodes_csv{true};        // episodes.csv (one row per stick episode)
};

FieldTable<EnsembleOutputOptions> EnsembleOutputTable() {
  using O = EnsembleOutputOptions;
  Field<O> quantiles = Numbers("quantiles", &O::quantiles, "", "the probabilities of the quantiles in result.json");
  quantiles.schema["items"] = Json{{"type", "number"}, {"minimum", 0}, {"maximum", 1}};
  quantiles.read = [read = quantiles.read, k = quantiles.key](JsonObject& o, O* out) {
    read(o, out);
    for (size_t i = 0; i < out->quantiles.size(); ++i) {
      const double q = out->quantiles[i];
      if (!(q >= 0.0 && q <= 1.0)) {
        throw InputError(o.FieldName(k) + "[" + std::to_string(i) + "] = " + FormatNumber(q) +
                         ": must be in [0, 1]");
      }
    }
  };
  return {Bool("plot", &O::plot, "draw the plots"), Bool("episodes", &O::episodes_csv, "write episodes.csv"),
          quantiles};
}

// The files and statistics of a finished ensemble are made from its journal
// in bounded memory. The journal (samples.jsonl) holds one record per sample
// in the order the samples finished. The outputs are in sample index order,
// so that they are the same for any thread count and after any resume:
//   pass 1  reads the journal once and notes where each index's record is
//           (8 bytes per sample);
//   pass 2  reads the records in index order, writing samples.csv and
//           episodes.csv as it goes, updating the streaming moments and the
//           convergence trace, and appending each output to a binary column
//           file (8 bytes a value, in the staging directory);
//   pass 3  computes exact quantiles and the histograms from the column
//           files (uq::ExactQuantiles: eight passes of radix selection),
//           then removes them.
// Nothing holds all samples: memory is the 8 bytes per sample of pass 1 plus
// a constant.

// Failed samples listed by index and message in result.json.
constexpr size_t kListedFailures = 10;
// Bins of the stick-time histogram and of the episode density.
constexpr int kHistogramBins = 60;
constexpr int kDensityBins = 48;
// Episodes shorter than this are drawn at this length on the log axis of
// the episode density (an episode may be of zero length, docs/model.md).
constexpr double kShortestDrawnEpisode = 1e-9;

bool IsQmc(const uq::EnsembleProblem& p) {
  return p.design.method == uq::SamplingMethod::kQuasiMonteCarlo;
}

// "Monte Carlo", or "randomised QMC, <sequence>, <R> replicates".
std::string SamplingText(const uq::EnsembleProblem& p) {
  return IsQmc(p) ? std::string("randomised QMC, ") + uq::QmcSequenceName(p.design.sequence) +
                        ", " + std::to_string(p.design.replicates) + " replicates"
                  : std::string("Monte Carlo");
}

// A column of doubles in a binary scratch file, read back by Replay();
// removed when destroyed.
class ColumnFile : public OutFile {
 public:
  using OutFile::OutFile;
  ~ColumnFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  ColumnFile(const ColumnFile&) = delete;
  ColumnFile& operator=(const ColumnFile&) = delete;

  void Add(double x) { out_.write(reinterpret_cast<const char*>(&x), sizeof x); }
  const fs::path& path() const { return path_; }
  uq::ColumnReplay Replay() const {
    return [this](const std::function<void(double)>& visit) {
      std::ifstream in(path_, std::ios::binary);
      std::vector<double> chunk(8192);
      while (in) {
        const size_t got = ReadChunk(in, &chunk);
        for (size_t i = 0; i < got; ++i) visit(chunk[i]);
      }
    };
  }
  // Reads up to chunk->size() values from `in` into *chunk; how many.
  static size_t ReadChunk(std::ifstream& in, std::vector<double>* chunk) {
    in.read(reinterpret_cast<char*>(chunk->data()),
            static_cast<std::streamsize>(chunk->size() * sizeof(double)));
    return static_cast<size_t>(in.gcount()) / sizeof(double);
  }
};

// Calls visit(a_i, b_i) for the values of two columns of equal length, in
// step, a chunk at a time.
void ReplayPairs(const ColumnFile& a, const ColumnFile& b,
                 const std::function<void(double, double)>& visit) {
  std::ifstream in_a(a.path(), std::ios::binary), in_b(b.path(), std::ios::binary);
  std::vector<double> ca(8192), cb(8192);
  while (in_a && in_b) {
    const size_t got = std::min(ColumnFile::ReadChunk(in_a, &ca), ColumnFile::ReadChunk(in_b, &cb));
    for (size_t i = 0; i < got; ++i) visit(ca[i], cb[i]);
  }
}

// One output of the samples: its moments (overall and per replicate) and
// its column.
struct Output {
  Output(std::string n, const fs::path& dir, int replicates, bool interval)
      : name(std::move(n)),
        per_replicate(static_cast<size_t>(replicates)),
        column(dir / (".column_" + name + ".bin")),
        has_interval(interval) {}
  void Add(double x, int replicate) {
    moments.Add(x);
    per_replicate[static_cast<size_t>(replicate)].Add(x);
    column.Add(x);
  }
  std::string name;
  uq::RunningMoments moments;
  std::vector<uq::RunningMoments> per_replicate;
  ColumnFile column;
  bool has_interval;
};

// Pass 1: the byte offset of each index's first record in the journal.
std::vector<std::uint64_t> IndexJournal(const fs::path& journal, long samples) {
  std::vector<std::uint64_t> offsets(static_cast<size_t>(samples), ~std::uint64_t{0});
  std::ifstream in(journal, std::ios::binary);
  std::string line;
  std::uint64_t offset = 0;
  bool header = true;
  static const std::string kPrefix = "{\"index\":";
  while (std::getline(in, line)) {
    const std::uint64_t here = offset;
    offset += line.size() + 1;
    if (header) {
      header = false;
      continue;
    }
    if (line.compare(0, kPrefix.size(), kPrefix) != 0) continue;
    const long index = std::strtol(line.c_str() + kPrefix.size(), nullptr, 10);
    if (index >= 0 && index < samples && offsets[static_cast<size_t>(index)] == ~std::uint64_t{0}) {
      offsets[static_cast<size_t>(index)] = here;
    }
  }
  for (long i = 0; i < samples; ++i) {
    if (offsets[static_cast<size_t>(i)] == ~std::uint64_t{0}) {
      throw RuntimeError("\"" + journal.string() + "\" has no record of sample " +
                         std::to_string(i));
    }
  }
  return offsets;
}

uq::SampleRecord ReadRecordAt(std::ifstream& in, std::uint64_t offset, long index,
                              const fs::path& journal) {
  std::string line;
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  std::getline(in, line);
  Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
  uq::SampleRecord r;
  if (j.is_object()) j.erase("index");
  if (!SampleRecordFromJson(index, j, &r)) {
    throw RuntimeError("\"" + journal.string() + "\": unreadable record of sample " +
                       std::to_string(index));
  }
  return r;
}

// Everything pass 2 accumulates.
struct Accumulated {
  Accumulated(const fs::path& dir, int replicates)
      : stick_time("stick_time", dir, replicates, true),
        episodes("episodes", dir, replicates, true),
        reversals("reversals", dir, replicates, true),
        length("episode_length", dir, 1, false),
        position("episode_position", dir, 1, false),
        trace(replicates) {}
  Output stick_time, episodes, reversals;
  Output length, position;  // over all episodes of all samples
  std::vector<Output*> All() { return {&stick_time, &episodes, &reversals, &length, &position}; }
  uq::ConvergenceTrace trace;
  long failed{0};
  Json failures = Json::array();
};

// Passes 1 and 2: samples.csv, episodes.csv and the columns, in index order.
void ReadInIndexOrder(const fs::path& staging, const fs::path& journal,
                      const uq::EnsembleProblem& p, bool episodes_csv, Accumulated* acc) {
  const std::vector<std::uint64_t> offsets = IndexJournal(journal, p.design.samples);
  std::ifstream in(journal, std::ios::binary);
  OutFile samples(staging / "samples.csv");
  std::string header = IsQmc(p) ? "index,replicate" : "index";
  for (const std::string& name : InputNames(p)) header += "," + name;
  samples.Write(header + ",stick_time,episodes,reversals,ok\n");
  std::optional<OutFile> episodes;
  if (episodes_csv) {
    episodes.emplace(staging / "episodes.csv");
    episodes->Write("sample,start,end,length,position\n");
  }
  for (long i = 0; i < p.design.samples; ++i) {
    const uq::SampleRecord r = ReadRecordAt(in, offsets[static_cast<size_t>(i)], i, journal);
    std::string row = std::to_string(r.index) + (IsQmc(p) ? "," + std::to_string(r.replicate) : "");
    for (double x : r.inputs) row += "," + FormatNumber(x);
    samples.Write(row + "," + CsvRow(r.stick_time, r.episodes, r.reversals, r.ok));
    if (!r.ok) {
      ++acc->failed;
      acc->trace.Skip();
      if (acc->failures.size() < kListedFailures) {
        acc->failures.push_back(Json{{"index", i}, {"message", r.message}});
      }
      continue;
    }
    acc->stick_time.Add(r.stick_time, r.replicate);
    acc->episodes.Add(r.episodes, r.replicate);
    acc->reversals.Add(r.reversals, r.replicate);
    acc->trace.Add(r.stick_time, r.replicate);
    std::string rows;
    for (const uq::EpisodeRecord& e : r.episode_list) {
      acc->length.Add(e.end - e.start, 0);
      acc->position.Add(e.position, 0);
      if (episodes_csv) rows += CsvRow(i, e.start, e.end, e.end - e.start, e.position);
    }
    if (episodes) episodes->Write(rows);
  }
  acc->trace.Finish();
  samples.Close();
  if (episodes) episodes->Close();
  for (Output* o : acc->All()) o->column.Close();
}

// The statistics of one output in result.json: count, mean, std, mean_ci95
// ([low, high], null when it cannot be estimated; outputs of the samples
// only), quantiles ({"0.1": ..., ...}), p_zero, min, max.
Json Statistics(const Output& o, const uq::MeanInterval& interval,
                const std::vector<double>& probabilities) {
  const uq::RunningMoments& m = o.moments;
  Json j{{"count", m.count()}};
  if (m.count() == 0) return j;
  j["mean"] = m.mean();
  j["std"] = m.sd();
  if (o.has_interval) {
    j["mean_ci95"] = std::isnan(interval.half_width) ? Json(nullptr)
                                                     : Json::array({interval.low(), interval.high()});
  }
  const std::vector<double> quantiles = uq::ExactQuantiles(o.column.Replay(), m.count(), probabilities);
  Json q = Json::object();
  for (size_t i = 0; i < probabilities.size() && i < quantiles.size(); ++i) {
    q[FormatNumber(probabilities[i])] = quantiles[i];
  }
  j["quantiles"] = std::move(q);
  j["p_zero"] = static_cast<double>(m.zeros()) / static_cast<double>(m.count());
  j["min"] = m.min();
  j["max"] = m.max();
  return j;
}

void WriteConvergence(const fs::path& staging, const uq::ConvergenceTrace& trace) {
  WriteTextFile(staging / "convergence.csv",
                CsvTable("n,mean,ci95_low,ci95_high", trace.points(),
                         [](const uq::ConvergenceTrace::Point& pt) {
                           return CsvRow(pt.n, pt.interval.mean, pt.interval.low(), pt.interval.high());
                         }));
}

// stick_time_hist.dat: bin centre, density, count.
void WriteStickTimeHistogram(const fs::path& staging, const Output& o) {
  const double lo = o.moments.min(), hi = o.moments.max();
  const bool single = !(hi > lo);
  uq::Histogram h(single ? lo - 0.5 : lo, single ? lo + 0.5 : hi, single ? 1 : kHistogramBins);
  o.column.Replay()([&](double x) { h.Add(x); });
  std::string dat;
  for (int i = 0; i < h.bins(); ++i) {
    dat += FormatNumber(h.BinCenter(i)) + " " + FormatNumber(h.Density(i)) + " " +
           std::to_string(h.count(i)) + "\n";
  }
  WriteTextFile(staging / "stick_time_hist.dat", dat);
}

// episodes_density.dat: position, log10 length, density, as gnuplot's
// image grid (blank line after each position).
void WriteEpisodeDensity(const fs::path& staging, const Output& length, const Output& position) {
  auto log_length = [](double l) { return std::log10(std::max(l, kShortestDrawnEpisode)); };
  const double llo = log_length(length.moments.min()), lhi = log_length(length.moments.max());
  const double plo = position.moments.min(), phi = position.moments.max();
  uq::Histogram2D h(plo, phi > plo ? phi : plo + 1e-6, kDensityBins, llo,
                    lhi > llo ? lhi : llo + 1.0, kDensityBins);
  ReplayPairs(position.column, length.column,
              [&](double x, double l) { h.Add(x, log_length(l)); });
  std::string dat;
  for (int i = 0; i < h.x_axis().bins(); ++i) {
    for (int j = 0; j < h.y_axis().bins(); ++j) {
      // Empty cells are NaN: left blank on the logarithmic colour scale.
      const double density = h.Density(i, j);
      dat += FormatNumber(h.x_axis().BinCenter(i)) + " " + FormatNumber(h.y_axis().BinCenter(j)) +
             " " + (density > 0 ? FormatNumber(density) : std::string("NaN")) + "\n";
    }
    dat += "\n";
  }
  WriteTextFile(staging / "episodes_density.dat", dat);
}

std::string Title(const uq::EnsembleProblem& p, const std::string& what) {
  return what + ": " + std::to_string(p.design.samples) + " samples (" + SamplingText(p) +
         "), t_a = " + FormatNumber(p.base.t_a) + " s";
}

std::string PlotHeader(const std::string& name) {
  return GnuplotHeader(name, 1200, 800, 12) + "set grid lc rgb \"#dddddd\"\n";
}

void WritePlots(const fs::path& staging, const uq::EnsembleProblem& p, const uq::RunningMoments& m,
                bool have_episodes, std::ostream& warn) {
  std::ostringstream hist;
  hist << PlotHeader("stick_time") << "set title " << GnuplotQuote(Title(p, "Total stick time"))
       << "\nset xlabel \"total stick time [s]\"\nset ylabel \"density [1/s]\"\n"
       << "set key top right box opaque\nset style fill solid 0.7 noborder\n"
       << "set arrow from " << FormatNumber(m.mean()) << ", graph 0 to " << FormatNumber(m.mean())
       << ", graph 1 nohead lw 2 lc rgb \"#b2182b\"\n"
       << "plot \"stick_time_hist.dat\" using 1:2 with boxes lc rgb \"#2166ac\" title "
       << GnuplotQuote("density (P(no stick) = " +
                       FormatNumber(static_cast<double>(m.zeros()) / m.count(), 3) + ")")
       << ", \\\n     NaN with lines lw 2 lc rgb \"#b2182b\" title "
       << GnuplotQuote("mean " + FormatNumber(m.mean(), 5) + " s") << "\n";
  WriteAndRunGnuplot(staging, "stick_time", hist.str(), warn);

  std::ostringstream conv;
  conv << PlotHeader("convergence") << "set datafile separator \",\"\n"
       << "set title " << GnuplotQuote(Title(p, "Mean stick time against N")) << "\n"
       << "set xlabel \"samples N\"\nset ylabel \"mean stick time [s]\"\nset logscale x\n"
       << "set autoscale xfix\n"
       << "set key top right box opaque\n"
       << "plot \"convergence.csv\" using 1:3:4 skip 1 with filledcurves fc rgb \"#c6dbef\" title \"95% confidence band\", \\\n"
       << "     \"convergence.csv\" using 1:2 skip 1 with lines lw 2 lc rgb \"#2166ac\" title \"running mean\"\n";
  WriteAndRunGnuplot(staging, "convergence", conv.str(), warn);

  if (!have_episodes) return;
  std::ostringstream ep;
  ep << PlotHeader("episodes") << "set title "
     << GnuplotQuote(Title(p, "Stick episodes: length and position on the rail")) << "\n"
     << "set xlabel \"cart position x = d cos(alpha*) [m]\"\n"
     << "set ylabel \"log10 episode length [s]\"\n"
     << "set cblabel \"density [1/(m decade)], logarithmic\"\nset logscale cb\n"
     << "set palette defined (0 \"#ffffff\", 1 \"#c6dbef\", 2 \"#4292c6\", 3 \"#08306b\")\n"
     << "set autoscale fix\nunset key\n"
     << "plot \"episodes_density.dat\" using 1:2:3 with image\n";
  WriteAndRunGnuplot(staging, "episodes", ep.str(), warn);
}

class EnsembleJob : public JobBase {
 public:
  using JobBase::JobBase;
  std::string kind() const override { return "ensemble"; }
  bool ResumesFromStaging() const override { return true; }

  std::string Describe() const override {
    std::ostringstream os;
    const uq::EnsembleDesign& d = problem_.design;
    os << "ensemble of " << d.samples << " samples (" << SamplingText(problem_) << ", seed "
       << d.seed << ") over ";
    for (size_t i = 0; i < problem_.parameters.size(); ++i) {
      os << (i ? ", " : "") << problem_.parameters[i].name << " ~ "
         << problem_.parameters[i].distribution.Describe();
    }
    if (problem_.friction_field.active) {
      os << (problem_.parameters.empty() ? "" : ", ") << "a random friction field ("
         << FormatNumber(problem_.friction_field.rate) << " breakpoints/m, mu ~ "
         << problem_.friction_field.mu.Describe() << ")";
    } else if (problem_.parameters.empty()) {
      os << "no random parameter";
    }
    os << "; t_a = " << FormatNumber(problem_.base.t_a) << " s";
    return os.str();
  }

  Json Resolved(const RunContext& ctx) const override {
    Json j = ResolvedHead(problem_.base, /*resolve_defaults=*/false, problem_.solver);
    j["ensemble"] = EnsembleToJson(problem_, Threads(ctx));
    j["output"] = FieldsToJson(EnsembleOutputTable(), output_);
    return WithLimits(std::move(j));
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;
  void Serve(const RunContext& ctx) override { ServeJournaled(ctx, Items(ctx)); }
  std::optional<ThreadSetting> OwnThreads() const override {
    return ThreadSetting{"ensemble.threads", threads_};
  }

  // samples.jsonl: one record per finished sample.
  Journal::Identity SamplesIdentity() const {
    return JournalIdentity(
        "ensemble", kSamplesFormat,
        Json{{"samples", problem_.design.samples}, {"parameters", InputNames(problem_)}},
        problem_.design.samples, "samples");
  }
  // The samples as journaled items: payload = the samples.jsonl record.
  JournaledItems Items(const RunContext& ctx) const {
    return {kind(), limits_, [this, &ctx](RunBudget* budget) {
              WorkItems work;
              work.noun = "samples";
              work.items = problem_.design.samples;
              work.threads = Threads(ctx);
              work.label = context_.job_file.string();
              auto problem = std::make_shared<uq::EnsembleProblem>(problem_);
              problem->solver.budget = budget;
              work.compute = [problem](long index, HybridSimulator& simulator) {
                return SampleRecordToJson(uq::RunSample(*problem, index, simulator));
              };
              return work;
            }};
  }

  uq::EnsembleProblem problem_;
  int threads_{0};
  EnsembleOutputOptions output_;
};

RunReport EnsembleJob::Run(const fs::path& staging, const RunContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const long n = problem_.design.samples;
  const fs::path journal = staging / kSamplesFile;
  // A record is reused if it is a whole sample with this problem's inputs.
  auto accept = [&](const Journal::Record& r) {
    uq::SampleRecord rec;
    return SampleRecordFromJson(r.index, r.payload, &rec) &&
           rec.replicate == problem_.Replicate(r.index) &&
           rec.inputs.size() == InputNames(problem_).size();
  };
  const auto [resumed, computed] =
      RunJournaled(ctx, Items(ctx), journal, SamplesIdentity(), accept, [](long, const Json&) {});

  Accumulated acc(staging, IsQmc(problem_) ? problem_.design.replicates : 1);
  ReadInIndexOrder(staging, journal, problem_, output_.episodes_csv, &acc);
  auto interval = [this](const Output& o) {
    return IsQmc(problem_) ? uq::ReplicateInterval(o.per_replicate) : uq::MonteCarloInterval(o.moments);
  };
  const uq::MeanInterval stick = interval(acc.stick_time);
  Json statistics = Json::object();
  for (const Output* o : acc.All()) {
    statistics[o->name] = Statistics(*o, interval(*o), output_.quantiles);
  }
  WriteConvergence(staging, acc.trace);
  Json files = Json::array({"samples.csv"});
  if (output_.episodes_csv) files.push_back("episodes.csv");
  files.push_back("convergence.csv");
  files.push_back("samples.jsonl");
  if (output_.plot && acc.stick_time.moments.count() > 0) {
    WriteStickTimeHistogram(staging, acc.stick_time);
    const bool have_episodes = acc.length.moments.count() > 0;
    if (have_episodes) WriteEpisodeDensity(staging, acc.length, acc.position);
    WritePlots(staging, problem_, acc.stick_time.moments, have_episodes, *ctx.err);
    for (const char* png : {"stick_time.png", "convergence.png", "episodes.png"}) {
      if (fs::exists(staging / png)) files.push_back(png);
    }
  }
  const double wall = SecondsSince(start);
  Json r = ResultHead(acc.failed == 0,
                      std::to_string(n) + " samples, " + std::to_string(acc.failed) + " failed");
  r.update(Json{{"samples", n}, {"samples_resumed", resumed}, {"failed_samples", acc.failed}});
  if (!acc.failures.empty()) r["failures"] = acc.failures;
  r["method"] = uq::SamplingMethodName(problem_.design.method);
  if (IsQmc(problem_)) r["replicates"] = problem_.design.replicates;
  r.update(Json{{"parameters", InputNames(problem_)}, {"statistics", std::move(statistics)},
                {"files", std::move(files)}, {"wall_seconds", wall}, {"scenario", Resolved(ctx)}});
  WriteTextFile(staging / "result.json", DumpJson(r));

  std::ostringstream msg;
  if (acc.failed == 0) {
    msg << "ensemble: " << n << " samples";
    if (resumed > 0) msg << " (" << resumed << " resumed)";
    msg << ", mean stick time " << FormatNumber(stick.mean, 6) << " +- "
        << FormatNumber(stick.half_width, 2) << " s (95%); " << FixedSeconds(wall);
  } else {
    msg << acc.failed << " of " << n << " ensemble samples failed";
  }
  return {acc.failed == 0, msg.str(), n, computed, resumed};
}

std::unique_ptr<Job> ParseEnsemble(JsonObject& top, const ParseContext& ctx) {
  auto job = std::make_unique<EnsembleJob>(ctx);
  const Scenario scenario = ReadScenario(top, ctx.job_dir);
  const SimulatorOptions options = ReadSolverOptions(top);
  ReadObjectFields(top, "output", EnsembleOutputTable(), &job->output_);
  job->limits_ = ReadLimits(top);
  std::optional<JsonObject> e = top.ReadObject("ensemble");
  if (!e) {
    top.CheckNoUnknownKeys();  // "ensemle" is a typo, not a missing key
    throw InputError("missing key \"ensemble\" (e.g. \"ensemble\": {\"samples\": 1000, \"parameters\": {\"mu\": {\"distribution\": \"uniform\", \"lower\": 0.5, \"upper\": 1.5}}})");
  }
  job->problem_ = ReadEnsemble(*e, scenario, options, &job->threads_);
  top.CheckNoUnknownKeys();
  return job;
}

}  // namespace

Json EnsembleOutputSchema() { return SchemaOf(EnsembleOutputTable()); }

JobKind EnsembleJobKind() {
  return {"ensemble", "statistics of the stick time when inputs are random (MC, QMC)",
          ParseEnsemble};
}

}  // namespace stickslip::cli

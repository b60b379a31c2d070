#include "job_common.h"

#include <iomanip>
#include <sstream>

#include "csv.h"
#include "errors.h"
#include "json_libsim.h"

namespace stickslip::cli {

namespace {

std::string UnitOf(const std::string& name) {
  for (const ParameterRow& row : ParameterRows()) {
    if (row.name == name) return row.unit;
  }
  if (!name.empty() && (name[0] == 'a' || name[0] == 'b')) return "V";  // a1, b2 of a Fourier voltage
  return "";
}

}  // namespace

std::string AxisLabel(const std::string& name) {
  const std::string unit = UnitOf(name);
  return unit.empty() || unit == "1" ? name : name + " [" + unit + "]";
}

std::string DescribeFriction(const ModelParameters& m) {
  std::ostringstream os;
  if (m.friction_field.active()) {
    os << "friction field of " << m.friction_field.segments() << " segments";
  } else {
    os << "mu = " << FormatNumber(m.mu);
  }
  if (m.stribeck()) os << ", Stribeck v_s = " << FormatNumber(m.v_stribeck) << " m/s";
  if (m.c_v > 0.0) os << ", c_v = " << FormatNumber(m.c_v) << " N s/m";
  return os.str();
}

std::string DescribeVoltage(const VoltageProfile& v) {
  std::ostringstream os;
  switch (v.kind) {
    case VoltageKind::kConstant:
      os << "v = " << FormatNumber(v.v0) << " V";
      break;
    case VoltageKind::kSine:
      os << "v = " << FormatNumber(v.v0) << " + " << FormatNumber(v.v1) << " sin("
         << FormatNumber(v.omega_v) << " t) V";
      break;
    case VoltageKind::kFourier:
      os << "v = Fourier series, " << std::max(v.a.size(), v.b.size())
         << " harmonics of " << FormatNumber(v.omega_v) << " rad/s";
      break;
    case VoltageKind::kPiecewiseLinear:
      os << "v = piecewise linear, " << v.times.size() << " knots"
         << (v.periodic ? ", periodic" : "");
      break;
  }
  return os.str();
}

Json ResolvedBase(const std::string& kind, const std::string& description,
                  const Scenario& scenario, bool resolve_defaults,
                  const SimulatorOptions& options) {
  Json j = Json::object();
  j["job"] = kind;
  if (!description.empty()) j["description"] = description;
  WriteScenario(scenario, resolve_defaults, &j);
  j["solver"] = FieldsToJson(SolverTable(), options);
  return j;
}

FieldTable<JobLimits> LimitsTable() {
  using L = JobLimits;
  return {OmitDefault(Enforced(
              Number("wall_seconds", &L::wall_seconds, "s", Gt(0), "wall-clock time of the run"))),
          OmitDefault(Integer("max_steps", &L::max_steps, 1, 1000000000000000L,
                              "integrator steps of all the job's simulations together"))};
}

FieldTable<PlotOutput> PlotOutputTable() { return {Bool("plot", &PlotOutput::plot, "draw the plots")}; }

JobLimits ReadLimits(JsonObject& top) {
  JobLimits limits;
  ReadObjectFields(top, "limits", LimitsTable(), &limits);
  return limits;
}

BudgetWatch::BudgetWatch(const JobLimits& limits, const std::atomic<bool>* interrupt,
                         std::atomic<bool>* also_stop)
    : limits_(limits),
      interrupt_(interrupt),
      also_stop_(also_stop),
      start_(std::chrono::steady_clock::now()) {
  budget_.max_steps = limits_.max_steps;
  if (watching()) thread_ = std::thread([this] { Watch(); });
}

BudgetWatch::~BudgetWatch() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void BudgetWatch::Watch() {
  // Polled every 20 ms. The steps limit is enforced by the runs themselves
  // (RunBudget::max_steps: the run that passes it sets `stop`, overshooting
  // by at most 1024 steps per thread); the watcher passes that on to
  // `also_stop` and enforces the wall clock and the interrupt.
  std::unique_lock<std::mutex> lock(mutex_);
  while (!done_) {
    wake_.wait_for(lock, std::chrono::milliseconds(20));
    if (done_) break;
    const bool interrupted = interrupt_ != nullptr && interrupt_->load();
    const bool wall = limits_.wall_seconds > 0.0 && SecondsSince(start_) >= limits_.wall_seconds;
    const bool steps = budget_.stop.load();
    if (interrupted || wall || steps) {
      interrupted_ = interrupted;
      wall_reached_ = wall;
      exhausted_ = true;
      budget_.stop = true;
      if (also_stop_ != nullptr) *also_stop_ = true;
      break;
    }
  }
}

std::string BudgetWatch::Reason() const {
  if (interrupted_) return "interrupted";
  if (wall_reached_) {
    return "limits.wall_seconds = " + FormatNumber(limits_.wall_seconds) + " s reached";
  }
  return "limits.max_steps = " + std::to_string(limits_.max_steps) + " reached";
}

void BudgetWatch::ThrowIfExhausted(const std::string& where) const {
  if (exhausted()) throw RuntimeError("stopped: " + Reason() + " " + where + "; nothing written");
}

Journal::Identity JobBase::JournalIdentity(const std::string& section, const std::string& format,
                                           Json header, long items,
                                           const std::string& noun) const {
  Json j = Resolved(RunContext{});
  for (const char* key : {"description", "output", "limits"}) j.erase(key);
  j[section].erase("threads");
  j["format"] = format;
  return {format, Fingerprint(j.dump()), std::move(header), items, noun};
}

std::string FixedSeconds(double seconds, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << seconds << " s";
  return os.str();
}

std::string DumpJson(const Json& j) {
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace stickslip::cli

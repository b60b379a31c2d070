#include "recorder.h"

namespace stickslip {
namespace internal {
namespace {

double Direction(Mode mode) {
  return mode == Mode::kSlipPositive ? 1.0 : (mode == Mode::kSlipNegative ? -1.0 : 0.0);
}

}  // namespace

Event Recorder::MakeEvent(double t, EventKind kind, Mode from, Mode to, const double* y) const {
  Event ev;
  ev.t = t;
  ev.kind = kind;
  ev.from = from;
  ev.to = to;
  ev.alpha = y[kAlpha];
  ev.omega = y[kOmega];
  ev.c = y[kCurrent];
  return ev;
}

void Recorder::Start(double t, Mode mode, const double* y) {
  last_sigma_ = Direction(mode);
  episode_start_ = t;
  if (record_.events) result_->events.push_back(MakeEvent(t, EventKind::kStart, mode, mode, y));
}

void Recorder::Switch(double t, EventKind kind, Mode from, Mode to, const double* y) {
  if (kind == EventKind::kStickExit) CloseEpisode(t, y[kAlpha]);
  if (kind == EventKind::kStickOnset) episode_start_ = t;
  if (to != Mode::kStick) {
    const double sigma = Direction(to);
    if (last_sigma_ != 0.0 && sigma != last_sigma_) result_->reversal_times.push_back(t);
    last_sigma_ = sigma;
  }
  if (record_.events) result_->events.push_back(MakeEvent(t, kind, from, to, y));
  ++result_->num_events;
}

void Recorder::Sample(double t, const double* y, double v, Mode mode) {
  stickslip::Sample s;
  s.t = t;
  s.alpha = y[kAlpha];
  s.omega = y[kOmega];
  s.c = y[kCurrent];
  s.v = v;
  s.mode = mode;
  result_->trajectory.push_back(s);
}

void Recorder::Finish(double t, Mode mode, const double* y, const IntegratorStats& stats) {
  result_->t_end = t;
  if (mode == Mode::kStick) CloseEpisode(t, y[kAlpha]);
  result_->final_mode = mode;
  result_->final_alpha = y[kAlpha];
  result_->final_omega = y[kOmega];
  result_->final_c = y[kCurrent];
  result_->stats = stats;
}

void Recorder::CloseEpisode(double t, double alpha) {
  result_->stick_episodes.push_back(StickEpisode{episode_start_, t, alpha});
  result_->stick_time += t - episode_start_;
}

}  // namespace internal
}  // namespace stickslip

// Internal: the bookkeeping of a run into its SimulationResult: events,
// stick episodes, reversal times, trajectory samples, the final state and
// the integrators' statistics. Recording never changes the numbers of a run.
#ifndef STICKSLIP_SRC_RECORDER_H_
#define STICKSLIP_SRC_RECORDER_H_

#include "state.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace internal {

class Recorder {
 public:
  Recorder(const RecordOptions& record, SimulationResult* result)
      : record_(record), result_(result) {}

  // The run starts at (t, y) in `mode` (the kStart event).
  void Start(double t, Mode mode, const double* y);
  // A mode switch of `kind` at (t, y), y after the reset. Opens or closes a
  // stick episode, notes a change of slip direction and counts the event.
  void Switch(double t, EventKind kind, Mode from, Mode to, const double* y);
  // A trajectory sample; v = the voltage at t.
  void Sample(double t, const double* y, double v, Mode mode);
  // The run ends at (t, y) in `mode` (an open stick episode is closed).
  void Finish(double t, Mode mode, const double* y, const IntegratorStats& stats);

 private:
  Event MakeEvent(double t, EventKind kind, Mode from, Mode to, const double* y) const;
  void CloseEpisode(double t, double alpha);

  const RecordOptions& record_;
  SimulationResult* result_;
  double last_sigma_{0.0};     // direction of the last slip, 0 before any
  double episode_start_{0.0};  // start of the open stick episode
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_RECORDER_H_

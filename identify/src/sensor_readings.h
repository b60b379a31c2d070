// identify/src/sensor_readings.h — the readings the sensors of sensors.h
// (SensorModel) show of the rig's state: what a fit predicts and what
// synthesize records, in one place (defined in sensors.cc).
#ifndef STICKSLIP_IDENTIFY_SRC_SENSOR_READINGS_H_
#define STICKSLIP_IDENTIFY_SRC_SENSOR_READINGS_H_

#include "stickslip/identify/sensors.h"

namespace stickslip::identify::internal {

// The readings the sensors show of a state (SensorModel): gain c + offset,
// alpha + offset + bias (bias -q/2 for a floor encoder, else 0).
double SensedCurrent(const SensorModel& m, double c);
double SensedAngle(const SensorModel& m, double alpha);
// What the angle sensor records (synthesize.h): Q(alpha + offset + noise),
// Q the encoder (q floor(x / q) or q round(x / q)) or the identity without
// one; `noise` is the Gaussian part before the encoder [rad]. SensedAngle
// is its mean over a count, which the fit predicts.
double RecordedAngle(const SensorModel& m, double alpha, double noise);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_SENSOR_READINGS_H_

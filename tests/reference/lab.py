"""Lab effects: a recording, as a real rig's logger writes it, from a clean trajectory.

A recording has N samples i = 0..N-1 at the logger's nominal sample times
t_i = t_start + i / rate (rig time: the clock of the simulation, 0 at the rig's
initial state; t_start > 0 is a record that begins mid-motion). Its columns are

    t        time_origin + i / rate            (time_origin: the logger's clock at the first sample)
    current  gain c(t_i - delay) + offset + sigma_c n_i (+ spike_i)
    angle    encoder: q floor((alpha(t_i - delay) + offset) / q), q = 2 pi / counts_per_rev
             (quantizer "round": q round(...)); otherwise alpha(t_i - delay) + offset + sigma_a n_i
    voltage  v(t_i) + sigma_v n_i                  (the rig is driven by the clean v)

The sensed channels lag the voltage column by `delay`: they are the rig's state
at t_i - delay, which the caller passes in (make_corpus simulates at exactly
those times; nothing here interpolates). Rig times before 0 show the initial
state: the rig is held there until the record's motion begins.

Noise: numpy's PCG64 bit generator seeded by SeedSequence([seed, crc32(name)]),
so that two recordings with the same seed number get different noise; each
uniform double is the generator's 53-bit `random()`, and each normal is
Box-Muller's cos branch sqrt(-2 ln(1 - u1)) cos(2 pi u2), evaluated with the
scalar libm (math.log, math.cos) so the numbers do not depend on numpy's SIMD
dispatch. Draw order: current noise (N normals, if sigma_current > 0), angle
noise (N normals, if sigma_angle > 0), voltage noise (N normals, if
sigma_voltage > 0), spikes (if spike_rate > 0: N uniforms for where, N for
the size, N for the sign).
"""

import math
import zlib
from dataclasses import asdict, dataclass

import numpy as np


@dataclass
class Effects:
    """What the sensors and the logger do to a clean trajectory.

    counts_per_rev  encoder counts per revolution (0: no encoder, Gaussian angle noise)
    quantizer       "floor" (what counters do) or "round"
    angle_offset    added to the angle before quantisation [rad]
    sigma_angle     Gaussian angle noise sd [rad] (added before quantisation if an encoder)
    current_gain    sensor gain [1]
    current_offset  sensor offset [A]
    sigma_current   Gaussian current noise sd [A]
    spike_rate      probability that a sample carries a spike [1]
    spike_min, spike_max  spike size, uniform in [min, max] [A], random sign
    delay           sensed channels behind the voltage column [s], >= 0
    time_origin     time column at the first sample [s]
    sigma_voltage   Gaussian noise sd on the recorded voltage column [V]
    """
    counts_per_rev: int = 0
    quantizer: str = "floor"
    angle_offset: float = 0.0
    sigma_angle: float = 0.0
    current_gain: float = 1.0
    current_offset: float = 0.0
    sigma_current: float = 0.0
    spike_rate: float = 0.0
    spike_min: float = 0.5
    spike_max: float = 2.0
    delay: float = 0.0
    time_origin: float = 0.0
    sigma_voltage: float = 0.0

    def validate(self):
        if self.counts_per_rev < 0 or self.quantizer not in ("floor", "round"):
            raise ValueError(f"encoder: counts_per_rev = {self.counts_per_rev}, "
                             f"quantizer = {self.quantizer!r}")
        for name in ("sigma_angle", "sigma_current", "sigma_voltage", "delay", "spike_rate"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} = {getattr(self, name)}: must be >= 0")
        if not 0 <= self.spike_min <= self.spike_max:
            raise ValueError(f"spikes: need 0 <= spike_min <= spike_max")

    def to_dict(self):
        return asdict(self)


class Noise:
    """Uniform and normal draws of one recording (see the module comment)."""

    def __init__(self, seed, name):
        ss = np.random.SeedSequence([int(seed), zlib.crc32(name.encode())])
        self.gen = np.random.Generator(np.random.PCG64(ss))

    def uniform(self, n):
        return self.gen.random(n)

    def normal(self, n):
        u1, u2 = self.gen.random(n).tolist(), self.gen.random(n).tolist()
        return np.array([math.sqrt(-2.0 * math.log(1.0 - a)) * math.cos(2.0 * math.pi * b)
                         for a, b in zip(u1, u2)])


def quantize(angle, counts_per_rev, quantizer):
    """Encoder reading of `angle` [rad]: q floor(angle / q) or q round(angle / q)."""
    q = 2.0 * math.pi / counts_per_rev
    op = np.floor if quantizer == "floor" else np.round
    return q * op(np.asarray(angle) / q)


def record(t_rel, alpha_sensed, c_sensed, v_clean, effects, seed, name):
    """The recorded columns, and the truth of what was added.

    t_rel         i / rate: logger time since the first sample [s]
    alpha_sensed  rig angle at t_i - delay [rad]
    c_sensed      rig current at t_i - delay [A]
    v_clean       v(t_i) [V]
    seed, name    the noise stream (Noise)
    Returns (columns: dict t, current, angle, voltage of arrays; added: dict
    with the spike indices and sizes).
    """
    effects.validate()
    t_rel = np.asarray(t_rel, float)
    n = len(t_rel)
    noise = Noise(seed, name)
    current = effects.current_gain * np.asarray(c_sensed, float) + effects.current_offset
    if effects.sigma_current > 0:
        current = current + effects.sigma_current * noise.normal(n)
    angle = np.asarray(alpha_sensed, float) + effects.angle_offset
    if effects.sigma_angle > 0:
        angle = angle + effects.sigma_angle * noise.normal(n)
    if effects.counts_per_rev > 0:
        angle = quantize(angle, effects.counts_per_rev, effects.quantizer)
    voltage = np.asarray(v_clean, float)
    if effects.sigma_voltage > 0:
        voltage = voltage + effects.sigma_voltage * noise.normal(n)
    spikes = {"index": [], "size": []}
    if effects.spike_rate > 0:
        where = noise.uniform(n) < effects.spike_rate
        size = effects.spike_min + (effects.spike_max - effects.spike_min) * noise.uniform(n)
        sign = np.where(noise.uniform(n) < 0.5, -1.0, 1.0)
        current = current + np.where(where, sign * size, 0.0)
        idx = np.nonzero(where)[0]
        spikes = {"index": idx.tolist(), "size": (sign * size)[idx].tolist()}
    columns = {"t": effects.time_origin + t_rel, "current": current,
               "angle": angle, "voltage": voltage}
    return columns, {"spikes": spikes}


def write_csv(path, columns, names=("t", "current", "angle", "voltage")):
    """CSV in the trace format stickslip reads (cli/SCHEMA.md, identify): a
    header row, shortest round-trip decimal numbers."""
    cols = [np.asarray(columns[k], float).tolist() for k in names]
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in zip(*cols):
            f.write(",".join(repr(x) for x in row) + "\n")

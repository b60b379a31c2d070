"""Parameters, friction laws and supply voltages of the reference rig model.

This module holds the plain descriptions the hybrid loop in rig.py integrates;
it has no integrator in it. Units are SI throughout.

Model (tests/reference/README.md, "The model"): state (alpha [rad], omega
[rad/s], c [A]); s = sin(alpha), co = cos(alpha); cart position x = d co [m],
cart speed xdot = -d s omega [m/s]; J(alpha) = j_m + m d^2 s^2 [kg m^2].

    l c'      = v(t) - r c - k_e omega                                 (always)
    J omega'  = k_e c - b_m omega - m d^2 s co omega^2
                - mu_k(x, |xdot|) m g d |s| sgn(omega) - c_v d^2 s^2 omega   (slip)
    omega = 0, alpha frozen, l c' = v(t) - r c                          (stick)

Stick is held while |k_e c| <= mu_s(x) m g d |s| (see Friction.holding).
"""

import bisect
import math
from dataclasses import dataclass, field
from typing import Sequence, Tuple

import numpy as np


@dataclass
class Params:
    """Rig constants (the paper's Table 1 values are the defaults).

    l     armature inductance [H], > 0
    r     armature resistance [Ohm], > 0
    k_e   EMF / torque constant [V s/rad = N m/A], > 0
    j_m   motor + disk inertia [kg m^2], > 0
    b_m   viscous damping of the transmission [N m s/rad], >= 0
    m     cart mass [kg], >= 0
    d     pin eccentricity [m], >= 0
    g     gravity [m/s^2], >= 0
    c_v   viscous cart-rail friction [N s/m], >= 0 (force -c_v xdot on the
          cart; torque c_v d^2 s^2 omega on the motor). Default 0.
    """
    l: float = 1.880e-4
    r: float = 0.307
    k_e: float = 5.330e-2
    j_m: float = 1.210e-4
    b_m: float = 1.545e-4
    m: float = 5.0
    d: float = 0.01
    g: float = 9.81
    c_v: float = 0.0

    def validate(self):
        for name in ("l", "r", "k_e", "j_m"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} = {getattr(self, name)}: must be > 0")
        for name in ("b_m", "m", "d", "g", "c_v"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} = {getattr(self, name)}: must be >= 0")


def _per_segment(values, n, name):
    if isinstance(values, (int, float)):
        return [float(values)] * n
    values = [float(v) for v in values]
    if len(values) != n:
        raise ValueError(f"{name}: {len(values)} values for {n} segments")
    return values


class Friction:
    """Cart-rail dry friction: kinetic coefficient mu_k (acts in slip) and
    static coefficient mu_s (holds stick).

    mu                kinetic coefficient [1], >= 0: a number, or one value per
                      segment of x when breakpoints are given
    mu_s              static coefficient [1], >= 0; default = mu (per segment)
    breakpoints       increasing cart positions x_1 < ... < x_n [m]: segment j
                      (0..n) is x_j <= x < x_{j+1}, i.e. a position exactly on
                      a breakpoint belongs to the segment above it
    stribeck_velocity v_s [m/s] > 0 or None (no Stribeck effect). With it, in
                      slip mu_k = mu + (mu_s - mu) exp(-(|xdot| / v_s)^delta)
    stribeck_exponent delta [1] > 0, default 2
    """

    def __init__(self, mu=1.0, mu_s=None, breakpoints=(), stribeck_velocity=None,
                 stribeck_exponent=2.0):
        self.breakpoints = [float(b) for b in breakpoints]
        if any(b <= a for a, b in zip(self.breakpoints, self.breakpoints[1:])):
            raise ValueError(f"breakpoints = {self.breakpoints}: must be strictly increasing")
        n = len(self.breakpoints) + 1
        self.mu = _per_segment(mu, n, "mu")
        self.mu_s = list(self.mu) if mu_s is None else _per_segment(mu_s, n, "mu_s")
        if min(self.mu) < 0 or min(self.mu_s) < 0:
            raise ValueError(f"mu = {self.mu}, mu_s = {self.mu_s}: must be >= 0")
        self.stribeck_velocity = None if stribeck_velocity is None else float(stribeck_velocity)
        self.stribeck_exponent = float(stribeck_exponent)
        if self.stribeck_velocity is not None and not self.stribeck_velocity > 0:
            raise ValueError(f"stribeck_velocity = {stribeck_velocity}: must be > 0")
        if not self.stribeck_exponent > 0:
            raise ValueError(f"stribeck_exponent = {stribeck_exponent}: must be > 0")

    def segment(self, x):
        """Segment index of cart position x [m] (x on a breakpoint: the upper one)."""
        return bisect.bisect_right(self.breakpoints, x)

    def kinetic(self, seg, speed):
        """mu_k in segment seg at cart speed |xdot| = speed [m/s]."""
        mu = self.mu[seg]
        if self.stribeck_velocity is None:
            return mu
        return mu + (self.mu_s[seg] - mu) * math.exp(
            -(speed / self.stribeck_velocity) ** self.stribeck_exponent)

    def holding(self, seg):
        """Coefficient of the holding capacity F = holding m g d |sin alpha|.

        The larger of mu_s and mu_k(|xdot| = 0): with mu_s >= mu_k(0) (the
        usual case, and always so with Stribeck, where mu_k(0) = mu_s) it is
        mu_s. With mu_s < mu_k(0) a torque between the two capacities would
        start a slip whose own friction stops it at once on either side;
        Filippov's convex combination then slides along omega = 0, i.e.
        sticks, which is what the larger capacity gives.
        """
        return max(self.mu_s[seg], self.kinetic(seg, 0.0))

    def to_dict(self):
        out = {"mu": self.mu if self.breakpoints else self.mu[0],
               "mu_s": self.mu_s if self.breakpoints else self.mu_s[0]}
        if self.breakpoints:
            out["breakpoints"] = self.breakpoints
        if self.stribeck_velocity is not None:
            out["stribeck_velocity"] = self.stribeck_velocity
            out["stribeck_exponent"] = self.stribeck_exponent
        return out


# ---------------------------------------------------------------- voltages

class Voltage:
    """Supply voltage v(t) [V]; kinks(t0, t1) lists the times in (t0, t1) at
    which v is not smooth (the integrator stops there)."""

    def __call__(self, t):
        raise NotImplementedError

    def kinks(self, t0, t1):
        return []

    def to_dict(self):
        raise NotImplementedError


@dataclass
class Constant(Voltage):
    v0: float = 4.0

    def __call__(self, t):
        return self.v0

    def to_dict(self):
        return {"type": "constant", "v0": self.v0}


@dataclass
class Sine(Voltage):
    """v = v0 + v1 sin(omega_v t) [V, V, rad/s]: the paper's 4 + 4 sin 30 t."""
    v0: float = 4.0
    v1: float = 4.0
    omega_v: float = 30.0

    def __call__(self, t):
        return self.v0 + self.v1 * math.sin(self.omega_v * t)

    def to_dict(self):
        return {"type": "sine", "v0": self.v0, "v1": self.v1, "omega_v": self.omega_v}

    def shifted(self, t_shift):
        """The same signal in a clock that reads t' = t - t_shift: a Fourier series."""
        ph = self.omega_v * t_shift
        return Fourier(self.v0, self.omega_v, [self.v1 * math.sin(ph)], [self.v1 * math.cos(ph)])


@dataclass
class Fourier(Voltage):
    """v = v0 + sum_k a_k cos(k omega_v t) + b_k sin(k omega_v t), k = 1..K."""
    v0: float = 4.0
    omega_v: float = 30.0
    a: Sequence[float] = field(default_factory=list)
    b: Sequence[float] = field(default_factory=list)

    def __call__(self, t):
        v = self.v0
        for k, ak in enumerate(self.a, start=1):
            v += ak * math.cos(k * self.omega_v * t)
        for k, bk in enumerate(self.b, start=1):
            v += bk * math.sin(k * self.omega_v * t)
        return v

    def to_dict(self):
        return {"type": "fourier", "v0": self.v0, "omega_v": self.omega_v,
                "a": list(self.a), "b": list(self.b)}


class PiecewiseLinear(Voltage):
    """Linear interpolation through knots (times strictly increasing), held
    constant outside them, or repeated with period times[-1] - times[0]."""

    def __init__(self, times, values, periodic=False):
        self.times = [float(t) for t in times]
        self.values = [float(v) for v in values]
        self.periodic = bool(periodic)
        if len(self.times) < 2 or len(self.times) != len(self.values):
            raise ValueError("piecewise_linear: need >= 2 knots and as many values as times")
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError("piecewise_linear: times must be strictly increasing")
        self.period = self.times[-1] - self.times[0]

    def _reduce(self, t):
        if self.periodic:
            return self.times[0] + (t - self.times[0]) % self.period
        return t

    def __call__(self, t):
        return float(np.interp(self._reduce(t), self.times, self.values))

    def kinks(self, t0, t1):
        if not self.periodic:
            return [t for t in self.times if t0 < t < t1]
        out = []
        n = math.floor((t0 - self.times[0]) / self.period) - 1
        while True:
            base = self.times[0] + n * self.period
            if base > t1:
                break
            out.extend(base + (tk - self.times[0]) for tk in self.times[:-1])
            n += 1
        return sorted(t for t in out if t0 < t < t1)

    def to_dict(self):
        return {"type": "piecewise_linear", "times": self.times, "values": self.values,
                "periodic": self.periodic}


def voltage_from_dict(obj):
    """Voltage from a stickslip-schema `voltage` object (cli/SCHEMA.md)."""
    kind = obj.get("type")
    if kind == "constant":
        return Constant(obj.get("v0", 4.0))
    if kind == "sine":
        return Sine(obj.get("v0", 4.0), obj.get("v1", 4.0), obj.get("omega_v", 30.0))
    if kind == "fourier":
        return Fourier(obj.get("v0", 4.0), obj.get("omega_v", 30.0), obj.get("a", []), obj.get("b", []))
    if kind == "piecewise_linear":
        return PiecewiseLinear(obj["times"], obj["values"], obj.get("periodic", False))
    raise ValueError(f'voltage.type = {kind!r}: must be "constant", "sine", "fourier" or "piecewise_linear"')


def paper_initial_state(voltage, params) -> Tuple[float, float, float]:
    """(alpha0, omega0, c0) = (pi/2, 0, v(0)/r): the paper's rest state."""
    return (math.pi / 2, 0.0, voltage(0.0) / params.r)

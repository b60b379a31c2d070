#!/usr/bin/env python3
"""Reference hybrid (stick/slip) simulator of the motor - scotch-yoke - cart rig.

An implementation independent of libsim, written from the model statement
(rig_model.py, README.md "The model"). Use as a module:

    import rig, rig_model as rm
    res = rig.simulate(rm.Params(), rm.Friction(1.5), rm.Sine(), t_end=5.0,
                       sample_times=np.arange(5001) / 1000)

or as a command, on a stickslip-style simulate job (README.md, "Command"):

    python3 rig.py JOB.json --out DIR

How it integrates (README.md, "Integration"):
- Each mode arc is integrated by scipy.integrate.DOP853 (the stepper behind
  solve_ivp(method="DOP853")), driven step by step here, rtol 1e-11 and atol
  1e-12 by default. solve_ivp's own `events` are not used because they only
  compare guard signs at step ends and take a guard that is 0 at an arc's
  start (omega = 0 at every slip start) as a root at the start; the loop below
  locates guards with the same brentq-on-dense-output root finding, but scans
  16 points of every step and examines local maxima of each guard.
- The angle is carried as alpha = k pi + theta with an integer k and theta in
  [0, pi], and slip is split at every dead centre (theta = 0 or pi, where
  |sin alpha| has its kink): inside an arc |sin alpha| = sin theta is smooth and
  the relative tolerance applies to a bounded angle.
- Friction breakpoints x_b = d cos alpha are constants theta_b inside a
  half-turn; slip is split there too, so the vector field is smooth in every arc.
- Stick arcs integrate l c' = v - r c with the same stepper (the tests compare
  them with the closed form). Every guard is linear in the state.
"""

import bisect
import math
import sys

import numpy as np
from scipy.integrate import DOP853
from scipy.optimize import brentq, minimize_scalar

import rig_model as rm

SLIP_PLUS, STICK, SLIP_MINUS = 1, 0, -1
MODE_NAMES = {SLIP_PLUS: "slip+", STICK: "stick", SLIP_MINUS: "slip-"}
_SCAN = np.linspace(0.0, 1.0, 17)          # guard samples per step
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)   # energy quadrature per step
_EPS4 = 4 * np.finfo(float).eps             # root tolerance in t, as solve_ivp's events


class Result:
    """What simulate() returns.

    events         mode decisions, each a dict t, kind, from, to, alpha, omega, c;
                   kind is start, stick_onset, stick_exit, reversal or
                   same_direction_restart (the names of stickslip's events.csv)
    crossings      (t, kind) of the arc splits that are not mode changes:
                   "dead_centre" and "breakpoint"
    stick_episodes list of (start, end, alpha*) [s, s, rad]
    stick_time     sum of the episodes' durations in [0, t_end] [s]
    samples        dict of arrays t, alpha, omega, c, v, mode (1 slip+, 0 stick,
                   -1 slip-) at the requested sample times
    energy         dict of integrals over [0, t_end] [J] (if asked): input,
                   resistive, damping, coulomb, viscous_cart, delta_kinetic,
                   delta_magnetic, residual
    final          dict t, mode, alpha, omega, c
    steps, rhs_evaluations
    """

    def __init__(self):
        self.events, self.crossings, self.stick_episodes = [], [], []
        self.stick_time = 0.0
        self.samples = None
        self.energy = None
        self.final = None
        self.steps = 0
        self.rhs_evaluations = 0


class _Guard:
    """Triggers when sign * (y[idx] - value) rises to 0 from below."""

    def __init__(self, name, idx, sign, value):
        self.name, self.idx, self.sign, self.value = name, idx, sign, value

    def of(self, y):
        return self.sign * (y[self.idx] - self.value)


class _Simulation:
    def __init__(self, params, friction, voltage, t_end, rtol, atol, sample_times,
                 energy, max_events, max_steps):
        params.validate()
        self.p, self.fr, self.v = params, friction, voltage
        self.t_end, self.rtol, self.atol = float(t_end), rtol, atol
        self.max_events, self.max_steps = max_events, max_steps
        self.res = Result()
        self.samples_t = np.asarray([] if sample_times is None else sample_times, float)
        if np.any(np.diff(self.samples_t) < 0):
            raise ValueError("sample_times must be sorted")
        self.sample_out = np.zeros((len(self.samples_t), 4))   # alpha, omega, c, mode
        self.next_sample = 0
        self.energy = np.zeros(5) if energy else None
        self.stops = sorted(set(voltage.kinks(0.0, self.t_end)) | {self.t_end})
        self.mgd = params.m * params.g * params.d
        # theta of each friction breakpoint inside a half turn, for k even / odd.
        self.knots = {}
        for parity in (0, 1):
            th = []
            if params.d > 0:
                for xb in friction.breakpoints:
                    u = (-1) ** parity * xb / params.d
                    if -1.0 < u < 1.0:
                        th.append(math.acos(u))
            self.knots[parity] = [0.0] + sorted(th) + [math.pi]
        self.last_h = None          # first step of the next arc (None: DOP853 chooses)
        self.last_arc_start, self.zero_length_arcs = None, 0

    # ------------------------------------------------------------ geometry
    def alpha(self, k, theta):
        return k * math.pi + theta

    def x(self, k, theta):
        return (-1) ** (k % 2) * self.p.d * math.cos(theta)

    def capacity(self, seg, theta):
        """Holding capacity F = holding coefficient * m g d |sin alpha| [N m]."""
        return self.fr.holding(seg) * self.mgd * abs(math.sin(theta))

    # ------------------------------------------------------- vector fields
    def slip_rhs(self, sigma, seg):
        p, fr, v = self.p, self.fr, self.v
        md2, mgd, cvd2 = p.m * p.d ** 2, self.mgd, p.c_v * p.d ** 2
        const_mu = fr.stribeck_velocity is None
        mu_const = fr.mu[seg]

        def rhs(t, y):
            th, w, c = y
            s, co = math.sin(th), math.cos(th)      # s = |sin alpha| in this arc
            mu = mu_const if const_mu else fr.kinetic(seg, p.d * abs(s * w))
            wdot = (p.k_e * c - p.b_m * w - md2 * s * co * w * w
                    - mu * mgd * s * sigma - cvd2 * s * s * w) / (p.j_m + md2 * s * s)
            return np.array([w, wdot, (v(t) - p.r * c - p.k_e * w) / p.l])
        return rhs

    def stick_rhs(self):
        p, v = self.p, self.v

        def rhs(t, y):
            return np.array([(v(t) - p.r * y[0]) / p.l])
        return rhs

    # ------------------------------------------------------------- output
    def emit(self, dense, t_a, t_b, mode, k, theta_star, seg):
        """Samples in (t_a, t_b] and energy integrals over [t_a, t_b] of one arc."""
        ts = self.samples_t
        j0 = self.next_sample
        j1 = np.searchsorted(ts, t_b, side="right")
        if j1 > j0:
            y = np.atleast_2d(dense(ts[j0:j1]).T)
            out = self.sample_out[j0:j1]
            if mode == STICK:
                out[:, 0] = self.alpha(k, theta_star)
                out[:, 1] = 0.0
                out[:, 2] = y[:, 0]
            else:
                out[:, 0] = k * math.pi + y[:, 0]
                out[:, 1] = y[:, 1]
                out[:, 2] = y[:, 2]
            out[:, 3] = mode
            self.next_sample = j1
        if self.energy is not None and t_b > t_a:
            self.accumulate_energy(dense, t_a, t_b, mode, seg)

    def accumulate_energy(self, dense, t_a, t_b, mode, seg):
        p = self.p
        tq = 0.5 * (t_b - t_a) * _GL_X + 0.5 * (t_a + t_b)
        wq = 0.5 * (t_b - t_a) * _GL_W
        y = dense(tq)
        vq = np.array([self.v(t) for t in tq])
        c = y[-1]
        self.energy[0] += wq @ (vq * c)
        self.energy[1] += wq @ (p.r * c * c)
        if mode != STICK:
            s, w = np.sin(y[0]), y[1]
            mu = np.array([self.fr.kinetic(seg, p.d * abs(si * wi)) for si, wi in zip(s, w)])
            self.energy[2] += wq @ (p.b_m * w * w)
            self.energy[3] += wq @ (mu * self.mgd * s * np.abs(w))
            self.energy[4] += wq @ (p.c_v * (p.d * s * w) ** 2)

    # ------------------------------------------------------ one mode arc
    def run_arc(self, rhs, t0, y0, guards, mode, k, theta_star, seg):
        """Integrate from (t0, y0) to the first guard root or the next stop.

        Returns (t, y, guard name or None).
        """
        t_stop = next(s for s in self.stops if s > t0)
        h0 = None if self.last_h is None else min(self.last_h, t_stop - t0)
        solver = DOP853(rhs, t0, np.array(y0, float), t_stop, rtol=self.rtol,
                        atol=self.atol, first_step=h0)
        first = True
        if t0 == self.last_arc_start:
            self.zero_length_arcs += 1
            if self.zero_length_arcs > 20:
                raise RuntimeError(f"no progress at t = {t0}: repeated zero-length arcs")
        else:
            self.zero_length_arcs = 0
        self.last_arc_start = t0
        try:
            while True:
                f_old = solver.f
                solver.step()
                if solver.status == "failed":
                    raise RuntimeError(f"DOP853 failed at t = {solver.t}")
                self.res.steps += 1
                if self.res.steps > self.max_steps:
                    raise RuntimeError(f"more than {self.max_steps} steps")
                t_old, t_new = solver.t_old, solver.t
                dense = solver.dense_output()
                hit = self.find_root(dense, guards, t_old, t_new, first, f_old, solver.f)
                first = False
                if hit is not None:
                    t_e, g = hit
                    y_e = dense(t_e)
                    y_e[g.idx] = g.value           # the guard holds exactly
                    self.emit(dense, t_old, t_e, mode, k, theta_star, seg)
                    return t_e, y_e, g.name
                self.emit(dense, t_old, t_new, mode, k, theta_star, seg)
                self.last_h = getattr(solver, "h_abs", solver.step_size)
                if solver.status == "finished":
                    return t_new, solver.y.copy(), None
        finally:
            self.res.rhs_evaluations += solver.nfev

    def find_root(self, dense, guards, t_old, t_new, first, f_old, f_new):
        """Earliest guard root in [t_old, t_new], as (t, guard), or None."""
        ts = t_old + (t_new - t_old) * _SCAN
        ys = dense(ts)
        best = None
        for g in guards:
            hs = g.sign * (ys[g.idx] - g.value)
            zero_start = first and hs[0] >= 0.0
            if zero_start:
                # A guard that is 0 at the arc's start (omega at a slip start,
                # |k_e c| = F at a stick onset) takes its sign just after it.
                # Its first sub-interval is not searched for a root pair.
                if hs[1] > 0.0:                     # active at once: zero-length arc
                    return t_old, g
                hs[0] = -math.inf
            bracket = self.bracket(g, dense, ts, hs, g.sign * f_old[g.idx],
                                   g.sign * f_new[g.idx], 2 if zero_start else 0)
            if bracket is None:
                continue
            a, b = bracket
            if best is not None and a >= best[0]:
                continue
            fun = lambda t, g=g: g.of(dense(t))
            t_root = b if fun(b) == 0.0 else brentq(fun, a, b, xtol=_EPS4 * abs(b), rtol=_EPS4)
            if best is None or t_root < best[0]:
                best = (t_root, g)
        return best

    @staticmethod
    def bracket(g, dense, ts, hs, dh_old, dh_new, skip):
        """[a, b] with h(a) < 0 <= h(b) for the first root of guard g, or None.

        A sign change between the 17 samples brackets a root. Where the samples
        have a local maximum (also one at either end, from the derivative there)
        that could reach 0, the maximum is located and, if >= 0, brackets a root
        pair that the samples stepped over. The first `skip` samples are not
        examined for a maximum.
        """
        pos = np.nonzero(hs >= 0.0)[0]
        first_pos = pos[0] if len(pos) else len(hs)
        n = len(hs)
        for j in range(0, min(first_pos, n - 1) + 1):
            if j == first_pos:
                return ts[j - 1], ts[j]
            lo, hi = None, None
            if j < skip:
                continue
            if 0 < j < n - 1 and hs[j] >= hs[j - 1] and hs[j] >= hs[j + 1]:
                rise = max(hs[j] - hs[j - 1], hs[j] - hs[j + 1])
                lo, hi = ts[j - 1], ts[j + 1]
            elif j == 0 and dh_old > 0 and hs[1] <= hs[0]:
                rise, lo, hi = abs(hs[1] - hs[0]) + dh_old * (ts[1] - ts[0]), ts[0], ts[1]
            elif j == n - 2 and dh_new < 0 and hs[n - 1] >= hs[n - 2]:
                rise, lo, hi = abs(hs[n - 1] - hs[n - 2]) - dh_new * (ts[1] - ts[0]), ts[n - 2], ts[n - 1]
            if lo is None or hs[j] + 2.0 * rise < 0.0:
                continue
            m = minimize_scalar(lambda t: -g.of(dense(t)), bounds=(lo, hi), method="bounded",
                                options={"xatol": 1e-15 * max(1.0, abs(hi))})
            if -m.fun >= 0.0:
                return lo, m.x
        return None

    # ------------------------------------------------------------- events
    def event(self, t, kind, frm, to, k, theta, w, c):
        self.res.events.append({"t": t, "kind": kind, "from": MODE_NAMES.get(frm, "none"),
                                "to": MODE_NAMES[to], "alpha": self.alpha(k, theta),
                                "omega": w, "c": c})
        if len(self.res.events) > self.max_events:
            raise RuntimeError(f"more than {self.max_events} events")

    def decide(self, seg, theta, c):
        """Mode at omega = 0: stick if |k_e c| <= F (capacity), else slip sgn(k_e c)."""
        T = self.p.k_e * c
        if abs(T) <= self.capacity(seg, theta):
            return STICK
        return SLIP_PLUS if T > 0 else SLIP_MINUS

    def run(self, alpha0, omega0, c0):
        k = math.floor(alpha0 / math.pi)
        theta = alpha0 - k * math.pi
        w, c, t = float(omega0), float(c0), 0.0
        seg = self.fr.segment(self.x(k, theta))
        if w != 0.0:
            mode = SLIP_PLUS if w > 0 else SLIP_MINUS
        else:
            mode = self.decide(seg, theta, c)
        self.event(0.0, "start", None, mode, k, theta, w, c)
        self.emit_initial(k, theta, w, c, mode)
        stick_start = 0.0
        e_start = self.stored_energy(theta, w, c)
        while t < self.t_end:
            if mode == STICK:
                t, c, exit_ = self.stick_arc(t, c, k, theta, seg)
                if not exit_:
                    continue
                mode = SLIP_PLUS if c > 0 else SLIP_MINUS
                self.res.stick_episodes.append((stick_start, t, self.alpha(k, theta)))
                self.event(t, "stick_exit", STICK, mode, k, theta, 0.0, c)
                continue
            t, k, theta, w, c, seg, stopped = self.slip_arc(t, k, theta, w, c, mode)
            if not stopped:
                continue
            new = self.decide(seg, theta, c)
            kind = ("stick_onset" if new == STICK else
                    "reversal" if new != mode else "same_direction_restart")
            self.event(t, kind, mode, new, k, theta, 0.0, c)
            if new == STICK:
                stick_start = t
            mode = new
        if mode == STICK:
            self.res.stick_episodes.append((stick_start, self.t_end, self.alpha(k, theta)))
        self.res.stick_time = sum(b - a for a, b, _ in self.res.stick_episodes)
        self.res.final = {"t": t, "mode": MODE_NAMES[mode], "alpha": self.alpha(k, theta),
                          "omega": w if mode != STICK else 0.0, "c": c}
        if self.energy is not None:
            self.finish_energy(e_start, self.stored_energy(theta, w if mode != STICK else 0.0, c))
        self.finish_samples()
        return self.res

    def stick_arc(self, t, c, k, theta, seg):
        F = self.capacity(seg, theta)
        ke = self.p.k_e
        self.last_h = None
        guards = [_Guard("upper", 0, 1.0, F / ke), _Guard("lower", 0, -1.0, -F / ke)]
        t, y, name = self.run_arc(self.stick_rhs(), t, [c], guards, STICK, k, theta, seg)
        return t, float(y[0]), name is not None

    def slip_arc(self, t, k, theta, w, c, mode):
        """One slip arc of direction sigma = mode; splits at dead centres and
        breakpoints internally. Returns the state at omega = 0 or at a stop."""
        sigma = float(mode)
        self.last_h = None
        while True:
            if sigma > 0 and theta >= math.pi:
                k, theta = k + 1, 0.0
            elif sigma < 0 and theta <= 0.0:
                k, theta = k - 1, math.pi
            knots = self.knots[k % 2]
            p = (bisect.bisect_right(knots, theta) if sigma > 0 else bisect.bisect_left(knots, theta)) - 1
            p = min(max(p, 0), len(knots) - 2)
            seg = self.fr.segment(self.x(k, 0.5 * (knots[p] + knots[p + 1])))
            guards = [_Guard("omega", 1, -sigma, 0.0),
                      _Guard("knot", 0, 1.0, knots[p + 1]) if sigma > 0 else
                      _Guard("knot", 0, -1.0, knots[p])]
            t, y, name = self.run_arc(self.slip_rhs(sigma, seg), t, [theta, w, c], guards,
                                      mode, k, None, seg)
            theta, w, c = float(y[0]), float(y[1]), float(y[2])
            if name == "omega":
                return t, k, theta, 0.0, c, seg, True
            if name is None:
                return t, k, theta, w, c, seg, False
            at_end = theta in (0.0, math.pi)
            self.res.crossings.append((t, "dead_centre" if at_end else "breakpoint"))

    # ------------------------------------------------------- bookkeeping
    def emit_initial(self, k, theta, w, c, mode):
        if len(self.samples_t) and self.samples_t[0] <= 0.0:
            j1 = np.searchsorted(self.samples_t, 0.0, side="right")
            self.sample_out[:j1] = [self.alpha(k, theta), w, c, mode]
            self.next_sample = j1

    def stored_energy(self, theta, w, c):
        p = self.p
        J = p.j_m + p.m * p.d ** 2 * math.sin(theta) ** 2
        return 0.5 * J * w * w, 0.5 * p.l * c * c

    def finish_energy(self, e0, e1):
        e = self.energy
        out = {"input": e[0], "resistive": e[1], "damping": e[2], "coulomb": e[3],
               "viscous_cart": e[4], "delta_kinetic": e1[0] - e0[0],
               "delta_magnetic": e1[1] - e0[1]}
        out["residual"] = out["input"] - sum(v for kk, v in out.items() if kk != "input")
        self.res.energy = out

    def finish_samples(self):
        if self.next_sample != len(self.samples_t):
            raise ValueError(f"sample times beyond t_end = {self.t_end}")
        s = self.sample_out
        self.res.samples = {"t": self.samples_t, "alpha": s[:, 0], "omega": s[:, 1],
                            "c": s[:, 2], "v": np.array([self.v(t) for t in self.samples_t]),
                            "mode": s[:, 3].astype(int)}


def simulate(params, friction, voltage, t_end, alpha0=math.pi / 2, omega0=0.0, c0=None,
             sample_times=None, rtol=1e-11, atol=1e-12, energy=False,
             max_events=1_000_000, max_steps=20_000_000):
    """Simulate the rig over [0, t_end] [s] from (alpha0 [rad], omega0 [rad/s],
    c0 [A]; default v(0)/r). sample_times: sorted times in [0, t_end] at which
    the state is reported (Result.samples). rtol, atol: DOP853 tolerances
    (atol on theta [rad], omega [rad/s], c [A]). energy: also integrate the
    energy ledger. Raises RuntimeError past max_events / max_steps."""
    if not t_end > 0:
        raise ValueError(f"t_end = {t_end}: must be > 0")
    sim = _Simulation(params, friction, voltage, t_end, rtol, atol, sample_times, energy,
                      max_events, max_steps)
    if c0 is None:
        c0 = voltage(0.0) / params.r
    return sim.run(float(alpha0), float(omega0), float(c0))


if __name__ == "__main__":
    import rig_cli
    sys.exit(rig_cli.main(sys.argv[1:]))

"""Checks of the reference simulator against closed forms and conservation laws.

Run: /usr/bin/python3 -m unittest -v test_rig   (from tests/reference/)
Nothing here compares with the C++ code (that is test_crosscheck.py).
"""

import math
import unittest

import numpy as np

import closed_forms as cf
import rig
import rig_model as rm

PAPER = rm.Params()
SINE = rm.Sine()


def run(friction, t_end, voltage=SINE, params=PAPER, **kw):
    return rig.simulate(params, friction, voltage, t_end, **kw)


class EnergyBalance(unittest.TestCase):
    """input = resistive + damping + friction + delta(1/2 l c^2) + delta(1/2 J w^2).

    Bound on the residual: the ledger of an exact trajectory closes exactly; the
    numerical one is off by the energy carried by the local errors. DOP853 keeps
    each component's local error below ~sqrt(3) (rtol |y| + atol), which changes
    a stored energy E = 1/2 l c^2 (or 1/2 J w^2) by <= 2 sqrt(3) rtol E per
    step, and each step's quadratures by rtol of their value; hence
    |residual| <= rtol (4 N E_max + input) over N steps, E_max the largest
    stored energy. A modelling error (a wrong centripetal sign, a friction power
    that does not match the torque) leaves O(0.01 .. 10 J).
    """

    CASES = {
        "paper mu 1.0": dict(friction=rm.Friction(1.0)),
        "chaotic mu 2.5": dict(friction=rm.Friction(2.5)),
        "viscous cart c_v 2": dict(friction=rm.Friction(1.5), params=rm.Params(c_v=2.0)),
        "static 1.3 kinetic": dict(friction=rm.Friction(1.5, 1.95)),
        "stribeck": dict(friction=rm.Friction(1.2, 1.6, stribeck_velocity=0.01)),
        "friction field": dict(friction=rm.Friction([1.2, 1.8], breakpoints=[0.0])),
        "three-piece field, mu_s != mu": dict(
            friction=rm.Friction([0.8, 1.6, 1.1], [1.0, 1.9, 1.3], breakpoints=[-0.004, 0.006])),
        "negative voltage, reversals": dict(friction=rm.Friction(0.5), voltage=rm.Sine(1.0, 6.0, 30.0)),
        "fourier": dict(friction=rm.Friction(1.5), voltage=rm.Fourier(5.0, 20.0, [1.0], [3.0, 1.5])),
        "piecewise linear": dict(friction=rm.Friction(1.5), voltage=rm.PiecewiseLinear(
            [0.0, 0.03, 0.1, 0.2], [0.0, 9.0, 6.0, 0.0], periodic=True)),
    }

    def test_ledger_closes(self):
        rtol = 1e-11
        for name, case in self.CASES.items():
            with self.subTest(case=name):
                p = case.get("params", PAPER)
                res = run(t_end=2.0, rtol=rtol, energy=True, sample_times=np.linspace(0, 2, 2001), **case)
                s, e = res.samples, res.energy
                J = p.j_m + p.m * p.d ** 2 * np.sin(s["alpha"]) ** 2
                e_max = max(np.max(0.5 * p.l * s["c"] ** 2), np.max(0.5 * J * s["omega"] ** 2))
                bound = rtol * (4 * res.steps * e_max + abs(e["input"]))
                self.assertLess(abs(e["residual"]), bound, f"{e}")
                self.assertGreater(e["coulomb"], 0.0)
                if p.c_v > 0:
                    self.assertGreater(e["viscous_cart"], 0.0)
                if name.startswith("negative"):
                    self.assertTrue(any(ev["kind"] == "reversal" for ev in res.events))


class UpperThreshold(unittest.TestCase):
    """From alpha = pi/2 at rest the rig sticks for the whole horizon iff
    k_e max c <= mu m g d (model.md check 2)."""

    def test_value_of_the_paper(self):
        # The spec's number, 2.831 (the paper reads 2.84 off its figure).
        self.assertAlmostEqual(cf.upper_threshold(PAPER, SINE), 2.831, delta=5e-4)

    def test_all_stick_just_above_and_exit_at_the_closed_form_root_just_below(self):
        mu_up = cf.upper_threshold(PAPER, SINE)
        above = run(rm.Friction(mu_up * (1 + 1e-6)), 2.0)
        self.assertEqual(above.stick_time, 2.0)
        self.assertEqual([e["kind"] for e in above.events], ["start"])
        below = run(rm.Friction(mu_up * (1 - 1e-6)), 2.0)
        self.assertLess(below.stick_time, 2.0)
        exit_ = below.events[1]
        self.assertEqual(exit_["kind"], "stick_exit")
        F = mu_up * (1 - 1e-6) * PAPER.m * PAPER.g * PAPER.d
        t_cf = cf.first_exit(SINE, PAPER.l, PAPER.r, 0.0, SINE.v0 / PAPER.r, F / PAPER.k_e, 1.0)
        # Just below the peak the current crosses F / k_e with slope
        # A w_v^2 dt ~ 0.8 A/s, so a current error of ~1e-10 A moves the exit by
        # ~1e-10 s; 1e-8 s leaves room for the flat crossing.
        self.assertAlmostEqual(exit_["t"], t_cf, delta=1e-8)


class StickCurrent(unittest.TestCase):
    """Each stick phase follows l c' = v - r c in closed form from its onset, and
    ends where |k_e c| reaches the capacity F = mu_s m g d |sin alpha*| (check 3)."""

    CASES = {
        "sine": (rm.Friction(1.5), SINE),
        "fourier": (rm.Friction(1.5), rm.Fourier(5.0, 20.0, [1.0], [3.0, 1.5])),
        "piecewise linear periodic": (rm.Friction(1.5), rm.PiecewiseLinear(
            [0.0, 0.03, 0.1, 0.2], [0.0, 9.0, 6.0, 0.0], periodic=True)),
        "static above kinetic": (rm.Friction(1.2, 1.6), SINE),
    }

    def test_phases_match_the_closed_form(self):
        for name, (friction, voltage) in self.CASES.items():
            with self.subTest(case=name):
                ts = np.linspace(0.0, 3.0, 3001)
                res = run(friction, 3.0, voltage=voltage, sample_times=ts)
                s = res.samples
                onsets = [e for e in res.events if e["kind"] == "stick_onset"]
                self.assertGreater(len(onsets), 3)
                for ev in onsets:
                    F = friction.holding(0) * PAPER.m * PAPER.g * PAPER.d * abs(math.sin(ev["alpha"]))
                    t_exit = cf.first_exit(voltage, PAPER.l, PAPER.r, ev["t"], ev["c"],
                                           F / PAPER.k_e, 3.0)
                    episode = next(ep for ep in res.stick_episodes if ep[0] == ev["t"])
                    # Stick currents are integrated to rtol 1e-11 (~1e-10 A on
                    # ~10 A); exits cross with |c'| of tens of A/s, so the
                    # exit times agree to ~1e-11 s. 1e-9 s is the assertion.
                    if t_exit is None:
                        self.assertEqual(episode[1], 3.0)
                        continue
                    self.assertAlmostEqual(episode[1], t_exit, delta=1e-9)
                    inside = (s["t"] > ev["t"]) & (s["t"] < episode[1])
                    c_cf = cf.stick_current(voltage, PAPER.l, PAPER.r, ev["t"], ev["c"], s["t"][inside])
                    # The same 1e-10 A integration error, with margin.
                    np.testing.assert_allclose(s["c"][inside], c_cf, rtol=0, atol=1e-9)
                    self.assertTrue(np.all(s["omega"][inside] == 0.0))
                    self.assertTrue(np.all(s["alpha"][inside] == ev["alpha"]))


class DecoupledLinearLimit(unittest.TestCase):
    """With d = 0 or m = 0 the yoke carries no load: the motor is the linear
    system j_m w' = k_e c - b_m w, l c' = v - r c - k_e w (check 4)."""

    def test_trajectory_matches_the_matrix_exponential(self):
        for name, params in {"d = 0": rm.Params(d=0.0), "m = 0": rm.Params(m=0.0)}.items():
            for vname, voltage in {"sine": SINE, "reversing sine": rm.Sine(0.5, 6.0, 30.0),
                                   "fourier": rm.Fourier(5.0, 20.0, [1.0], [3.0, 1.5])}.items():
                with self.subTest(case=name, voltage=vname):
                    ts = np.linspace(0.0, 1.0, 1001)
                    res = run(rm.Friction(1.0), 1.0, voltage=voltage, params=params, sample_times=ts)
                    ref = cf.linear_motor(params, voltage, math.pi / 2, 0.0, voltage(0) / params.r, ts)
                    s = res.samples
                    # Global error of a tolerance-1e-11 run over ~1e3 steps:
                    # ~1e-9 of the state's scale (alpha ~1e2 rad, omega ~1e2
                    # rad/s, c ~10 A).
                    np.testing.assert_allclose(s["alpha"], ref[:, 0], rtol=1e-9, atol=1e-9)
                    np.testing.assert_allclose(s["omega"], ref[:, 1], rtol=1e-9, atol=1e-9)
                    np.testing.assert_allclose(s["c"], ref[:, 2], rtol=1e-9, atol=1e-9)
                    self.assertEqual(res.stick_time, 0.0)


class Convergence(unittest.TestCase):
    def test_event_times_converge_with_the_tolerance(self):
        # rtol 1e-11 against 1e-13 (regular motion, mu = 1.5): measured
        # 1.6e-13 s over 5 s; 1e-10 s bounds what the corpus relies on.
        a = run(rm.Friction(1.5), 3.0, rtol=1e-11, atol=1e-12)
        b = run(rm.Friction(1.5), 3.0, rtol=1e-13, atol=1e-14)
        self.assertEqual([e["kind"] for e in a.events], [e["kind"] for e in b.events])
        for ea, eb in zip(a.events, b.events):
            self.assertAlmostEqual(ea["t"], eb["t"], delta=1e-10)


class FrictionLaws(unittest.TestCase):
    def assert_same_events(self, a, b, tol):
        self.assertEqual([e["kind"] for e in a.events], [e["kind"] for e in b.events])
        for ea, eb in zip(a.events, b.events):
            self.assertAlmostEqual(ea["t"], eb["t"], delta=tol)

    def test_a_breakpoint_between_equal_coefficients_changes_nothing(self):
        # Only the arc splits at x = 0 differ (different steps): agreement to
        # the integration error, ~1e-12 s; asserted 1e-10 s.
        a = run(rm.Friction(1.5), 3.0)
        b = run(rm.Friction([1.5, 1.5], breakpoints=[0.0]), 3.0)
        self.assertGreater(sum(1 for _, k in b.crossings if k == "breakpoint"), 10)
        self.assert_same_events(a, b, 1e-10)

    def test_breakpoint_crossings_are_at_the_breakpoint(self):
        fr = rm.Friction([1.2, 1.8], breakpoints=[0.0])
        first = run(fr, 2.0)
        tc = np.array([t for t, k in first.crossings if k == "breakpoint"])
        self.assertGreater(len(tc), 10)
        again = run(fr, 2.0, sample_times=tc)
        x = PAPER.d * np.cos(again.samples["alpha"])
        # The crossing is the root of theta - pi/2 to 4 eps in t: |x| <=
        # d |omega| 4 eps t ~ 1e-15 m, plus cos's rounding at ~1e2 rad
        # (alpha ~ 1e2 -> 1e-14 rad -> 1e-16 m). 1e-12 m is the assertion.
        np.testing.assert_array_less(np.abs(x), 1e-12)

    def max_event_difference(self, a, b):
        self.assertEqual([e["kind"] for e in a.events], [e["kind"] for e in b.events])
        return max(abs(ea["t"] - eb["t"]) for ea, eb in zip(a.events, b.events))

    def test_stribeck_limits(self):
        # v_s -> infinity: mu_k = mu_s at every speed; agreement to the
        # integration error (1e-10 s asserted).
        wide = run(rm.Friction(1.2, 1.6, stribeck_velocity=1e6), 2.0)
        self.assert_same_events(wide, run(rm.Friction(1.6), 2.0), 1e-10)
        # v_s -> 0: mu_k = mu except below |xdot| ~ v_s. After a stick exit
        # T - F grows like T' t, so the speed reaches v_s after
        # t ~ sqrt(2 J v_s / (d T')): each slip starts later than with a jump
        # to mu by an amount ~ sqrt(v_s) (3e-8 s at v_s = 1e-10 m/s with
        # J ~ 6e-4, d = 0.01, T' ~ 1e3 N m/s). Asserted: the event times
        # converge to the jump law, by a factor 3 .. 30 per factor 100 in v_s
        # (sqrt: 10).
        jump = run(rm.Friction(1.2, 1.6), 2.0)
        coarse, fine = (self.max_event_difference(
            run(rm.Friction(1.2, 1.6, stribeck_velocity=vs), 2.0), jump) for vs in (1e-9, 1e-11))
        self.assertLess(fine, 1e-7)
        self.assertTrue(3 < coarse / fine < 30, f"{coarse} {fine}")


class Decisions(unittest.TestCase):
    """At omega = 0: stick iff |k_e c| <= F, else slip with sgn(k_e c)."""

    def start(self, c0, friction=rm.Friction(1.5), alpha0=math.pi / 2, t_end=0.2):
        # Constant voltage r c0 keeps c = c0 while stuck.
        return run(friction, t_end, voltage=rm.Constant(PAPER.r * c0), alpha0=alpha0, c0=c0)

    def test_threshold_at_the_start(self):
        F = 1.5 * PAPER.m * PAPER.g * PAPER.d
        c_hold = F / PAPER.k_e
        self.assertEqual(self.start(c_hold * (1 - 1e-9)).events[0]["to"], "stick")
        self.assertEqual(self.start(c_hold * (1 - 1e-9)).stick_time, 0.2)
        self.assertEqual(self.start(c_hold * (1 + 1e-9)).events[0]["to"], "slip+")
        self.assertEqual(self.start(-c_hold * (1 + 1e-9)).events[0]["to"], "slip-")

    def test_static_below_kinetic_holds_with_the_kinetic_capacity(self):
        # mu_s = 1.0 < mu_k = 1.5: a torque between the two capacities sticks
        # (Filippov sliding on omega = 0), README "Decision at omega = 0".
        c = 1.25 * PAPER.m * PAPER.g * PAPER.d / PAPER.k_e
        res = self.start(c, friction=rm.Friction(1.5, 1.0))
        self.assertEqual(res.events[0]["to"], "stick")

    def test_dead_centre_start_slips_at_once(self):
        res = self.start(10.0, alpha0=0.0, t_end=0.5)
        self.assertEqual(res.events[0]["to"], "slip+")

    def test_no_stick_without_friction(self):
        self.assertEqual(run(rm.Friction(0.0), 2.0).stick_time, 0.0)


if __name__ == "__main__":
    unittest.main()

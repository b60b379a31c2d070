"""Cross-check of the reference simulator with the project's `stickslip` binary.

The two implementations share only the model statement; where the flow is not
chaotic they must agree on every mode decision to ~1e-6 s, for the paper's
Coulomb friction and for viscous cart friction, Stribeck friction and a
friction field.

Run: STICKSLIP_CLI=build/cli/stickslip /usr/bin/python3 -m unittest -v test_crosscheck
(CTest passes the binary's path in STICKSLIP_CLI.)
"""

import json
import os
import subprocess
import tempfile
import unittest

import numpy as np

import rig
import rig_model as rm

CLI = os.environ.get("STICKSLIP_CLI", "")
T_A = 5.0
T_FRICTION = 2.0  # the friction-model cases: ~20 mode decisions, ~3 s of reference each
SAMPLE = 0.005


def run_stickslip(job, workdir):
    path = os.path.join(workdir, "job.json")
    with open(path, "w") as f:
        json.dump(job, f)
    out = os.path.join(workdir, "out")
    proc = subprocess.run([CLI, "run", path, "--out", out, "--quiet"], capture_output=True, text=True)
    if proc.returncode != 0:
        raise AssertionError(f"stickslip failed ({proc.returncode}): {proc.stderr}")
    with open(os.path.join(out, "result.json")) as f:
        result = json.load(f)
    traj = np.genfromtxt(os.path.join(out, "trajectory.csv"), delimiter=",", names=True,
                         dtype=None, encoding="utf-8")
    return result, traj


class CrossCheck(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not CLI or not os.access(CLI, os.X_OK):
            raise RuntimeError(f"STICKSLIP_CLI = {CLI!r}: not an executable (CTest passes the built "
                               "stickslip; run by hand with STICKSLIP_CLI=build/cli/stickslip)")

    def compare(self, mu):
        job = {"job": "simulate", "mu": mu, "t_a": T_A,
               "output": {"sample_interval": SAMPLE, "plot": False}}
        with tempfile.TemporaryDirectory() as tmp:
            cpp, traj = run_stickslip(job, tmp)
        ts = np.asarray(traj["t"], float)
        ref = rig.simulate(rm.Params(), rm.Friction(mu), rm.Sine(), T_A, sample_times=ts)
        # Mode decisions: the same sequence, each within 1e-6 s (the brief's
        # agreement of two independent implementations; stickslip's default
        # rtol 1e-10 is documented to give stick times within 1e-8 s).
        self.assertEqual([e["kind"] for e in ref.events], [e["kind"] for e in cpp["events"]])
        dt = [abs(a["t"] - b["t"]) for a, b in zip(ref.events, cpp["events"])]
        self.assertLess(max(dt), 1e-6)
        self.assertAlmostEqual(ref.stick_time, cpp["stick_time"], delta=1e-6)
        self.assertEqual(len(ref.stick_episodes), len(cpp["stick_episodes"]))
        for (a, b, al), ep in zip(ref.stick_episodes, cpp["stick_episodes"]):
            self.assertAlmostEqual(a, ep["start"], delta=1e-6)
            self.assertAlmostEqual(b, ep["end"], delta=1e-6)
            self.assertAlmostEqual(al, ep["alpha"], delta=1e-6)
        # Trajectory rows: a state differs by at most (its largest rate) x
        # (the event-time difference, <= 1e-6 s) near an event, plus the
        # integration error elsewhere. The rates are bounded from the model:
        # |c'| <= (|v| + r |c| + k_e |omega|) / l, |omega'| <= (k_e |c| +
        # b_m |omega| + m d^2 omega^2 + mu m g d) / j_m, |alpha'| = |omega|,
        # with the largest values the samples show (x 1.2 for the peaks
        # between samples).
        p, s = rm.Params(), ref.samples
        c_max, w_max, v_max = (1.2 * np.max(np.abs(s[k])) for k in ("c", "omega", "v"))
        rate_c = (v_max + p.r * c_max + p.k_e * w_max) / p.l
        rate_w = (p.k_e * c_max + p.b_m * w_max + p.m * p.d ** 2 * w_max ** 2
                  + mu * p.m * p.g * p.d) / p.j_m
        self.assertLess(np.max(np.abs(s["alpha"] - traj["alpha"])), 1e-6 * w_max)
        self.assertLess(np.max(np.abs(s["omega"] - traj["omega"])), 1e-6 * rate_w)
        self.assertLess(np.max(np.abs(s["c"] - traj["c"])), 1e-6 * rate_c)
        modes = np.array([rig.MODE_NAMES[int(m)] for m in s["mode"]])
        self.assertLessEqual(np.sum(modes != traj["mode"]), 2 * len(ref.events))
        return {"events": len(ref.events), "max |dt_event| [s]": max(dt),
                "|d stick_time| [s]": abs(ref.stick_time - cpp["stick_time"]),
                "max |dc| [A]": np.max(np.abs(s["c"] - traj["c"])),
                "max |dalpha| [rad]": np.max(np.abs(s["alpha"] - traj["alpha"])),
                "max |domega| [rad/s]": np.max(np.abs(s["omega"] - traj["omega"]))}

    def test_mid_motion_start(self):
        # The state of the reference at t = 2 s (mu = 1.5, in slip) and the
        # paper's sine written in a clock that starts there (a Fourier series
        # with a phase) start stickslip: its events over the next 2 s are the
        # reference's, shifted by 2 s.
        t0, t1 = 2.0, 4.0
        ref = rig.simulate(rm.Params(), rm.Friction(1.5), rm.Sine(), t1, sample_times=[t0])
        a0, w0, c0 = (float(ref.samples[k][0]) for k in ("alpha", "omega", "c"))
        self.assertNotEqual(w0, 0.0)
        job = {"job": "simulate", "mu": 1.5, "t_a": t1 - t0, "alpha0": a0, "omega0": w0, "c0": c0,
               "voltage": rm.Sine().shifted(t0).to_dict(),
               "output": {"sample_interval": SAMPLE, "plot": False}}
        with tempfile.TemporaryDirectory() as tmp:
            cpp, _ = run_stickslip(job, tmp)
        later = [e for e in ref.events if e["t"] > t0]
        self.assertGreater(len(later), 10)
        self.assertEqual([e["kind"] for e in later], [e["kind"] for e in cpp["events"][1:]])
        dt = max(abs(a["t"] - t0 - b["t"]) for a, b in zip(later, cpp["events"][1:]))
        # As above, 1e-6 s; the state handed over is exact to the reference's
        # own accuracy (~1e-10).
        self.assertLess(dt, 1e-6)
        print("\nmid-motion start: max |dt_event| =", dt)

    def compare_friction(self, extra, params, friction):
        # The friction models beyond one Coulomb coefficient: stickslip's
        # c_v, v_stribeck and friction_field against the reference's own
        # implementation of the same laws (rig_model.Friction, Params.c_v).
        # Same mode decisions, each within 1e-6 s, as for the paper's model.
        job = dict({"job": "simulate", "t_a": T_FRICTION,
                    "output": {"sample_interval": SAMPLE, "plot": False}}, **extra)
        with tempfile.TemporaryDirectory() as tmp:
            cpp, _ = run_stickslip(job, tmp)
        ref = rig.simulate(params, friction, rm.Sine(), T_FRICTION)
        self.assertGreater(len(ref.events), 8)
        self.assertEqual([e["kind"] for e in ref.events], [e["kind"] for e in cpp["events"]])
        dt = max(abs(a["t"] - b["t"]) for a, b in zip(ref.events, cpp["events"]))
        self.assertLess(dt, 1e-6)
        self.assertAlmostEqual(ref.stick_time, cpp["stick_time"], delta=1e-6)
        return {"events": len(ref.events), "max |dt_event| [s]": dt}

    def test_viscous_cart_friction(self):
        print("\nc_v = 30:", self.compare_friction({"mu": 2.0, "c_v": 30.0},
                                                   rm.Params(c_v=30.0), rm.Friction(2.0)))

    def test_stribeck_friction(self):
        print("\nStribeck:", self.compare_friction(
            {"mu": 1.5, "mu_static": 2.0, "v_stribeck": 0.01}, rm.Params(),
            rm.Friction(1.5, 2.0, stribeck_velocity=0.01)))

    def test_friction_field(self):
        print("\nfield:", self.compare_friction(
            {"friction_field": {"x": [0.003], "mu": [0.3, 2.0], "mu_static": [0.3, 2.4]}},
            rm.Params(), rm.Friction([0.3, 2.0], [0.3, 2.4], [0.003])))

    def test_mu_1_5(self):
        print("\nmu 1.5:", self.compare(1.5))

    def test_mu_2_0(self):
        print("\nmu 2.0:", self.compare(2.0))


if __name__ == "__main__":
    unittest.main()

"""The sweep's Lyapunov estimate against an independent one.

data/independent/lyapunov.json holds the largest Lyapunov exponent of the
paper's set-up at mu = 0.4, 0.5, ..., 2.5, estimated by lyapunov_ref.py with
the reference simulator rig.py (its own integrator and hybrid loop; one
continuous reference run, a different separation, interval, norm, transient
and averaging time: 120 s after 20 s). The built stickslip runs the same
points as a `sweep` with "lyapunov": true at t_a = 30 s and 60 s. Criteria:
the same sign at every point, and within 20% of the reference wherever
|lambda| > 0.5 1/s. Both are estimates of one number with standard errors
of 2-10% (batch means): 20% is about three combined standard errors where
the exponent is large, and a wrong estimator (the separation fitted over
[0, t_a], the integration error's floor) misses by 50-100%.

Run: STICKSLIP_CLI=build/cli/stickslip /usr/bin/python3 -m unittest -v test_lyapunov
"""

import csv
import json
import os
import subprocess
import tempfile
import unittest

CLI = os.environ.get("STICKSLIP_CLI", "")
HERE = os.path.dirname(os.path.abspath(__file__))
REF_FILE = os.path.join(HERE, "..", "..", "data", "independent", "lyapunov.json")


def sweep_exponents(t_a, mus, workdir):
    job = {"job": "sweep", "t_a": t_a,
           "sweep": {"parameter": "mu", "values": mus, "lyapunov": True},
           "output": {"plot": False}}
    path = os.path.join(workdir, f"lyapunov_{t_a}.json")
    with open(path, "w") as f:
        json.dump(job, f)
    out = os.path.join(workdir, f"out_{t_a}")
    subprocess.run([CLI, "run", "-q", path, "--out", out], check=True)
    with open(os.path.join(out, "sweep.csv")) as f:
        rows = list(csv.DictReader(f))
    return {float(r["mu"]): (float(r["lyapunov_exponent"]), float(r["lyapunov_std_error"]))
            for r in rows}


@unittest.skipUnless(CLI, "set STICKSLIP_CLI to the built stickslip")
class SweepLyapunov(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(REF_FILE) as f:
            cls.ref = {p["mu"]: p for p in json.load(f)["points"]}
        cls.tmp = tempfile.TemporaryDirectory()
        mus = sorted(cls.ref)
        cls.ours = {t_a: sweep_exponents(t_a, mus, cls.tmp.name) for t_a in (30, 60)}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_same_sign_everywhere_and_within_20_percent_where_large(self):
        for t_a, ours in self.ours.items():
            for mu, ref in self.ref.items():
                with self.subTest(t_a=t_a, mu=mu):
                    lam, se = ours[mu]
                    r = ref["exponent"]
                    self.assertEqual(lam > 0, r > 0,
                                     f"lambda {lam:+.3f} +- {se:.3f} vs reference {r:+.3f}")
                    if abs(r) > 0.5:
                        self.assertLessEqual(abs(lam - r), 0.2 * abs(r),
                                             f"lambda {lam:+.3f} +- {se:.3f} vs reference "
                                             f"{r:+.3f} +- {ref['std_error']:.3f}")


if __name__ == "__main__":
    unittest.main()

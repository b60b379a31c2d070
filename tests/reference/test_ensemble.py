"""The project's ensemble job against an independent Monte Carlo.

data/independent/ensemble_mc.json holds Monte Carlo estimates of the mean
stick time for uncertain mu (uniform, lognormal) made by ensemble_mc.py with
numpy's random generator and the reference simulator rig.py. The built
stickslip runs the same distributions as `ensemble` jobs with its own random
streams and simulator; the two estimates of one mean are independent, so
their difference has standard deviation sqrt(se_1^2 + se_2^2) and must lie
within the combined 95% interval: |m_1 - m_2| <= sqrt(h_1^2 + h_2^2), with
h the half-widths of the two mean_ci95 intervals (a check that a correct
pair fails with probability 5%, fixed by the seeds). Also the fraction of
samples that never stick, a binomial proportion, within its combined 99%
bound.

Run: STICKSLIP_CLI=build/cli/stickslip /usr/bin/python3 -m unittest -v test_ensemble
"""

import json
import math
import os
import subprocess
import tempfile
import unittest

CLI = os.environ.get("STICKSLIP_CLI", "")
HERE = os.path.dirname(os.path.abspath(__file__))
MC_FILE = os.path.join(HERE, "..", "..", "data", "independent", "ensemble_mc.json")
# stickslip's sample count: 10x the reference's, so its interval is ~3x
# narrower and the check is dominated by the reference's error (~5 s of work).
SAMPLES = 2000


def run_ensemble(dist, t_a, voltage, workdir):
    job = {"job": "ensemble", "t_a": t_a,
           "v0": voltage["v0"], "v1": voltage["v1"], "omega_v": voltage["omega_v"],
           "ensemble": {"samples": SAMPLES, "seed": 7, "method": "mc",
                        "parameters": {"mu": dist}},
           "output": {"plot": False}}
    path = os.path.join(workdir, "job.json")
    with open(path, "w") as f:
        json.dump(job, f)
    out = os.path.join(workdir, "out")
    proc = subprocess.run([CLI, "run", path, "--out", out, "--quiet"], capture_output=True,
                          text=True)
    if proc.returncode != 0:
        raise AssertionError(f"stickslip failed ({proc.returncode}): {proc.stderr}")
    with open(os.path.join(out, "result.json")) as f:
        return json.load(f)["statistics"]["stick_time"]


class AgainstIndependentMonteCarlo(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not CLI or not os.access(CLI, os.X_OK):
            raise RuntimeError(f"STICKSLIP_CLI = {CLI!r}: not an executable")
        with open(MC_FILE) as f:
            cls.mc = json.load(f)

    def check(self, name):
        case = next(c for c in self.mc["cases"] if c["name"] == name)
        ref = case["stick_time"]
        with tempfile.TemporaryDirectory() as tmp:
            got = run_ensemble(case["distribution"], case["t_a"], self.mc["voltage"], tmp)
        self.assertEqual(got["count"], SAMPLES)
        h_ref = (ref["mean_ci95"][1] - ref["mean_ci95"][0]) / 2
        h_got = (got["mean_ci95"][1] - got["mean_ci95"][0]) / 2
        bound = math.hypot(h_ref, h_got)
        diff = got["mean"] - ref["mean"]
        print(f"\n{name}: stickslip {got['mean']:.4f} +- {h_got:.4f} s, reference "
              f"{ref['mean']:.4f} +- {h_ref:.4f} s (n = {case['samples']}), "
              f"difference {diff:+.4f}, bound {bound:.4f}")
        self.assertLessEqual(abs(diff), bound)
        # The standard deviations: a sample sd of n draws has relative SE
        # sqrt((kurtosis - 1) / (4 n)), <= 5% at n = 200 for kurtosis <= 3 (a
        # bounded stick time on [0, t_a] is not heavier-tailed than normal);
        # 25% is 5 combined SE.
        self.assertLess(abs(got["std"] - ref["std"]), 0.25 * ref["std"])
        # P(never sticks): binomial proportions, combined 99% bound, plus one
        # sample of the reference's 200 (1/n1: a proportion of 200 moves in
        # steps of 0.005, and near p = 0 the normal bound is too narrow).
        p1, n1 = ref["p_zero"], case["samples"]
        p2, n2 = got["p_zero"], SAMPLES
        p = (p1 * n1 + p2 * n2) / (n1 + n2)
        se = math.sqrt(max(p * (1 - p), 1e-12) * (1 / n1 + 1 / n2))
        self.assertLessEqual(abs(p1 - p2), 2.576 * se + 1 / n1)

    def test_mu_uniform(self):
        self.check("mu_uniform")

    def test_mu_lognormal(self):
        self.check("mu_lognormal")


if __name__ == "__main__":
    unittest.main()

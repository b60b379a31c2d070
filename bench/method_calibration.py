#!/usr/bin/env python3
"""Coverage of forced single (or automatic) shooting against the record's growth.

Synthesizes records of the paper's set-up with the built stickslip (Gaussian noise 0.05 A and
2 mrad at 500 Hz, one seed per record), fits mu, b_m, k_e from guesses 10% off with the sensor
parameters off, and prints per record length: the growth Lambda at the estimate
(result.json's method_choice.growth), how many 95% intervals cover the truth, the worst |z|,
the adequate count and the method used. docs/identification.md, "Choosing the method", shows
the table this gives.

    python3 bench/method_calibration.py build/cli/stickslip 1.0 single_shooting 0.5,1,1.5,2,3 10
"""
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

TRUTH = {"b_m": 1.545e-4, "k_e": 0.0533}


def fit(cli, work, mu, t_a, seed, method):
    d = os.path.join(work, f"mu{mu}_T{t_a}_s{seed}_{method}")
    os.makedirs(d, exist_ok=True)
    syn = {"job": "synthesize", "mu": mu, "t_a": t_a,
           "synthesize": {"sample_rate": 500, "sigma_current": 0.05, "sigma_angle": 2e-3,
                          "seed": seed}}
    with open(os.path.join(d, "syn.json"), "w") as f:
        json.dump(syn, f)
    subprocess.run([cli, "run", "-q", os.path.join(d, "syn.json"), "--out",
                    os.path.join(d, "syn")], check=True)
    job = {"job": "identify", "trace": os.path.join(d, "syn", "trace.csv"),
           "mu": mu * 1.1, "b_m": TRUTH["b_m"] * 0.9, "k_e": TRUTH["k_e"] * 1.1,
           "sigma_current": 0.05, "sigma_angle": 2e-3,
           "fit": {"method": method, "sensor_parameters": False}, "output": {"plot": False}}
    with open(os.path.join(d, "job.json"), "w") as f:
        json.dump(job, f)
    subprocess.run([cli, "run", "-q", os.path.join(d, "job.json"), "--out",
                    os.path.join(d, "out"), "--threads", "1"], capture_output=True)
    with open(os.path.join(d, "out", "result.json")) as f:
        r = json.load(f)
    z = {}
    for k in ("mu", "b_m", "k_e"):
        truth = mu if k == "mu" else TRUTH[k]
        p = r["parameters"][k]
        z[k] = (p["estimate"] - truth) / p["std_error"] if p["std_error"] else float("nan")
    return {"T": t_a, "z": z, "adequate": r["adequate"], "growth": r["method_choice"]["growth"],
            "used": r["method_used"]}


def main(argv):
    cli, mu, method = argv[0], float(argv[1]), argv[2]
    lengths, seeds = [float(x) for x in argv[3].split(",")], int(argv[4])
    with tempfile.TemporaryDirectory() as work, ThreadPoolExecutor(2) as pool:
        runs = list(pool.map(lambda a: fit(cli, work, mu, *a, method),
                             [(t, s) for t in lengths for s in range(1, seeds + 1)]))
    for t in lengths:
        rs = [r for r in runs if r["T"] == t]
        cover = {k: sum(abs(r["z"][k]) <= 1.96 for r in rs) for k in ("mu", "b_m", "k_e")}
        worst = max(max(abs(v) for v in r["z"].values()) for r in rs)
        g = [r["growth"] for r in rs]
        print(f"mu {mu} T {t} {method}: growth {min(g):.2f}..{max(g):.2f}, cover {cover} of "
              f"{len(rs)}, worst |z| {worst:.2f}, adequate {sum(r['adequate'] for r in rs)}, "
              f"used {sorted(set(r['used'] for r in rs))}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

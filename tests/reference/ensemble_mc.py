"""Independent Monte Carlo of the rig's stick time under an uncertain mu.

The project's ensemble job (cli/SCHEMA.md, "ensemble") is checked against a
Monte Carlo that shares nothing with it: mu is drawn with numpy's PCG64
generator (not stickslip's Philox streams, not its inverse-CDF samplers), and
each sample is simulated by the reference simulator rig.py. The result is
committed (data/independent/ensemble_mc.json) because the reference simulator
takes seconds per run; test_ensemble.py compares the built stickslip with it.

    /usr/bin/python3 ensemble_mc.py --out ../../data/independent/ensemble_mc.json

Set-up of every case: the paper's rig and voltage 4 + 4 sin 30 t, start
(pi/2, 0, v(0)/r), horizon T_A seconds. Each case records its distribution (in
the ensemble job's own terms), the number of samples, the seed, every sample's
mu and stick time, and the mean with its 95% interval mean +- 1.96 s / sqrt(n).
"""

import argparse
import json
import math
import multiprocessing
import os
import sys

import numpy as np

import rig
import rig_model as rm

T_A = 5.0
SAMPLES = 200
# rtol 1e-10 (stickslip's default): a stick time is then exact to ~1e-8 s, far
# below the Monte Carlo error (~0.1 s) this file is used to check.
RTOL, ATOL = 1e-10, 1e-12

CASES = [
    {"name": "mu_uniform", "seed": 20261215,
     "distribution": {"distribution": "uniform", "lower": 0.5, "upper": 2.5}},
    {"name": "mu_lognormal", "seed": 20261216,
     "distribution": {"distribution": "lognormal", "median": 1.2, "sigma_log": 0.3}},
]


def draw(dist, n, seed):
    """n draws of mu from `dist` with numpy's PCG64 (independent of stickslip)."""
    gen = np.random.Generator(np.random.PCG64(seed))
    if dist["distribution"] == "uniform":
        return gen.uniform(dist["lower"], dist["upper"], n)
    if dist["distribution"] == "lognormal":
        return dist["median"] * np.exp(dist["sigma_log"] * gen.standard_normal(n))
    raise ValueError(f"distribution {dist['distribution']!r} not supported here")


def stick_time(mu):
    res = rig.simulate(rm.Params(), rm.Friction(float(mu)), rm.Sine(), T_A, rtol=RTOL, atol=ATOL)
    return res.stick_time


def run_case(case, pool):
    mus = draw(case["distribution"], SAMPLES, case["seed"])
    times = pool.map(stick_time, mus, chunksize=1)
    t = np.asarray(times)
    mean, sd = float(t.mean()), float(t.std(ddof=1))
    half = 1.959964 * sd / math.sqrt(len(t))
    return {"name": case["name"], "distribution": case["distribution"], "seed": case["seed"],
            "samples": len(t), "t_a": T_A, "generator": "numpy PCG64",
            "stick_time": {"mean": mean, "std": sd, "mean_ci95": [mean - half, mean + half],
                           "p_zero": float(np.mean(t == 0.0))},
            "mu": [float(m) for m in mus], "stick_times": [float(x) for x in t]}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="JSON file to write")
    ap.add_argument("--processes", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args(argv)
    with multiprocessing.Pool(args.processes) as pool:
        cases = [run_case(c, pool) for c in CASES]
    doc = {"what": "independent Monte Carlo of the stick time (tests/reference/ensemble_mc.py)",
           "voltage": rm.Sine().to_dict(), "rtol": RTOL, "atol": ATOL, "cases": cases}
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, args.out)
    for c in cases:
        s = c["stick_time"]
        print(f"{c['name']}: mean {s['mean']:.4f} s, 95% [{s['mean_ci95'][0]:.4f}, "
              f"{s['mean_ci95'][1]:.4f}], p_zero {s['p_zero']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Independent estimate of the rig's largest Lyapunov exponent along the paper's curve.

stickslip's sweep option "lyapunov" (libsim's EstimateLyapunov) is checked
against an estimate that shares nothing with it but the method's idea: the
trajectories come from the reference simulator rig.py (scipy's DOP853, its own
hybrid loop and guards), and every choice of the estimate differs from
stickslip's (one continuous reference run instead of restarted pairs, the
separation, the renormalisation interval, the norm, the transient and the
averaging time):

  * the reference trajectory x(t) is one run over [0, T0 + T] (rtol 1e-12),
    sampled at t_k = k tau;
  * from each x(t_k) a displaced state x(t_k) + DELTA0 D u_k is simulated over
    [t_k, t_k + tau] (the sine's clock moved to t_k), D = diag(1 rad,
    1 rad/s, 0.1 A), and g_k = |D^-1 (x'(t_k + tau) - x(t_k + tau))| / DELTA0;
    u_{k+1} is the direction of that displacement;
  * lambda = mean of ln(g_k) / tau over t_k >= T0; its standard error from 20
    batch means.

The result is committed (data/independent/lyapunov.json) because the
reference simulator takes minutes per value of mu; test_lyapunov.py compares
the built stickslip with it.

    /usr/bin/python3 lyapunov_ref.py --out ../../data/independent/lyapunov.json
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

MUS = [round(0.4 + 0.1 * i, 10) for i in range(22)]  # 0.4 ... 2.5
T0 = 20.0         # transient [s]
T = 120.0         # averaging time [s]
TAU = 0.2         # renormalisation interval [s]
DELTA0 = 1e-6     # separation after renormalisation (scaled)
SCALE = np.array([1.0, 1.0, 0.1])
BATCHES = 20
RTOL, ATOL = 1e-12, 1e-13


def estimate(mu):
    params, friction, sine = rm.Params(), rm.Friction(float(mu)), rm.Sine()
    n = int(round((T0 + T) / TAU))
    times = np.arange(n + 1) * TAU
    ref = rig.simulate(params, friction, sine, times[-1], sample_times=times,
                       rtol=RTOL, atol=ATOL)
    s = ref.samples
    states = np.column_stack([s["alpha"], s["omega"], s["c"]])
    u = np.ones(3) / math.sqrt(3.0)
    rates = []
    for k in range(n):
        x0 = states[k] + DELTA0 * SCALE * u
        res = rig.simulate(params, friction, sine.shifted(times[k]), TAU,
                           alpha0=x0[0], omega0=x0[1], c0=x0[2], rtol=RTOL, atol=ATOL)
        f = res.final
        d = (np.array([f["alpha"], f["omega"], f["c"]]) - states[k + 1]) / SCALE
        dist = float(np.linalg.norm(d))
        if times[k] >= T0 - 1e-9:
            rates.append(math.log(dist / DELTA0) / TAU)
        u = d / dist
    rates = np.asarray(rates)
    lam = float(rates.mean())
    means = np.array([b.mean() for b in np.array_split(rates, BATCHES)])
    se = float(means.std(ddof=1) / math.sqrt(BATCHES))
    return {"mu": float(mu), "exponent": lam, "std_error": se, "intervals": len(rates)}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="JSON file to write")
    ap.add_argument("--processes", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args(argv)
    with multiprocessing.Pool(args.processes) as pool:
        points = pool.map(estimate, MUS, chunksize=1)
    doc = {"what": "independent largest Lyapunov exponent (tests/reference/lyapunov_ref.py)",
           "voltage": rm.Sine().to_dict(), "start": "alpha0 = pi/2, omega0 = 0, c0 = v(0)/r",
           "transient": T0, "averaging_time": T, "interval": TAU, "delta0": DELTA0,
           "scale": SCALE.tolist(), "batches": BATCHES, "rtol": RTOL, "atol": ATOL,
           "points": points}
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, args.out)
    for p in points:
        print(f"mu {p['mu']:.1f}: lambda {p['exponent']:+.4f} +- {p['std_error']:.4f} 1/s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

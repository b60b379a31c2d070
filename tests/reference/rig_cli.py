"""Command line of the reference simulator:

    python3 tests/reference/rig.py JOB.json [--out DIR] [--rtol 1e-11] [--atol 1e-12]

JOB.json is a stickslip `simulate` job (cli/SCHEMA.md): the model keys l, r,
k_e, j_m, b_m, m, d, g, mu, mu_static, the voltage (v0/v1/omega_v or a
`voltage` object), alpha0, omega0, c0, t_a and output.sample_interval are read
with stickslip's defaults; `solver`, `sensitivity`, `output.plot`,
`output.every_step` and `description` are accepted and ignored (this simulator
has its own tolerances, the options above). Extensions in this simulator's own
form (stickslip reads the same models as c_v, v_stribeck, stribeck_exponent and
friction_field):

    "c_v": 2.0                                  viscous cart friction [N s/m]
    "friction": {"breakpoints": [0.0], "mu": [1.2, 1.8], "mu_static": [...],
                 "stribeck_velocity": 0.01, "stribeck_exponent": 2}

(`friction` replaces top-level mu / mu_static). Writes DIR/result.json
(stick_time, stick_episodes, events, crossings, energy, final_state),
DIR/trajectory.csv (t,alpha,omega,c,v,mode) and DIR/events.csv, built in
DIR.partial/ and renamed. Bad input: one line on stderr naming the file and
the field, exit code 2, nothing written.
"""

import argparse
import json
import math
import os
import sys
import shutil

import numpy as np

import rig
import rig_model as rm

_MODEL_KEYS = ("l", "r", "k_e", "j_m", "b_m", "m", "d", "g", "c_v")
_IGNORED = ("description", "solver", "sensitivity", "centripetal")
_KNOWN = set(_MODEL_KEYS) | set(_IGNORED) | {
    "job", "mu", "mu_static", "friction", "t_a", "alpha0", "omega0", "c0",
    "v0", "v1", "omega_v", "voltage", "output"}


class JobError(Exception):
    pass


def _number(job, key, default):
    value = job.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise JobError(f'field "{key}" must be a number, got {json.dumps(value)}')
    return float(value)


def parse_job(job):
    """(params, friction, voltage, t_end, (alpha0, omega0, c0), sample_interval)."""
    if not isinstance(job, dict):
        raise JobError("the job must be a JSON object")
    for key in job:
        if key not in _KNOWN:
            raise JobError(f'unknown key "{key}"')
    if job.get("job", "simulate") != "simulate":
        raise JobError(f'job = {json.dumps(job.get("job"))}: only "simulate" is supported')
    if job.get("centripetal", "quadratic") != "quadratic":
        raise JobError('centripetal: only "quadratic" is modelled')
    defaults = rm.Params()
    params = rm.Params(**{k: _number(job, k, getattr(defaults, k)) for k in _MODEL_KEYS})
    if "friction" in job:
        if "mu" in job or "mu_static" in job:
            raise JobError('"friction" replaces "mu" and "mu_static": give one or the other')
        f = dict(job["friction"])
        friction = rm.Friction(f.pop("mu", 1.0), f.pop("mu_static", None), f.pop("breakpoints", ()),
                               f.pop("stribeck_velocity", None), f.pop("stribeck_exponent", 2.0))
        if f:
            raise JobError(f'unknown key "{next(iter(f))}" in "friction"')
    else:
        mu = _number(job, "mu", 1.0)
        friction = rm.Friction(mu, _number(job, "mu_static", mu))
    if "voltage" in job:
        if any(k in job for k in ("v0", "v1", "omega_v")):
            raise JobError('"voltage" is not allowed together with v0 / v1 / omega_v')
        voltage = rm.voltage_from_dict(job["voltage"])
    else:
        voltage = rm.Sine(_number(job, "v0", 4.0), _number(job, "v1", 4.0),
                          _number(job, "omega_v", 30.0))
    params.validate()
    initial = (_number(job, "alpha0", math.pi / 2), _number(job, "omega0", 0.0),
               _number(job, "c0", voltage(0.0) / params.r))
    output = job.get("output", {})
    interval = _number(output, "sample_interval", 0.005)
    return params, friction, voltage, _number(job, "t_a", 30.0), initial, interval


def sample_grid(t_end, interval):
    """t = 0, dt, 2 dt, ... and t_end (stickslip's trajectory rows)."""
    if interval <= 0:
        return np.array([0.0, t_end])
    n = int(math.floor(t_end / interval + 1e-9))
    ts = np.arange(n + 1) * interval
    return ts if ts[-1] >= t_end else np.append(ts, t_end)


def _write(path, text):
    with open(path, "w") as f:
        f.write(text)


def write_outputs(out, res):
    """Files are written into OUT.partial/, which then replaces OUT."""
    final, out = out, out.rstrip("/") + ".partial"
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    result = {"stick_time": res.stick_time,
              "stick_episodes": [{"start": a, "end": b, "alpha": al} for a, b, al in res.stick_episodes],
              "events": res.events,
              "crossings": [{"t": t, "kind": k} for t, k in res.crossings],
              "energy": res.energy, "final_state": res.final,
              "stats": {"steps": res.steps, "rhs_evaluations": res.rhs_evaluations}}
    _write(os.path.join(out, "result.json"), json.dumps(result, indent=1) + "\n")
    s = res.samples
    rows = ["t,alpha,omega,c,v,mode"] + [
        f"{t!r},{a!r},{w!r},{c!r},{v!r},{rig.MODE_NAMES[int(m)]}"
        for t, a, w, c, v, m in zip(s["t"].tolist(), s["alpha"].tolist(), s["omega"].tolist(),
                                    s["c"].tolist(), s["v"].tolist(), s["mode"].tolist())]
    _write(os.path.join(out, "trajectory.csv"), "\n".join(rows) + "\n")
    rows = ["t,kind,from,to,alpha,omega,c"] + [
        f"{e['t']!r},{e['kind']},{e['from']},{e['to']},{e['alpha']!r},{e['omega']!r},{e['c']!r}"
        for e in res.events]
    _write(os.path.join(out, "events.csv"), "\n".join(rows) + "\n")
    old = final.rstrip("/") + ".old"
    if os.path.exists(final):
        shutil.rmtree(old, ignore_errors=True)
        os.rename(final, old)
    os.rename(out, final)
    shutil.rmtree(old, ignore_errors=True)


def main(argv):
    ap = argparse.ArgumentParser(prog="rig.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("job")
    ap.add_argument("--out", "-o", default=None, help="result directory (default out/<job stem>_reference)")
    ap.add_argument("--rtol", type=float, default=1e-11)
    ap.add_argument("--atol", type=float, default=1e-12)
    args = ap.parse_args(argv)
    try:
        with open(args.job) as f:
            job = json.load(f)
        params, friction, voltage, t_end, initial, interval = parse_job(job)
        if not t_end > 0:
            raise JobError(f"t_a = {t_end}: must be > 0")
    except (OSError, json.JSONDecodeError, JobError, ValueError, TypeError) as e:
        print(f"error: {args.job}: {e}", file=sys.stderr)
        return 2
    res = rig.simulate(params, friction, voltage, t_end, *initial,
                       sample_times=sample_grid(t_end, interval), rtol=args.rtol,
                       atol=args.atol, energy=True)
    out = args.out or os.path.join("out", os.path.splitext(os.path.basename(args.job))[0] + "_reference")
    write_outputs(out, res)
    print(f"stick time {res.stick_time!r} s, {len(res.events)} events; wrote {out}/")
    return 0

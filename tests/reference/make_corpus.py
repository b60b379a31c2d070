#!/usr/bin/env python3
"""The corpus of lab recordings made with the reference simulator.

Two steps (README.md, "The corpus"):

    python3 make_corpus.py clean [--out data/independent] [--only NAME ...]
        simulate the clean trajectories (minutes; committed to data/independent/)
    python3 make_corpus.py build [--clean data/independent] --out DIR
        apply the lab effects to them: DIR/*.csv and DIR/manifest.json (seconds;
        CTest does this into the build tree, fixture `reference_corpus`)

Every recording is sampled at 1 kHz; its sensed channels are read from the
clean trajectory at exactly the rig times they stand for (a delay shifts them
off the logger's grid, so those times are simulated too).
"""

import argparse
import json
import math
import os
import sys
import time

import numpy as np

import corpus_spec as cs
import lab
import rig
import rig_model as rm

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DEFAULT_CLEAN = os.path.join(REPO, "data", "independent")
STORED_RTOL, CHECK_RTOLS = 1e-12, (1e-11, 1e-13)
# A clean trajectory is "reliable" while it agrees with both check runs to
# these (0.5 % of the corpus' smallest angle noise, 2e-3 rad, and 0.2 % of its
# current noise, 0.05 A).
RELIABLE_ALPHA, RELIABLE_C = 1e-5, 1e-4


# ------------------------------------------------------------------ clean

def clean_times(sim_name):
    """Sorted distinct rig times >= 0 that the recordings of a simulation read."""
    ts = set()
    for spec in cs.recordings():
        if spec["sim"] == sim_name:
            ts.update(t for t in cs.sensed_times(spec).tolist() if t >= 0.0)
    return np.array(sorted(ts))


def simulate_clean(name, out_dir):
    sim = cs.SIMULATIONS[name]
    params, friction, voltage = cs.build_model(sim)
    ts = clean_times(name)
    t0 = time.process_time()
    runs = {}
    for rtol in (STORED_RTOL,) + CHECK_RTOLS:
        runs[rtol] = rig.simulate(params, friction, voltage, sim["t_end"], sample_times=ts,
                                  rtol=rtol, atol=rtol / 10)
    cpu = time.process_time() - t0
    stored = runs[STORED_RTOL]
    s = stored.samples
    dev_a = np.max([np.abs(runs[r].samples["alpha"] - s["alpha"]) for r in CHECK_RTOLS], axis=0)
    dev_w = np.max([np.abs(runs[r].samples["omega"] - s["omega"]) for r in CHECK_RTOLS], axis=0)
    dev_c = np.max([np.abs(runs[r].samples["c"] - s["c"]) for r in CHECK_RTOLS], axis=0)
    bad = np.nonzero((dev_a > RELIABLE_ALPHA) | (dev_c > RELIABLE_C))[0]
    reliable_until = float(ts[bad[0] - 1]) if len(bad) and bad[0] > 0 else (
        0.0 if len(bad) else float(sim["t_end"]))
    per_second = []
    for k in range(int(math.ceil(sim["t_end"]))):
        m = (ts >= k) & (ts < k + 1)
        per_second.append({"from": k, "to": k + 1, "alpha": float(dev_a[m].max()),
                           "omega": float(dev_w[m].max()), "c": float(dev_c[m].max())})
    path = os.path.join(out_dir, f"{name}.csv")
    rows = ["t,alpha,omega,c,mode"] + [
        f"{t!r},{a!r},{w!r},{c!r},{rig.MODE_NAMES[int(md)]}"
        for t, a, w, c, md in zip(ts.tolist(), s["alpha"].tolist(), s["omega"].tolist(),
                                  s["c"].tolist(), s["mode"].tolist())]
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(rows) + "\n")
    os.replace(path + ".tmp", path)
    return {"file": f"{name}.csv", "description": sim["description"],
            "model": cs.model_dict(sim), "t_end": sim["t_end"],
            "initial_state": dict(zip(("alpha", "omega", "c"), rm.paper_initial_state(voltage, params))),
            "rows": len(ts), "rtol": STORED_RTOL, "atol": STORED_RTOL / 10,
            "steps": stored.steps, "stick_time": stored.stick_time,
            "events": stored.events, "stick_episodes": stored.stick_episodes,
            "check_rtols": list(CHECK_RTOLS),
            "deviation_from_check_runs_per_second": per_second,
            "reliable_until": reliable_until,
            "reliable_thresholds": {"alpha": RELIABLE_ALPHA, "c": RELIABLE_C},
            "cpu_seconds_all_three_runs": cpu}


def cmd_clean(args):
    os.makedirs(args.out, exist_ok=True)
    index_path = os.path.join(args.out, "clean.json")
    index = {"format": "stickslip-reference-clean-1", "generator": "tests/reference/make_corpus.py clean",
             "simulations": {}}
    if os.path.exists(index_path):
        with open(index_path) as f:
            index = json.load(f)
    names = args.only or list(cs.SIMULATIONS)
    for name in names:
        if name not in cs.SIMULATIONS:
            print(f"error: --only {name}: no such simulation (have {', '.join(cs.SIMULATIONS)})",
                  file=sys.stderr)
            return 2
    for name in names:
        entry = simulate_clean(name, args.out)
        index["simulations"][name] = entry
        print(f"{name}: {entry['rows']} rows, {entry['steps']} steps, reliable until "
              f"{entry['reliable_until']} s, {entry['cpu_seconds_all_three_runs']:.1f} s CPU", flush=True)
        with open(index_path + ".tmp", "w") as f:
            json.dump(index, f, indent=1)
            f.write("\n")
        os.replace(index_path + ".tmp", index_path)
    return 0


# ------------------------------------------------------------------ build

def read_clean(path):
    """{t: (alpha, omega, c, mode)} of a clean CSV (times read back exactly)."""
    table = {}
    with open(path) as f:
        next(f)
        for line in f:
            t, a, w, c, m = line.rstrip("\n").split(",")
            table[float(t)] = (float(a), float(w), float(c), m)
    return table


def build_recording(spec, table, sim_entry):
    params, friction, voltage = cs.build_model(cs.SIMULATIONS[spec["sim"]])
    init = rm.paper_initial_state(voltage, params)
    at_rest = init + (sim_entry["events"][0]["to"],)     # held in the initial state before t = 0
    sensed = [table[t] if t >= 0.0 else at_rest for t in cs.sensed_times(spec).tolist()]
    t_rig = cs.rig_times(spec)
    v_clean = np.array([voltage(t) for t in t_rig.tolist()])
    effects = lab.Effects(**spec["effects"])
    cols, added = lab.record(cs.relative_times(spec), [x[0] for x in sensed], [x[2] for x in sensed],
                             v_clean, effects, spec["seed"], spec["name"])
    return cols, added, sensed[0], table[float(t_rig[0])]


def cmd_build(args):
    with open(os.path.join(args.clean, "clean.json")) as f:
        clean_index = json.load(f)["simulations"]
    os.makedirs(args.out, exist_ok=True)
    tables, entries = {}, []
    t0 = time.process_time()
    for spec in cs.recordings():
        sim_entry = clean_index[spec["sim"]]
        if spec["sim"] not in tables:
            tables[spec["sim"]] = read_clean(os.path.join(args.clean, sim_entry["file"]))
        cols, added, sensed0, state0 = build_recording(spec, tables[spec["sim"]], sim_entry)
        lab.write_csv(os.path.join(args.out, spec["file"]), cols)
        entries.append(cs.manifest_entry(spec, sim_entry, added, sensed0, state0,
                                         os.path.relpath(os.path.join(args.clean, sim_entry["file"]), REPO)))
    manifest = {"format": "stickslip-reference-corpus-1",
                "generator": "tests/reference/make_corpus.py build",
                "clean_trajectories": os.path.relpath(args.clean, REPO),
                "recordings": entries}
    path = os.path.join(args.out, "manifest.json")
    with open(path + ".tmp", "w") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")
    os.replace(path + ".tmp", path)
    print(f"{len(entries)} recordings in {args.out} ({time.process_time() - t0:.1f} s CPU)")
    return 0


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("clean", help="simulate the clean trajectories")
    c.add_argument("--out", default=DEFAULT_CLEAN)
    c.add_argument("--only", nargs="*", help="simulation names (default all)")
    b = sub.add_parser("build", help="make the recordings from the clean trajectories")
    b.add_argument("--clean", default=DEFAULT_CLEAN)
    b.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    return cmd_clean(args) if args.cmd == "clean" else cmd_build(args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

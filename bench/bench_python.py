"""The Python package against the C++ it wraps, run by hand on a quiet machine:

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--build build] [--rounds 5]

(or python3 on PATH after scripts/setup.sh). Measures, alternating the two
sides in each round so that a change of load hits both:

  simulate   stickslip.simulate(mu=1.0, t_a=30), the paper's 30 s run as the
             simulate job computes it (energy ledger, events, a sample every
             5 ms, a fresh simulator), against bench_simulate's
             Simulate/simulate_job/mu:1.0, which records the same; and
             simulate(energy=False, trajectory=False) against
             Simulate/fresh/mu:1.0 (events only). Per call: the median over
             the rounds of each round's mean CPU time (process_time, all
             threads) and wall time.
  sweep      stickslip.sweep("mu", 0, 3.5, 0.01, t_a=30, threads=2), the
             paper's Fig. 3 (351 points), against `stickslip run` of the same
             job (configs/paper_fig3.json with "output": {"plot": false}, as
             sweep() runs it) --threads 2, a process per run; wall time, the
             median over the rounds.
Wall times are also given as the least over the rounds: on a loaded machine
the median of wall time measures the scheduler as much as the code.

Prints the load average before and after (the machine is shared: compare
figures only from a quiet moment) and one Markdown table.
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import stickslip

ROOT = pathlib.Path(__file__).resolve().parents[1]


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def bench_cpp(binary, name, repetitions):
    """Median real and CPU time [s] per iteration of one bench_simulate benchmark."""
    p = subprocess.run([binary, f"--benchmark_filter=^{name}$", "--benchmark_format=json",
                        f"--benchmark_repetitions={repetitions}",
                        "--benchmark_report_aggregates_only=true"],
                       capture_output=True, text=True, check=True)
    rows = {b["aggregate_name"]: b for b in json.loads(p.stdout)["benchmarks"]
            if b.get("aggregate_name")}
    scale = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[rows["median"]["time_unit"]]
    return rows["median"]["real_time"] * scale, rows["median"]["cpu_time"] * scale


def bench_py(call, calls):
    """Mean wall and CPU time [s] per call over `calls` calls."""
    wall, cpu = time.perf_counter(), time.process_time()
    for _ in range(calls):
        call()
    return (time.perf_counter() - wall) / calls, (time.process_time() - cpu) / calls


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default=str(ROOT / "build"), help="the build tree")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--calls", type=int, default=20, help="simulate() calls per round")
    args = parser.parse_args()
    bench = os.path.join(args.build, "bench", "bench_simulate")
    cli = os.path.join(args.build, "cli", "stickslip")
    print(f"load average before: {load()}", flush=True)

    pairs = [
        ("simulate (job's recording)", lambda: stickslip.simulate(mu=1.0, t_a=30),
         "Simulate/simulate_job/mu:1.0"),
        ("simulate (events only)",
         lambda: stickslip.simulate(mu=1.0, t_a=30, energy=False, trajectory=False),
         "Simulate/fresh/mu:1.0"),
    ]
    results = {label: {"py": [], "cpp": []} for label, _, _ in pairs}
    for label, call, _ in pairs:
        call()  # warm-up: imports, first allocations
    for _ in range(args.rounds):
        for label, call, name in pairs:
            results[label]["py"].append(bench_py(call, args.calls))
            results[label]["cpp"].append(bench_cpp(bench, name, 3))

    with open(ROOT / "configs" / "paper_fig3.json") as f:
        job = json.load(f)
    job["output"] = {"plot": False}
    sweep_py, sweep_cli = [], []
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "fig3.json")
        with open(path, "w") as f:
            json.dump(job, f)
        for _ in range(args.rounds):
            t = time.perf_counter()
            r = stickslip.sweep("mu", 0, 3.5, 0.01, t_a=30, threads=2, progress=False)
            sweep_py.append(time.perf_counter() - t)
            assert r.ok and r.points_total == 351
            t = time.perf_counter()
            subprocess.run([cli, "run", path, "--out", os.path.join(tmp, "out"), "--threads", "2",
                            "-q"], check=True)
            sweep_cli.append(time.perf_counter() - t)
    print(f"load average after: {load()}", flush=True)

    print("\n| what | Python | C++ | Python / C++ |\n|---|---|---|---|")
    for label, _, name in pairs:
        py_cpu = statistics.median(c for _, c in results[label]["py"])
        cpp_cpu = statistics.median(c for _, c in results[label]["cpp"])
        py_wall = statistics.median(w for w, _ in results[label]["py"])
        cpp_wall = statistics.median(w for w, _ in results[label]["cpp"])
        print(f"| {label}, CPU per call (vs `{name}`) | {py_cpu * 1e3:.2f} ms | "
              f"{cpp_cpu * 1e3:.2f} ms | {py_cpu / cpp_cpu:.3f} |")
        print(f"| {label}, wall per call | {py_wall * 1e3:.2f} ms | {cpp_wall * 1e3:.2f} ms | "
              f"{py_wall / cpp_wall:.3f} |")
        py_min = min(w for w, _ in results[label]["py"])
        cpp_min = min(w for w, _ in results[label]["cpp"])
        print(f"| {label}, wall per call, least of the rounds | {py_min * 1e3:.2f} ms | "
              f"{cpp_min * 1e3:.2f} ms | {py_min / cpp_min:.3f} |")
    a, b = statistics.median(sweep_py), statistics.median(sweep_cli)
    print(f"| Fig. 3 sweep, 351 points, 2 threads, wall (vs `stickslip run`) | {a:.3f} s | "
          f"{b:.3f} s | {a / b:.3f} |")
    a, b = min(sweep_py), min(sweep_cli)
    print(f"| Fig. 3 sweep, wall, least of the rounds | {a:.3f} s | {b:.3f} s | {a / b:.3f} |")
    print(f"\nsweep rounds: Python {', '.join(f'{x:.3f}' for x in sweep_py)} s; "
          f"CLI {', '.join(f'{x:.3f}' for x in sweep_cli)} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Ctrl-C (SIGINT) stops a long sweep, ensemble or fit within about a second
and leaves the interpreter usable; a progress callback sees the work and can
stop it by raising."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import stickslip

from conftest import ROOT

# Each runs for several seconds on 2 idle cores (measured: sweep 6.4 s of
# CPU, ensemble 45 s, the fit of 128 unscreened single-shooting starts 9 s
# of CPU), so each is still running when the signal comes 1 s after it
# started.
LONG_WORK = {
    "sweep": 'stickslip.sweep("mu", 0, 3.5, 0.01, t_a=180, threads=2, progress=False, out=OUT)',
    "ensemble": 'stickslip.ensemble(10000, {"mu": {"distribution": "uniform", "lower": 0.5, '
                '"upper": 2.5}}, t_a=30, threads=2, progress=False, out=OUT)',
    "fit": 'stickslip.identify(trace="data/trace_mu10_noisy.csv", sigma_current=0.05, '
           'counts_per_rev=1000, quantizer="round", fit={"parameters": {"mu": {"initial": 2.0}, '
           '"b_m": {"initial": 7.725e-5}, "k_e": {"initial": 0.1066}}, "starts": 128, '
           '"screen_starts": 0, "method": "single_shooting"}, '
           'threads=2, progress=False)',
}

CHILD = """
import sys, time, stickslip
OUT = sys.argv[1]
print("ready", flush=True)
try:
    {work}
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), flush=True)
r = stickslip.simulate(t_a=2)
print("after", repr(r.stick_time), flush=True)
"""


@pytest.mark.parametrize("kind", sorted(LONG_WORK))
def test_sigint_stops_within_a_second(kind, tmp_path):
    code = textwrap.dedent(CHILD).replace("{work}", LONG_WORK[kind])
    child = subprocess.Popen([sys.executable, "-c", code, str(tmp_path / "out")], cwd=ROOT,
                             stdout=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        sent = time.monotonic()  # CLOCK_MONOTONIC: the same clock in both processes
        child.send_signal(signal.SIGINT)
        words = child.stdout.readline().split()
        assert words[:1] == ["interrupted"], f"the {kind} was not interrupted: {words}"
        latency = float(words[1]) - sent
        # About a second: the stop flag is polled every 20 ms by the waiting
        # thread and the budget watcher, running simulations stop within 1024
        # steps (< 1 ms) and new ones at once; the rest is a loaded machine.
        assert latency < 1.0, f"{kind} took {latency:.3f} s to stop"
        words = child.stdout.readline().split()
        # The interpreter goes on: the next call gives the usual numbers.
        assert words == ["after", repr(stickslip.simulate(t_a=2).stick_time)]
        assert child.wait(timeout=60) == 0
    finally:
        child.kill()
        child.wait()
    if kind == "sweep":
        # The journal of the finished points is kept in OUT.partial, as the CLI
        # keeps it: running the same sweep again resumes.
        assert (tmp_path / "out.partial" / "points.jsonl").exists()
        r = stickslip.sweep("mu", 0, 3.5, 0.5, t_a=2, progress=False, out=tmp_path / "other")
        assert r.ok and r.points_resumed == 0


def test_progress_callback_sees_and_stops_the_work():
    seen = []

    def progress(done, total):
        seen.append((done, total))
        if done >= 20:
            raise RuntimeError("enough")

    start = time.monotonic()
    with pytest.raises(RuntimeError, match="enough"):
        stickslip.sweep("mu", 0, 3.5, 0.01, t_a=30, threads=2, progress=progress)
    # 20 of 351 points, then a stop within the poll interval: far from the
    # whole sweep's seconds.
    assert time.monotonic() - start < 3.0
    assert seen and all(total == 351 for _, total in seen)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    assert stickslip.simulate(t_a=1).ok


def test_progress_callback_reaches_the_end():
    seen = []
    r = stickslip.ensemble(30, {"mu": {"distribution": "uniform", "lower": 0.5, "upper": 2.5}},
                           t_a=1, progress=lambda done, total: seen.append((done, total)))
    assert r.ok and seen[-1] == (30, 30)

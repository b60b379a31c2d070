"""2 000 short runs leave memory flat: the resident set size after 2 000
simulate() calls and 2 000 rejected jobs (500 run() calls, each with its
result directory, which take 20-40 ms of file work each), against after a
warm-up, in a fresh interpreter; and calls made one after another from one
Python thread keep using the same worker thread (a new one would bring a
malloc arena of its own)."""

import subprocess
import sys
import textwrap

from conftest import ROOT

CHILD = """
import os, stickslip
def threads():
    return len(os.listdir("/proc/self/task"))
base = threads()  # the interpreter's, and any its modules started (numpy's BLAS)
def rss():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
calls = {
    "simulate": lambda: stickslip.simulate(t_a=0.05),
    "run": lambda: stickslip.run({"job": "sweep", "t_a": 0.05, "output": {"plot": False},
                                  "sweep": {"parameter": "mu", "values": [0.5, 1.5]}},
                                 progress=False),
    "error": lambda: stickslip.simulate(mu=-1),
}
counts = {"simulate": 2000, "run": 500, "error": 2000}
for name, call in calls.items():
    def many(n):
        for _ in range(n):
            try:
                call()
            except stickslip.InputError:
                pass
    many(200)  # warm-up: allocator pools, caches, first-use imports
    before, threads_before = rss(), threads()
    many(counts[name])
    print(name, counts[name], before, rss(), threads_before - base, threads() - base, flush=True)
"""


def test_memory_is_flat_over_2000_runs():
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(CHILD)], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    for line in p.stdout.splitlines():
        name, calls, before, after, threads_before, threads_after = line.split()
        growth = int(after) - int(before)
        # A leak of 256 bytes a call would be 128-512 kB here; what is allowed
        # is the allocator's own slack (a few pages), measured at 0-8 kB.
        assert growth < 128 * 1024, f"{name}: RSS grew by {growth} bytes over {calls} calls"
        # Each call waits for the last to finish, so its worker is idle again
        # (a sweep's own threads end with it): no thread may be added, and
        # after the simulate() calls the package has that one worker (the
        # counts are of threads beyond those at import).
        assert threads_after == threads_before, \
            f"{name}: {threads_before} threads before {calls} calls, {threads_after} after"
        if name == "simulate":
            assert int(threads_after) == 1, f"{threads_after} worker threads after {calls} simulate() calls"

"""examples/lab_workflow.py runs as a user would run it (non-interactive
matplotlib backend) and finds what it says it finds."""

import json
import os
import re
import subprocess
import sys

from conftest import ROOT, run_cli


def test_lab_workflow(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, "examples/lab_workflow.py", "--out", str(tmp_path)],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    out = p.stdout
    for png in ("fit.png", "design.png", "refit.png"):
        assert (tmp_path / png).stat().st_size > 10_000, png
    # The recording's fit is the CLI's of configs/identify_example.json (the
    # README's): the same job through the package, the same seven digits.
    cli = run_cli(ROOT / "configs" / "identify_example.json", tmp_path / "cli")
    with open(tmp_path / "cli" / "result.json") as f:
        mu = json.load(f)["parameters"]["mu"]
    assert f"mu   = {mu['estimate']:.7g} +- {mu['std_error']:.2g}" in out, (out, cli.stderr)
    # Every refit within 3 SE of the parameters its recording was made with
    # (z-scores of a correct fit are ~N(0, 1); measured: |z| <= 0.4).
    z = [float(x) for x in re.findall(r"\(([+-][0-9.]+) SE from", out)]
    assert len(z) == 6 and all(abs(v) < 3 for v in z), z
    # The design's SEs are smaller: predicted gains 1.5-1.9 (its own Fisher
    # information); measured 1.5-1.8. A fitted SE scatters by a few per cent.
    gains = [float(x) for x in re.findall(r"(?:mu|b_m|k_e) ([0-9.]+)", out.splitlines()[-2])]
    assert len(gains) == 3 and all(g > 1.2 for g in gains), out.splitlines()[-2]

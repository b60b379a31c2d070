"""Bad input raises InputError (a ValueError) with the CLI's one-line message;
a failed simulation is a result with ok False; a run that cannot finish is a
RunError; nothing crashes the interpreter."""

import math

import numpy as np
import pytest

import stickslip

from conftest import ROOT, run_cli

# Jobs the CLI rejects (exit code 2), one per kind of check: schema, type,
# range (the library's own validation), a sweep's own checks, a data file.
BAD_JOBS = [
    {"job": "simulate", "mu": -0.5},
    {"job": "simulate", "muu": 1},
    {"job": "simulate", "l": "abc"},
    {"job": "simulate", "solver": {"rtoll": 1e-8}},
    {"job": "simulate", "voltage": {"type": "constant", "v1": 3}},
    {"job": "simulat"},
    {"job": "sweep", "sweep": {"parameter": "mu", "start": 4, "stop": 3.5, "step": 0.01}},
    {"job": "sweep", "sweep": {"parameter": "mu", "values": [1, -1]}},
    {"job": "ensemble", "ensemble": {"samples": 10, "parameters": {
        "mu": {"distribution": "normall", "mean": 1, "sd": 0.1}}}},
    {"job": "identify", "trace": "data/no_such_file.csv"},
    {"job": "optimize", "family": {"type": "sine"}},
]


@pytest.mark.parametrize("job", BAD_JOBS, ids=lambda j: j["job"] + ":" + ",".join(sorted(j)))
def test_input_error_is_the_cli_line(job, tmp_path, job_file):
    path = job_file(job)
    p = run_cli(path, tmp_path / "out", check=False)
    assert p.returncode == 2
    cli_line = p.stderr.strip()
    assert cli_line.startswith("error: ") and "\n" not in cli_line
    # run(path): the very line, without "error: ".
    with pytest.raises(stickslip.InputError) as e:
        stickslip.run(path)
    assert str(e.value) == cli_line[len("error: "):]
    assert isinstance(e.value, ValueError)
    # run(dict): the same line with the job named "job" instead of by its file
    # (its data paths resolve from base_dir, as the file's from its directory).
    line = cli_line[len("error: "):]
    prefix = f"{path}: "
    expected = "job: " + line[len(prefix):] if line.startswith(prefix) else line
    with pytest.raises(stickslip.InputError) as e:
        stickslip.run(job, base_dir=tmp_path)
    assert str(e.value) == expected
    assert not (tmp_path / "out").exists()


def test_keyword_functions_raise_the_cli_message():
    with pytest.raises(stickslip.InputError, match=r"^simulate: mu = -1: must be >= 0$"):
        stickslip.simulate(mu=-1)
    with pytest.raises(stickslip.InputError, match=r'unknown key "muu" \(did you mean "mu"\?\)'):
        stickslip.simulate(muu=1)
    with pytest.raises(stickslip.InputError, match=r"^sweep: sweep.values\[1\]: mu = -1: must be >= 0$"):
        stickslip.sweep("mu", values=[1, -1])
    with pytest.raises(stickslip.InputError) as e:
        stickslip.identify(trace=ROOT / "data" / "no_such.csv")
    assert "file not found" in e.value.message


@pytest.mark.parametrize("value, field", [(math.nan, "mu"), (math.inf, "mu"),
                                          ({1, 2}, "mu"), (object(), "mu")])
def test_values_json_cannot_hold(value, field):
    with pytest.raises(stickslip.InputError, match=f"^simulate: .*{field}"):
        stickslip.simulate(mu=value)


def test_numpy_values_are_numbers():
    r = stickslip.simulate(mu=np.float64(1.0), t_a=np.int64(1), v1=np.array(4.0))
    assert r.ok and r.scenario["t_a"] == 1


def test_trace_arrays_are_checked():
    with pytest.raises(stickslip.InputError, match='column "angle" has 2 values, column "t" 3'):
        stickslip.identify(trace={"t": [0, 1, 2], "angle": [0, 1]})
    with pytest.raises(stickslip.InputError, match='no column "t"'):
        stickslip.identify(trace={"current": [0, 1, 2]})
    # A NaN in the data is the CLI's message, naming the line of the written
    # file (the header is line 1) but not the private file's path.
    with pytest.raises(stickslip.InputError) as e:
        stickslip.identify(trace={"t": [0.0, 0.001, 0.002], "current": [1.0, math.nan, 1.0]})
    assert '<arrays>/trace_0.csv:3: column "current": "nan" is not a finite number' in str(e.value)


def test_failed_simulation_is_a_result():
    r = stickslip.simulate(t_a=30, solver={"max_steps": 100})
    assert r.ok is False and "step limit reached" in r.message
    assert repr(r).startswith("<SimulationResult FAILED")
    s = stickslip.sweep("mu", values=[1.0], t_a=30, solver={"max_steps": 100}, progress=False)
    assert s.ok is False and s.failed_points == 1 and s.points.ok.tolist() == [0]


def test_limits_are_a_run_error():
    with pytest.raises(stickslip.RunError, match="stopped: limits.max_steps = 1000 reached"):
        stickslip.sweep("mu", 0, 3.5, 0.5, limits={"max_steps": 1000}, progress=False)
    assert stickslip.simulate(t_a=0.5).ok  # and the interpreter goes on


def test_bad_arguments():
    with pytest.raises(stickslip.InputError, match=r"threads = -1: must be an integer in \[0, 4096\]"):
        stickslip.sweep("mu", values=[1], threads=-1)
    with pytest.raises(stickslip.InputError, match="progress = 'yes'"):
        stickslip.sweep("mu", values=[1], progress="yes")
    with pytest.raises(stickslip.InputError, match="must be a dict"):
        stickslip.run([1, 2])
    with pytest.raises(stickslip.InputError, match="not a keyword"):
        stickslip.simulate(job="sweep")


def test_out_refuses_a_directory_it_did_not_make(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    with pytest.raises(stickslip.InputError, match="is not a stickslip result directory.*refusing to replace it"):
        stickslip.run({"job": "simulate", "t_a": 0.1}, out=tmp_path / "mine")
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep me"


def test_validate():
    assert stickslip.validate({"job": "simulate"}).startswith("simulate, t_a = 30 s, mu = 1")
    with pytest.raises(stickslip.InputError, match="unknown job kind"):
        stickslip.validate({"job": "nope"})

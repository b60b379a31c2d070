"""The package gives the CLI's numbers bit for bit: every number of result.json
(but wall_seconds) and every cell of every CSV file, on the shipped jobs that
run in seconds (the 10 000-sample ensembles shortened to a few hundred
samples), through run(path), run(dict) and the keyword functions."""

import json

import numpy as np
import pytest

import stickslip

from conftest import ROOT, assert_same_json, assert_same_result, assert_same_table, read_csv, run_cli

CONFIGS = ROOT / "configs"

# Shipped jobs of at most a few seconds on 2 cores (paper_fig3: 351 points).
QUICK = ["paper_simulate", "paper_fig3", "synthesize_mu08_sine", "synthesize_mu10_noisy",
         "synthesize_mu15_fourier", "identify_example", "design_dopt_sine"]
# Shipped ensembles, shortened: N samples (a multiple of a qmc job's replicates).
ENSEMBLES = {"ensemble_mu_uniform": 200, "ensemble_mu_lognormal_qmc": 64,
             "ensemble_friction_field": 100, "ensemble_random_voltage": 100}


def load(name):
    with open(CONFIGS / f"{name}.json") as f:
        return json.load(f)


@pytest.mark.parametrize("name", QUICK)
def test_run_path_equals_cli(name, tmp_path):
    run_cli(CONFIGS / f"{name}.json", tmp_path / "cli")
    result = stickslip.run(CONFIGS / f"{name}.json", progress=False)
    assert_same_result(tmp_path / "cli", result)


@pytest.mark.parametrize("name", ["paper_simulate", "identify_example", "synthesize_mu10_noisy"])
def test_run_dict_equals_cli(name, tmp_path):
    # A dict job's data paths resolve from base_dir, as a job file's from its directory.
    run_cli(CONFIGS / f"{name}.json", tmp_path / "cli")
    result = stickslip.run(load(name), base_dir=CONFIGS, progress=False)
    assert_same_result(tmp_path / "cli", result)


@pytest.mark.parametrize("name", sorted(ENSEMBLES))
def test_ensemble_equals_cli(name, tmp_path, job_file):
    job = load(name)
    job["ensemble"]["samples"] = ENSEMBLES[name]
    run_cli(job_file(job), tmp_path / "cli")
    assert_same_result(tmp_path / "cli", stickslip.run(job, progress=False))


def test_out_writes_the_cli_directory(tmp_path):
    # With out=, the result directory is the CLI's: the same files, the same bytes
    # (result.json but its wall_seconds).
    run_cli(CONFIGS / "synthesize_mu10_noisy.json", tmp_path / "cli")
    result = stickslip.run(CONFIGS / "synthesize_mu10_noisy.json", out=tmp_path / "py")
    assert result["directory"] == str((tmp_path / "py").resolve())
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == names
    for n in names:
        if n not in ("result.json", ".stickslip-dir"):
            assert (tmp_path / "cli" / n).read_bytes() == (tmp_path / "py" / n).read_bytes(), n


def test_simulate_equals_cli_simulate_job(tmp_path, job_file):
    # simulate() runs libsim without files; its numbers must be the simulate job's.
    keys = dict(mu=1.0, t_a=30, v0=4, v1=4, omega_v=30, solver={"method": "dop853", "rtol": 1e-10})
    run_cli(job_file({"job": "simulate", **keys}), tmp_path / "cli")
    r = stickslip.simulate(**keys)
    with open(tmp_path / "cli" / "result.json") as f:
        expected = json.load(f)
    assert_same_json(expected, r.to_dict())
    for stem in ("trajectory", "events", "stick_episodes"):
        assert_same_table(read_csv(tmp_path / "cli" / f"{stem}.csv"), r.tables[stem], stem)


@pytest.mark.parametrize("keys", [
    dict(mu=2.5, t_a=5, c_v=20.0, sensitivity=True),                 # viscous ledger term, estimate
    dict(friction_field={"x": [0.0033], "mu": [1.0, 2.0]}, t_a=3, every_step=True),
    dict(voltage={"type": "fourier", "v0": 3, "omega_v": 20, "a": [1], "b": [2]}, t_a=3,
         v_stribeck=0.01, mu_static=1.3, sample_interval=0.01),
    dict(mu=1.0, t_a=2, solver={"max_steps": 50}),                   # a failed run: ok False
])
def test_simulate_variants_equal_cli(keys, tmp_path, job_file):
    job = {"job": "simulate"}
    own = {k: keys.pop(k) for k in ("sample_interval", "every_step") if k in keys}
    job.update(keys)
    if own:
        job["output"] = own
    p = run_cli(job_file(job), tmp_path / "cli", check=False)
    assert p.returncode in (0, 1), p.stderr
    r = stickslip.simulate(**own, **keys)
    with open(tmp_path / "cli" / "result.json") as f:
        expected = json.load(f)
    assert_same_json(expected, r.to_dict())
    assert r.ok == (p.returncode == 0)
    for stem in ("trajectory", "events", "stick_episodes"):
        assert_same_table(read_csv(tmp_path / "cli" / f"{stem}.csv"), r.tables[stem], stem)


def test_keyword_functions_equal_their_jobs(tmp_path, job_file):
    # Each keyword function is its job: the same numbers as the CLI on the
    # job written by hand from the keywords (output.plot false: no PNGs
    # without out=).
    trace = str(ROOT / "data" / "trace_mu10_noisy.csv")
    runs = [
        (stickslip.sweep("mu", 0.5, 1.5, 0.25, t_a=5, check_convergence=True, progress=False),
         {"job": "sweep", "t_a": 5, "output": {"plot": False},
          "sweep": {"parameter": "mu", "start": 0.5, "stop": 1.5, "step": 0.25,
                    "check_convergence": True}}),
        (stickslip.ensemble(50, {"mu": {"distribution": "uniform", "lower": 0.5, "upper": 2.5}},
                            t_a=5, progress=False),
         {"job": "ensemble", "t_a": 5, "output": {"plot": False},
          "ensemble": {"samples": 50, "parameters": {"mu": {"distribution": "uniform",
                                                            "lower": 0.5, "upper": 2.5}}}}),
        (stickslip.synthesize(sample_rate=200, sigma_current=0.05, counts_per_rev=1000, t_a=1,
                              record_voltage=True),
         {"job": "synthesize", "t_a": 1,
          "synthesize": {"sample_rate": 200, "sigma_current": 0.05, "counts_per_rev": 1000,
                         "voltage": True}}),
        (stickslip.identify(trace=trace, sigma_current=0.05, counts_per_rev=1000,
                            quantizer="round", progress=False),
         {"job": "identify", "trace": trace, "sigma_current": 0.05, "counts_per_rev": 1000,
          "quantizer": "round", "output": {"plot": False}}),
    ]
    for k, (result, job) in enumerate(runs):
        out = tmp_path / f"cli_{k}"
        run_cli(job_file(job, f"{k}.json"), out)
        assert_same_result(out, result.to_dict())


def test_identify_from_arrays_equals_from_path():
    # A DataFrame read exactly (float_precision="round_trip"), a dict of arrays
    # and read_trace() are written with the CLI's number format: the same fit.
    pandas = pytest.importorskip("pandas")
    path = ROOT / "data" / "trace_mu10_noisy.csv"
    keys = dict(sigma_current=0.05, counts_per_rev=1000, quantizer="round",
                fit={"parameters": ["mu", "b_m", "k_e"]}, progress=False)
    from_path = stickslip.identify(trace=path, **keys)
    frame = pandas.read_csv(path, float_precision="round_trip")
    for trace in (frame, {c: frame[c].to_numpy() for c in frame.columns},
                  stickslip.read_trace(path)):
        r = stickslip.identify(trace=trace, **keys)
        assert_same_json(from_path["parameters"], r["parameters"])
        assert_same_table(dict(from_path.fit), r.fit)
    assert from_path.ok and from_path.estimates["mu"] == pytest.approx(1.0, abs=3e-3)


def test_read_trace_reads_the_cli_numbers():
    # read_trace uses the identify job's reader: strtod, correctly rounded, so
    # the same doubles as Python's float() on each field.
    path = ROOT / "data" / "trace_mu15_fourier.csv"
    expected = {k: v for k, v in read_csv(path).items()}
    table = stickslip.read_trace(path)
    assert_same_table(expected, table)
    assert np.all(np.diff(table.t) > 0)

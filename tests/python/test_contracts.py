"""dtype and shape contracts of the results, and their printing and conversion."""

import json
import subprocess

import numpy as np
import pytest

import stickslip

from conftest import CLI, ROOT


@pytest.fixture(scope="module")
def paper_run():
    return stickslip.simulate(mu=1.0, t_a=30)


def test_simulate_arrays(paper_run):
    r = paper_run
    tr = r.trajectory
    # t = 0, 0.005, ..., 30: 30 / 0.005 + 1 rows (the job's default sample_interval).
    assert tr.rows == 6001 and tr.columns == ["t", "alpha", "omega", "c", "v", "mode"]
    for name in ("t", "alpha", "omega", "c", "v"):
        assert tr[name].dtype == np.float64 and tr[name].shape == (6001,)
    assert tr.t[0] == 0.0 and tr.t[-1] == 30.0
    assert tr.mode.dtype.kind == "U" and set(tr.mode) <= {"slip+", "slip-", "stick"}
    # Stick means alpha frozen and omega exactly 0 (no regularised friction).
    stuck = tr.mode == "stick"
    assert stuck.any() and np.all(tr.omega[stuck] == 0.0)
    ep = r.episodes
    assert ep.columns == ["start", "end", "alpha"] and ep.start.dtype == np.float64
    assert np.all(ep.end >= ep.start) and np.all(ep.start[1:] >= ep.end[:-1])
    # stick_time is the sum of the episodes' lengths, as result.json says (up
    # to the order of summation: 1e-12 relative).
    assert r.stick_time == pytest.approx(float(np.sum(ep.end - ep.start)), rel=1e-12)
    ev = r.events
    # Every episode begins with a stick onset (or with the start in stick).
    onsets = int(np.sum(ev.kind == "stick_onset")) + int(ev.to[0] == "stick")
    assert ep.rows == onsets > 100
    assert ev.columns == ["t", "kind", "from", "to", "alpha", "omega", "c"]
    assert ev.kind[0] == "start" and ev.rows == r.num_events + 1
    assert set(ev.kind) <= {"start", "stick_onset", "stick_exit", "reversal",
                            "same_direction_restart"}
    assert isinstance(r.reversals, int) and r.reversal_times.dtype == np.float64
    assert r.reversal_times.shape == (r.reversals,)
    assert set(r.energy) == {"input", "resistive", "damping", "friction", "delta_kinetic",
                             "delta_magnetic", "residual", "relative_residual"}
    # The ledger balances to integration error (~1e-11 relative at rtol 1e-10).
    assert abs(r.energy["relative_residual"]) < 1e-8
    assert r.final_state["mode"] in ("slip+", "slip-", "stick")
    assert r.ok and r.t_end == 30.0 and r.message


def test_simulate_without_energy_or_trajectory(paper_run):
    # Recording never changes a run's numbers (libsim's contract).
    r = stickslip.simulate(mu=1.0, t_a=30, energy=False, trajectory=False)
    assert r.energy is None and r.trajectory.rows == 0
    # (rhs_evaluations differ: the ledger's quadrature evaluates the field too)
    assert r.stick_time == paper_run.stick_time and r.stats["steps"] == paper_run.stats["steps"]
    assert np.array_equal(r.events.t, paper_run.events.t)


def test_to_dict_is_plain_and_independent(paper_run):
    d = paper_run.to_dict()
    json.dumps({k: v for k, v in d.items() if k != "tables"})  # result.json's layout
    assert d["stick_episodes"][0] == {"start": paper_run.episodes.start[0],
                                      "end": paper_run.episodes.end[0],
                                      "alpha": paper_run.episodes.alpha[0]}
    assert d["reversals"] == paper_run.reversals and len(d["events"]) == paper_run.events.rows
    d["tables"]["trajectory"]["t"][0] = 99.0
    assert paper_run.trajectory.t[0] == 0.0


def test_repr_is_readable(paper_run):
    text = repr(paper_run)
    # The stick time printed in full (repr of the double: the shortest text
    # that reads back to it), and the README's figure for this run.
    assert text.startswith(f"<SimulationResult ok: stick time {paper_run.stick_time!r} s in "
                           f"{paper_run.episodes.rows} episodes")
    assert f'"stick_time": {paper_run.stick_time!r}' in (ROOT / "README.md").read_text()
    assert "trajectory (6001 rows)" in text
    table = repr(paper_run.trajectory)
    assert table.splitlines()[0] == "Table 'trajectory': 6001 rows x 6 columns"
    assert "... 5996 more rows" in table


def test_sweep_tables():
    r = stickslip.sweep("mu", 0.5, 1.5, 0.25, t_a=2, progress=False)
    p = r.points
    assert r.parameters == ["mu"] and r.shape == [5] and r.points_total == 5
    assert p.columns == ["index", "mu", "stick_time", "ok", "stick_episodes", "reversals", "steps"]
    for name in ("index", "ok", "stick_episodes", "reversals", "steps"):
        assert p[name].dtype == np.int64
    assert p.mu.tolist() == [0.5, 0.75, 1.0, 1.25, 1.5]  # shortest decimals, as the CLI
    assert r.stick_time.dtype == np.float64 and r.stick_time.shape == (5,)
    assert r.values["mu"] is p.mu and r.grid().shape == (5,)
    # A 2-D grid: the last axis fastest.
    g = stickslip.sweep(grid=[{"parameter": "mu", "values": [1, 2]},
                              {"parameter": "v1", "values": [3, 4, 5]}], t_a=1, progress=False)
    assert g.shape == [2, 3] and g.grid().shape == (2, 3)
    assert g.points.v1.tolist() == [3, 4, 5, 3, 4, 5]


def test_ensemble_tables():
    r = stickslip.ensemble(40, {"mu": {"distribution": "uniform", "lower": 0.5, "upper": 2.5}},
                           t_a=2, progress=False)
    s = r.sample_table
    assert s.columns == ["index", "mu", "stick_time", "episodes", "reversals", "ok"]
    assert s.rows == 40 and s.index.tolist() == list(range(40))
    assert s.mu.dtype == np.float64 and s.episodes.dtype == np.int64
    assert r.episode_table.columns == ["sample", "start", "end", "length", "position"]
    assert r.episode_table.rows == int(s.episodes.sum())
    assert r.convergence.columns == ["n", "mean", "ci95_low", "ci95_high"]
    assert r.stick_time["count"] == 40
    assert r.stick_time["mean"] == pytest.approx(float(np.mean(s.stick_time)), rel=1e-12)


def test_synthesize_trace_and_recipe():
    r = stickslip.synthesize(sample_rate=100, sigma_current=0.05, t_a=1, record_voltage=True)
    # t_i = i / rate, i = 0 ... t_a * rate: 101 samples.
    assert r.samples == 101 and r.trace.rows == 101
    assert r.trace.columns == ["t", "current", "angle", "voltage"]
    assert r.recipe["format"] == "stickslip-trace-recipe-1"
    frame = r.trace.to_pandas()
    assert list(frame.columns) == r.trace.columns and len(frame) == 101


def test_identify_result_fields():
    r = stickslip.identify(trace=ROOT / "data" / "trace_mu10_noisy.csv", sigma_current=0.05,
                           counts_per_rev=1000, quantizer="round", progress=False)
    assert r.ok and set(r.estimates) >= {"mu", "b_m", "k_e"}
    assert r.correlation.shape == (len(r.correlation_names),) * 2
    assert np.allclose(np.diag(r.correlation), 1.0)
    assert r.fit.columns == ["t", "current", "current_fit", "current_residual", "angle",
                             "angle_fit", "angle_residual"]
    assert r.fit.rows == 1001
    assert np.array_equal(r.fit.current_residual, r.fit.current - r.fit.current_fit)


def test_params_match_the_cli():
    rows = stickslip.params()
    out = subprocess.run([CLI, "params"], capture_output=True, text=True, check=True).stdout
    lines = out.splitlines()
    cli_names = [line.split()[0] for line in lines[1:lines.index("")]]
    assert [p.name for p in rows] == cli_names
    mu = next(p for p in rows if p.name == "mu")
    assert mu.default == 1.0 and mu.lower == 0.0 and not mu.strictly_positive
    l_ = rows[0]
    assert l_.name == "l" and l_.unit == "H" and l_.default == 1.88e-4 and l_.strictly_positive
    assert next(p for p in rows if p.name == "c0").default == "v(0)/r"
    assert repr(rows).splitlines()[0].split() == ["name", "unit", "default", "bounds", "description"]


def test_table_behaves_as_a_dict_of_arrays():
    t = stickslip.Table({"t": [0.0, 1.0], "mode": ["slip+", "stick"]}, "x")
    assert isinstance(t, dict) and t.rows == 2 and t.t.dtype == np.float64
    assert t.mode.dtype.kind == "U" and t["mode"][1] == "stick"
    with pytest.raises(AttributeError, match="no column 'v'"):
        t.v
    assert stickslip.Table({"mode": []}).mode.dtype.kind == "U"

"""Threads as in the CLI (threads=, its --threads): the numbers do not depend
on them, bit for bit."""

import numpy as np

import stickslip

from conftest import ROOT, assert_same_json, assert_same_table


def test_sweep_same_for_1_and_2_threads():
    one = stickslip.sweep("mu", 0.4, 3.0, 0.1, t_a=10, threads=1, progress=False)
    two = stickslip.sweep("mu", 0.4, 3.0, 0.1, t_a=10, threads=2, progress=False)
    assert one.scenario["sweep"]["threads"] == 1 and two.scenario["sweep"]["threads"] == 2
    assert_same_table(dict(one.points), two.points)
    assert_same_json(one["points"], two["points"])


def test_ensemble_same_for_1_and_2_threads():
    keys = dict(samples=64, parameters={"mu": {"distribution": "lognormal", "median": 1.2,
                                               "sigma_log": 0.3}},
                method="qmc", replicates=8, t_a=5, progress=False)
    one = stickslip.ensemble(threads=1, **keys)
    two = stickslip.ensemble(threads=2, **keys)
    assert_same_json(one.statistics, two.statistics)
    for stem in ("samples", "episodes", "convergence"):
        assert_same_table(dict(one.tables[stem]), two.tables[stem], stem)


def test_fit_same_for_1_and_2_threads():
    keys = dict(trace=ROOT / "data" / "trace_mu08_sine.csv", sigma_current=0.02,
                fit={"parameters": ["mu", "b_m"], "starts": 2}, progress=False)
    one = stickslip.identify(threads=1, **keys)
    two = stickslip.identify(threads=2, **keys)
    assert one.ok and two.ok
    assert_same_json(one["parameters"], two["parameters"])
    assert np.array_equal(one.fit.current_fit, two.fit.current_fit)

"""Checks of the corpus of lab recordings (make_corpus.py build) and of lab.py.

Run: STICKSLIP_REFERENCE_CORPUS=DIR /usr/bin/python3 -m unittest -v test_corpus
after `make_corpus.py build --out DIR` (CTest: fixture reference_corpus).

The recordings are checked against the clean trajectories by rig times the
test works out itself (first sample's rig time + i / rate - delay, looked up
in the clean table), not by the generator's index arithmetic.
"""

import bisect
import json
import math
import os
import unittest

import numpy as np

import corpus_spec as cs
import lab
import make_corpus as mc
import rig
import rig_model as rm

CORPUS = os.environ.get("STICKSLIP_REFERENCE_CORPUS", "")
# Sample statistics of N = 5001 .. 20001 Gaussian draws: the sd estimate has
# relative sd 1/sqrt(2N) and the mean sd sigma/sqrt(N); 5 of those is a false
# alarm rate of ~6e-7 per check.
Z = 5.0


def load_manifest():
    if not CORPUS or not os.path.exists(os.path.join(CORPUS, "manifest.json")):
        raise RuntimeError(f"STICKSLIP_REFERENCE_CORPUS = {CORPUS!r}: no manifest.json (run "
                           "make_corpus.py build --out DIR first; CTest: fixture reference_corpus)")
    with open(os.path.join(CORPUS, "manifest.json")) as f:
        return json.load(f)


def read_recording(entry):
    with open(os.path.join(CORPUS, entry["file"])) as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",")
    return header, {k: data[:, i] for i, k in enumerate(header)}


class Clean:
    """A clean trajectory table looked up by rig time (nearest row, within 1e-12 s)."""

    def __init__(self, path):
        self.t, rows = [], []
        with open(path) as f:
            next(f)
            for line in f:
                t, a, w, c, m = line.strip().split(",")
                self.t.append(float(t))
                rows.append((float(a), float(w), float(c)))
        self.rows = np.array(rows)

    def at(self, times, initial):
        out = []
        for t in times:
            if t < -1e-12:
                out.append(initial)
                continue
            j = bisect.bisect_left(self.t, t - 1e-12)
            if j >= len(self.t) or abs(self.t[j] - t) > 1e-12:
                raise AssertionError(f"rig time {t!r} not in the clean trajectory")
            out.append(self.rows[j])
        return np.array(out)


class Corpus(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.manifest = load_manifest()
        cls.entries = {e["name"]: e for e in cls.manifest["recordings"]}
        cls.clean = {}

    def clean_for(self, entry):
        path = os.path.join(mc.REPO, entry["truth"]["clean_trajectory"])
        if path not in self.clean:
            self.clean[path] = Clean(path)
        return self.clean[path]

    def expected(self, entry):
        """(sensed rows alpha, omega, c; clean voltage) for every sample."""
        truth, eff = entry["truth"], entry["effects"]
        n, rate = entry["samples"], entry["sample_rate"]
        t_rig = truth["rig_time_of_first_sample"] + np.arange(n) / rate
        init = rm.paper_initial_state(rm.voltage_from_dict(truth["model"]["voltage"]),
                                      rm.Params(**truth["model"]["params"]))
        sensed = self.clean_for(entry).at(t_rig - eff["delay"], init)
        v = rm.voltage_from_dict(truth["model"]["voltage"])
        return sensed, np.array([v(t) for t in t_rig])

    def test_manifest_lists_every_case_with_five_seeds(self):
        cases = {}
        for e in self.manifest["recordings"]:
            cases.setdefault(e["case"], []).append(e["seed"])
        for case in ("base", "a_encoder", "b_current_offset", "c_delay", "d_unknown_start",
                     "e_time_origin", "f_viscous_cart", "g_static_friction", "h_voltage_noise",
                     "i_gain_spikes", "j_combined", "chaos_mu25_10s_gauss", "chaos_mu25_20s_encoder",
                     "stribeck", "field"):
            self.assertEqual(sorted(cases[case]), [1, 2, 3, 4, 5], case)
        for case in ("exact_mu25_10s", "exact_mu06_10s"):
            self.assertIn(case, cases)

    def test_files_and_time_columns(self):
        for e in self.manifest["recordings"]:
            with self.subTest(recording=e["name"]):
                header, cols = read_recording(e)
                self.assertEqual(header, e["columns"])
                self.assertEqual(len(cols["t"]), e["samples"])
                dt = np.diff(cols["t"])
                # Spacing 1 / rate up to the rounding of t0 + i / rate (100 s: 1.4e-14).
                np.testing.assert_allclose(dt, 1.0 / e["sample_rate"], rtol=0, atol=1e-12)
                self.assertEqual(cols["t"][0], e["effects"]["time_origin"])
                self.assertEqual(e["truth"]["time_column_minus_rig_time"],
                                 e["effects"]["time_origin"] - e["truth"]["rig_time_of_first_sample"])

    def test_channels_are_the_clean_trajectory_plus_the_stated_effects(self):
        for e in self.manifest["recordings"]:
            with self.subTest(recording=e["name"]):
                self.check_channels(e)

    def check_channels(self, e):
        eff, truth = e["effects"], e["truth"]
        _, cols = read_recording(e)
        sensed, v_clean = self.expected(e)
        n = e["samples"]
        # Current: gain c + offset + noise (+ listed spikes).
        resid = cols["current"] - (eff["current_gain"] * sensed[:, 2] + eff["current_offset"])
        spikes = truth["spikes"]
        if spikes["index"]:
            # Each listed spike is there with its size (to the noise), and
            # nowhere else is a residual beyond 6 sigma.
            np.testing.assert_allclose(resid[spikes["index"]], spikes["size"], atol=6 * eff["sigma_current"])
            resid = np.delete(resid, spikes["index"])
        self.assert_noise(resid, eff["sigma_current"], "current")
        # Angle.
        alpha = sensed[:, 0] + eff["angle_offset"]
        if eff["counts_per_rev"]:
            q = 2 * math.pi / eff["counts_per_rev"]
            counts = cols["angle"] / q
            # Integer counts (the CSV keeps 17 digits: relative rounding 1e-16).
            np.testing.assert_allclose(counts, np.round(counts), rtol=0, atol=1e-9)
            # floor: reading <= angle < reading + q; round: |reading - angle|
            # <= q / 2 (sigma_angle = 0 for the encoder records), to the
            # rounding of q k (1e-13 rad at 1e3 rad).
            low = 0.0 if eff["quantizer"] == "floor" else 0.5 * q
            self.assertIn(eff["quantizer"], ("floor", "round"))
            self.assertTrue(np.all(cols["angle"] - low <= alpha + 1e-12))
            self.assertTrue(np.all(alpha < cols["angle"] - low + q + 1e-12))
            self.assertEqual(eff["sigma_angle"], 0.0)
        else:
            self.assert_noise(cols["angle"] - alpha, eff["sigma_angle"], "angle")
        # Voltage: the clean v at the rig times, plus its noise.
        self.assert_noise(cols["voltage"] - v_clean, eff["sigma_voltage"], "voltage")
        # The manifest's state at the first sample is the clean trajectory's.
        first = self.clean_for(e).at([truth["rig_time_of_first_sample"]], None)[0]
        st = truth["state_at_first_sample"]
        self.assertEqual((st["alpha"], st["omega"], st["c"]), tuple(first))
        self.assertEqual(truth["sensed_state_at_first_sample"]["c"], sensed[0, 2])

    def assert_noise(self, resid, sigma, what):
        if sigma == 0:
            # Exact channels: the CSV's shortest round-trip numbers give
            # back the doubles; only gain/offset arithmetic rounds (1e-14 A).
            self.assertLess(np.max(np.abs(resid)), 1e-12, what)
            return
        n = len(resid)
        self.assertLess(abs(np.mean(resid)), Z * sigma / math.sqrt(n), what)
        self.assertLess(abs(np.std(resid) / sigma - 1), Z / math.sqrt(2 * n), what)

    def test_delay_is_present(self):
        # Against the undelayed clean current, a 2 ms delay leaves a residual
        # far above the 0.05 A noise: the sine drive alone moves c at up to
        # A w_v ~ 13 A x 30/s ~ 400 A/s, i.e. ~0.8 A in 2 ms.
        e = self.entries["c_delay_s1"]
        _, cols = read_recording(e)
        undelayed = self.clean_for(e).at(np.arange(e["samples"]) / e["sample_rate"], None)
        self.assertGreater(np.std(cols["current"] - undelayed[:, 2]), 4 * e["effects"]["sigma_current"])

    def test_seeds_give_independent_noise(self):
        a, b = (read_recording(self.entries[f"base_s{k}"])[1]["current"] for k in (1, 2))
        sensed, _ = self.expected(self.entries["base_s1"])
        ra, rb = a - sensed[:, 2], b - sensed[:, 2]
        corr = np.mean(ra * rb) / (np.std(ra) * np.std(rb))
        self.assertLess(abs(corr), Z / math.sqrt(len(ra)))

    def test_shifted_voltage_is_the_rig_voltage_in_the_record_clock(self):
        e = self.entries["d_unknown_start_s1"]
        v_local = rm.voltage_from_dict(e["truth"]["voltage_from_first_sample"])
        _, cols = read_recording(e)
        # sin(w (t + t0)) written as a cos + b sin: equal to rounding (1e-14 V).
        np.testing.assert_allclose([v_local(t) for t in cols["t"]], cols["voltage"], atol=1e-12)
        self.assertEqual(e["truth"]["rig_time_of_first_sample"], 2.0)
        scen = e["truth"]["stickslip_scenario"]
        self.assertEqual((scen["alpha0"], scen["omega0"], scen["c0"]),
                         tuple(e["truth"]["state_at_first_sample"][k] for k in ("alpha", "omega", "c")))

    def test_chaotic_records_say_how_long_they_are_reliable(self):
        # mu = 2.5 is chaotic (deviations grow ~e^{3 t}): the rtol 1e-11 /
        # 1e-12 / 1e-13 runs part beyond 1e-5 rad within 20 s; the regular
        # mu = 1.5 record agrees throughout.
        self.assertLess(self.entries["chaos_mu25_20s_gauss_s1"]["truth"]["reliable_for"], 20.0)
        self.assertEqual(self.entries["base_s1"]["truth"]["reliable_for"], 5.0)


class Lab(unittest.TestCase):
    def test_quantizers(self):
        q = 2 * math.pi / 1000
        x = np.array([-1.5 * q, -0.4 * q, 0.0, 0.4 * q, 0.6 * q, 2.5001 * q])
        np.testing.assert_allclose(lab.quantize(x, 1000, "floor") / q, [-2, -1, 0, 0, 0, 2])
        np.testing.assert_allclose(lab.quantize(x, 1000, "round") / q, [-2, 0, 0, 0, 1, 3])

    def test_noise_is_reproducible_and_standard_normal(self):
        a = lab.Noise(3, "x").normal(20000)
        self.assertTrue(np.array_equal(a, lab.Noise(3, "x").normal(20000)))
        self.assertFalse(np.array_equal(a, lab.Noise(3, "y").normal(20000)))
        self.assertLess(abs(a.mean()), Z / math.sqrt(len(a)))
        self.assertLess(abs(a.std() - 1), Z / math.sqrt(2 * len(a)))

    def test_delay_and_origin_columns(self):
        eff = lab.Effects(time_origin=100.0)
        cols, _ = lab.record(np.arange(3) / 1000, [1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0],
                             eff, 1, "t")
        np.testing.assert_array_equal(cols["t"], 100.0 + np.arange(3) / 1000)
        np.testing.assert_array_equal(cols["current"], [4.0, 5.0, 6.0])
        np.testing.assert_array_equal(cols["angle"], [1.0, 2.0, 3.0])


class CleanTrajectories(unittest.TestCase):
    def test_committed_trajectory_is_what_the_simulator_makes(self):
        # The friction-field trajectory simulated again at the stored rtol:
        # the same code gives the same doubles up to the platform's rounding
        # in numpy's small dot products (non-chaotic flow: no growth beyond
        # ~1e-12); 1e-9 asserted.
        with open(os.path.join(mc.DEFAULT_CLEAN, "clean.json")) as f:
            entry = json.load(f)["simulations"]["field"]
        table = Clean(os.path.join(mc.DEFAULT_CLEAN, entry["file"]))
        params, friction, voltage = cs.build_model(cs.SIMULATIONS["field"])
        res = rig.simulate(params, friction, voltage, entry["t_end"], sample_times=table.t,
                           rtol=entry["rtol"], atol=entry["atol"])
        np.testing.assert_allclose(res.samples["alpha"], table.rows[:, 0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.samples["c"], table.rows[:, 2], rtol=0, atol=1e-9)

    def test_committed_size(self):
        total = sum(os.path.getsize(os.path.join(mc.DEFAULT_CLEAN, f))
                    for f in os.listdir(mc.DEFAULT_CLEAN))
        self.assertLess(total, 15e6)


if __name__ == "__main__":
    unittest.main()

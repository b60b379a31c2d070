"""What the corpus holds: the clean simulations, the recordings made from them,
and the manifest entry of each recording (README.md, "The corpus" and
"Manifest"). make_corpus.py runs it; test_corpus.py checks its output.
"""

import math
from dataclasses import fields

import numpy as np

import lab
import rig_model as rm

PAPER_SINE = {"type": "sine", "v0": 4.0, "v1": 4.0, "omega_v": 30.0}
RATE = 1000.0                  # samples per second of every recording
SEEDS = (1, 2, 3, 4, 5)
SIGMA_C = 0.05                 # current sensor noise [A]
GAUSS = {"sigma_angle": 2e-3}  # angle noise of the non-encoder records [rad]
ENCODER = {"counts_per_rev": 1000, "quantizer": "floor"}

SIMULATIONS = {
    "mu15": {"description": "paper set-up, mu = 1.5: regular stick-slip",
             "params": {}, "friction": {"mu": 1.5}, "voltage": PAPER_SINE, "t_end": 7.0},
    "mu15_cv2": {"description": "mu = 1.5 with viscous cart friction c_v = 2 N s/m",
                 "params": {"c_v": 2.0}, "friction": {"mu": 1.5}, "voltage": PAPER_SINE, "t_end": 5.0},
    "mu15_static": {"description": "mu_k = 1.5, mu_s = 1.3 mu_k = 1.95",
                    "params": {}, "friction": {"mu": 1.5, "mu_s": 1.95}, "voltage": PAPER_SINE,
                    "t_end": 5.0},
    "mu25": {"description": "mu = 2.5: chaotic stick-slip", "params": {}, "friction": {"mu": 2.5},
             "voltage": PAPER_SINE, "t_end": 20.0},
    "mu06": {"description": "mu = 0.6, just above the onset of stick", "params": {},
             "friction": {"mu": 0.6}, "voltage": PAPER_SINE, "t_end": 10.0},
    "stribeck": {"description": "Stribeck friction mu = 1.2, mu_s = 1.6, v_s = 0.01 m/s, delta = 2",
                 "params": {}, "friction": {"mu": 1.2, "mu_s": 1.6, "stribeck_velocity": 0.01,
                                            "stribeck_exponent": 2.0},
                 "voltage": PAPER_SINE, "t_end": 5.0},
    "field": {"description": "friction field mu(x) = 1.2 for x < 0, 1.8 for x >= 0 (mu_s = mu)",
              "params": {}, "friction": {"mu": [1.2, 1.8], "breakpoints": [0.0]},
              "voltage": PAPER_SINE, "t_end": 5.0},
    "mu11": {"description": "mu = 1.1: chaotic stick-slip", "params": {}, "friction": {"mu": 1.1},
             "voltage": PAPER_SINE, "t_end": 20.0},
    "mu08": {"description": "mu = 0.8: a stable periodic orbit", "params": {},
             "friction": {"mu": 0.8}, "voltage": PAPER_SINE, "t_end": 20.0},
    "mu16_cv1": {"description": "mu = 1.6 with viscous cart friction c_v = 1 N s/m",
                 "params": {"c_v": 1.0}, "friction": {"mu": 1.6}, "voltage": PAPER_SINE,
                 "t_end": 5.0},
    "mu18": {"description": "mu = 1.8: chaotic stick-slip", "params": {}, "friction": {"mu": 1.8},
             "voltage": PAPER_SINE, "t_end": 10.0},
}

# case, simulation, description, effects (beyond the current noise), duration
# [s], start [s], seeds. Effects not named keep lab.Effects' defaults.
_CASES = [
    ("base", "mu15", "no effect beyond the sensor noise (control)", GAUSS, 5, 0, SEEDS),
    ("a_encoder", "mu15", "1000-count encoder, floor quantiser", ENCODER, 5, 0, SEEDS),
    ("b_current_offset", "mu15", "current sensor offset 0.03 A", dict(GAUSS, current_offset=0.03),
     5, 0, SEEDS),
    ("c_delay", "mu15", "angle and current 2 ms behind the voltage column", dict(GAUSS, delay=0.002),
     5, 0, SEEDS),
    ("c2_delay_fractional", "mu15", "angle and current 0.7 ms (0.7 samples) behind the voltage column",
     dict(GAUSS, delay=0.0007), 5, 0, SEEDS),
    ("d_unknown_start", "mu15", "record from t = 2 s of the motion; time column from 0", GAUSS,
     5, 2, SEEDS),
    ("e_time_origin", "mu15", "time column starts at 100 s", dict(GAUSS, time_origin=100.0),
     5, 0, SEEDS),
    ("f_viscous_cart", "mu15_cv2", "viscous cart friction c_v = 2 N s/m", GAUSS, 5, 0, SEEDS),
    ("g_static_friction", "mu15_static", "static friction mu_s = 1.3 mu_k", GAUSS, 5, 0, SEEDS),
    ("h_voltage_noise", "mu15", "recorded voltage with 0.05 V noise (rig driven by the clean one)",
     dict(GAUSS, sigma_voltage=0.05), 5, 0, SEEDS),
    ("i_gain_spikes", "mu15", "current gain 1.02 and spikes (rate 0.002, 0.5 .. 2 A, random sign)",
     dict(GAUSS, current_gain=1.02, spike_rate=0.002), 5, 0, SEEDS),
    ("j_combined", "mu15", "encoder + current offset 0.03 A + 2 ms delay",
     dict(ENCODER, current_offset=0.03, delay=0.002), 5, 0, SEEDS),
    ("chaos_mu25_10s_gauss", "mu25", "chaotic, mu = 2.5, 10 s", GAUSS, 10, 0, SEEDS),
    ("chaos_mu25_10s_encoder", "mu25", "chaotic, mu = 2.5, 10 s, encoder", ENCODER, 10, 0, SEEDS),
    ("chaos_mu25_20s_gauss", "mu25", "chaotic, mu = 2.5, 20 s", GAUSS, 20, 0, SEEDS),
    ("chaos_mu25_20s_encoder", "mu25", "chaotic, mu = 2.5, 20 s, encoder", ENCODER, 20, 0, SEEDS),
    ("stribeck", "stribeck", "Stribeck friction", GAUSS, 5, 0, SEEDS),
    ("field", "field", "friction field mu(x)", GAUSS, 5, 0, SEEDS),
    # The first job a lab user writes, across the rig's regimes (tests/cli/lab_default_test.cc).
    ("k_mu11_encoder_spikes", "mu11",
     "chaotic mu = 1.1, encoder, noisy voltage column (0.05 V), current spikes",
     dict(ENCODER, sigma_voltage=0.05, spike_rate=0.002), 5, 0, SEEDS),
    ("l_mu16_viscous", "mu16_cv1", "mu = 1.6 with viscous cart friction c_v = 1 N s/m",
     GAUSS, 5, 0, SEEDS),
    ("m_mu18_encoder2048_round", "mu18", "chaotic mu = 1.8, 2048-count encoder, round quantiser",
     {"counts_per_rev": 2048, "quantizer": "round"}, 10, 0, SEEDS),
    ("n_mu11_20s", "mu11", "chaotic mu = 1.1, 20 s", GAUSS, 20, 0, SEEDS[:2]),
    ("o_mu08_100hz", "mu08", "mu = 0.8, 20 s at 100 Hz", dict(GAUSS, stride=10), 20, 0, SEEDS[:2]),
    ("p_origin_moving", "mu15",
     "record from rig time 2 s on, time column 37.2 s at the first sample (rig time + 35.2 s)",
     dict(GAUSS, time_origin=37.2), 5, 2, SEEDS),
    # Coverage over noise seeds in two chaotic bands (tests/cli/lab_default_test.cc).
    ("cov_mu11_10s", "mu11", "chaotic mu = 1.1, 10 s", GAUSS, 10, 0, tuple(range(1, 21))),
    ("cov_mu25_10s", "mu25", "chaotic mu = 2.5, 10 s", GAUSS, 10, 0, tuple(range(1, 21))),
]
# Noise-free records: exact angle and current, clean voltage.
_NOISE_FREE = [
    ("exact_mu25_10s", "mu25", "chaotic, mu = 2.5, 10 s, noise-free", 10),
    ("exact_mu06_10s", "mu06", "mu = 0.6, 10 s, noise-free", 10),
    ("exact_stribeck", "stribeck", "Stribeck friction, noise-free", 5),
    ("exact_field", "field", "friction field, noise-free", 5),
]


def recordings():
    """Every recording's spec: name, file, case, description, sim, seed,
    start_index (first sample's rig time x RATE), n, stride (a sample every
    stride / RATE seconds), effects (lab.Effects keys)."""
    out = []
    for case, sim, desc, extra, duration, start, seeds in _CASES:
        for seed in seeds:
            effects = dict(extra, sigma_current=SIGMA_C)
            stride = effects.pop("stride", 1)
            out.append(_spec(f"{case}_s{seed}", case, sim, desc, seed, start, duration, effects,
                             stride))
    for case, sim, desc, duration in _NOISE_FREE:
        out.append(_spec(case, case, sim, desc, 0, 0, duration, {}))
    return out


def _spec(name, case, sim, desc, seed, start, duration, effects, stride=1):
    return {"name": name, "file": f"{name}.csv", "case": case, "description": desc, "sim": sim,
            "seed": seed, "start_index": int(round(start * RATE)),
            "n": int(round(duration * RATE)) // stride + 1, "stride": stride, "effects": effects}


def sample_rate(spec):
    """RATE / stride [1/s]."""
    return RATE / spec["stride"]


def relative_times(spec):
    """i stride / RATE: the logger's time since the first sample [s]."""
    return np.arange(spec["n"]) * spec["stride"] / RATE


def rig_times(spec):
    """(start_index + i stride) / RATE: rig time of each sample (the voltage column's) [s]."""
    return (spec["start_index"] + np.arange(spec["n"]) * spec["stride"]) / RATE


def sensed_times(spec):
    """Rig times the sensed channels show, rig_times - delay, as
    (start_index + i stride - delay RATE) / RATE [s]: a whole number of
    milliseconds of delay lands exactly on the 1 kHz grid."""
    shift = spec["effects"].get("delay", 0.0) * RATE
    return (spec["start_index"] + np.arange(spec["n"]) * spec["stride"] - shift) / RATE


def build_model(sim):
    """(Params, Friction, Voltage) of a SIMULATIONS entry."""
    return (rm.Params(**sim["params"]), rm.Friction(**sim["friction"]),
            rm.voltage_from_dict(sim["voltage"]))


def model_dict(sim):
    params, friction, voltage = build_model(sim)
    return {"params": {f.name: getattr(params, f.name) for f in fields(params)},
            "friction": friction.to_dict(), "voltage": voltage.to_dict()}


def _state(row):
    return {"alpha": row[0], "omega": row[1], "c": row[2], "mode": row[3]}


def _known(effects):
    e = lab.Effects(**effects)
    if e.counts_per_rev:
        angle = {"sensor": "encoder", "counts_per_rev": e.counts_per_rev, "quantizer": e.quantizer}
    elif e.sigma_angle:
        angle = {"sensor": "gaussian", "sigma": e.sigma_angle}
    else:
        angle = {"sensor": "exact"}
    return {"sigma_current": e.sigma_current, "angle": angle}


def manifest_entry(spec, sim_entry, added, sensed0, state0, clean_file):
    """The manifest's record of one recording (README.md, "Manifest")."""
    sim = SIMULATIONS[spec["sim"]]
    params, friction, voltage = build_model(sim)
    t_start = spec["start_index"] / RATE
    duration = (spec["n"] - 1) * spec["stride"] / RATE
    effects = lab.Effects(**spec["effects"])
    v_local = voltage.shifted(t_start) if t_start and isinstance(voltage, rm.Sine) else voltage
    truth = {"model": model_dict(sim), "simulation": spec["sim"], "clean_trajectory": clean_file,
             "rig_time_of_first_sample": t_start,
             "time_column_minus_rig_time": effects.time_origin - t_start,
             "state_at_first_sample": _state(state0),
             "sensed_state_at_first_sample": _state(sensed0),
             "voltage_from_first_sample": v_local.to_dict(),
             "reliable_for": max(0.0, min(duration, sim_entry["reliable_until"] - t_start)),
             "spikes": added["spikes"]}
    representable = (not friction.breakpoints and friction.stribeck_velocity is None
                     and params.c_v == 0.0)
    truth["stickslip_scenario"] = None if not representable else dict(
        {k: v for k, v in truth["model"]["params"].items() if k != "c_v"},
        mu=friction.mu[0], mu_static=friction.mu_s[0], voltage=v_local.to_dict(),
        alpha0=state0[0], omega0=state0[1], c0=state0[2], t_a=duration)
    return {"name": spec["name"], "file": spec["file"], "case": spec["case"],
            "description": spec["description"], "seed": spec["seed"],
            "columns": ["t", "current", "angle", "voltage"], "samples": spec["n"],
            "sample_rate": sample_rate(spec), "duration": duration,
            "truth": truth, "effects": effects.to_dict(),
            "known": dict(_known(spec["effects"]), sample_rate=sample_rate(spec))}

"""A lab workflow with stickslip: fit friction to a recording, look at the fit,
design a more informative excitation, try it on a synthesized recording and
fit again.

    python3 examples/lab_workflow.py [--out DIR] [--threads N]

Writes fit.png, design.png and refit.png into DIR (default
out/lab_workflow) and prints what each step found. The recording is
data/trace_mu10_noisy.csv: 2 s of current (noise 0.05 A) and encoder angle
(1000 counts per revolution, rounded) at 500 Hz under the paper's sine
voltage 4 + 4 sin(30 t) V, made with mu = 1 (data/README.md).
"""

import argparse
import math
import os
import pathlib

import matplotlib

matplotlib.use(os.environ.get("MPLBACKEND", "Agg"))  # figures go to files

import pandas as pd

import stickslip

ROOT = pathlib.Path(__file__).resolve().parents[1]
RECORDING = ROOT / "data" / "trace_mu10_noisy.csv"
# The rig: its sampling and sensors, as the lab knows them.
RATE = 500.0
SENSORS = dict(sigma_current=0.05, counts_per_rev=1000, quantizer="round")
# The encoder's rounding error as a Gaussian sd: q / sqrt(12), q = 2 pi / 1000.
SIGMA_ENCODER = 2 * math.pi / 1000 / math.sqrt(12)
NAMES = ["mu", "b_m", "k_e"]
# The designed experiment is short: over 0.5 s the trajectory still depends
# smoothly on the parameters, so its Fisher information predicts the fit
# (optimize/fisher.h).
DESIGN_SECONDS = 0.5
PAPER_SINE = {"type": "sine", "v0": 4.0, "v1": 4.0, "omega_v": 30.0}


def show(title, fit, truth=None):
    print(f"{title}: {'adequate' if fit.adequate else 'NOT adequate'}")
    for name in NAMES:
        p = fit.parameters[name]
        line = f"  {name:4s} = {p['estimate']:.7g} +- {p['std_error']:.2g}"
        if truth is not None:
            line += f"  ({(p['estimate'] - truth[name]) / p['std_error']:+.1f} SE from {truth[name]:.7g})"
        print(line)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/lab_workflow", help="where the figures go")
    parser.add_argument("--threads", type=int, default=None, help="worker threads (0 = all cores)")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    # 1. The recording, as the DAQ wrote it. float_precision="round_trip" reads
    #    every number exactly (pandas' default parser is off by an ulp in ~10%
    #    of them); stickslip.read_trace(path) does the same.
    recording = pd.read_csv(RECORDING, float_precision="round_trip")
    print(f"recording: {len(recording)} samples over {recording.t.iloc[-1] - recording.t.iloc[0]:g} s, "
          f"columns {', '.join(recording.columns)}")

    # 2. Fit mu, b_m and k_e from guesses a factor 2 off (and, by default, the
    #    sensors' offsets, gain and delay).
    guesses = {"mu": {"initial": 2.0}, "b_m": {"initial": 7.725e-5}, "k_e": {"initial": 0.1066}}
    fit = stickslip.identify(trace=recording, **SENSORS, fit={"parameters": guesses},
                             threads=args.threads, progress=False)
    show("fit to the recording", fit)

    # 3. The fit and its residuals.
    fit.plot().savefig(out / "fit.png", dpi=80)

    # 4. An informative excitation: the sine within the rig's supply budget
    #    that maximises det of the Fisher information about (ln mu, ln b_m,
    #    ln k_e) at the fitted parameters, for the rig's sampling and noise.
    rig = {name: fit.estimates[name] for name in NAMES}
    design = stickslip.optimize(
        family={"type": "sine", "bounds": {"v0": [0, 8], "v1": [0, 8], "omega_v": [1, 100]}},
        budget={"v_peak": 8.0, "v_rms": 4.898979485566356},
        objective={"type": "d_optimal", "parameters": NAMES, "sample_rate": RATE,
                   "sigma_current": SENSORS["sigma_current"], "sigma_angle": SIGMA_ENCODER},
        search={"global_samples": 32, "local_starts": 2, "max_iterations": 6,
                "max_evaluations": 150},
        voltage=PAPER_SINE, t_a=DESIGN_SECONDS, threads=args.threads, progress=False, **rig)
    profile = design.profile
    predicted = design.best["relative_std_errors"]
    baseline = design.baseline["relative_std_errors"]
    print(f"design: v = {profile['v0']:.4g} + {profile['v1']:.4g} sin({profile['omega_v']:.4g} t) V; "
          "predicted relative SE "
          + ", ".join(f"{n} {predicted[n]:.2g} (paper's sine {baseline[n]:.2g})" for n in NAMES))
    design.plot().savefig(out / "design.png", dpi=80)

    # 5. Recordings of the rig under that voltage and under the paper's sine,
    #    with the rig's sampling and sensors (same noise seed).
    runs = {}
    for label, voltage in (("designed", profile), ("paper's sine", PAPER_SINE)):
        runs[label] = stickslip.synthesize(voltage=voltage, t_a=DESIGN_SECONDS, sample_rate=RATE,
                                           seed=11, sigma_current=SENSORS["sigma_current"],
                                           counts_per_rev=SENSORS["counts_per_rev"],
                                           quantizer=SENSORS["quantizer"], **rig)
        print(f"synthesized ({label}): {runs[label].samples} samples, "
              f"stick time {runs[label].stick_time:.4g} s")

    # 6. Fit each, from the lab's current estimates; the sensors are known
    #    here (the design's information is that of the model alone), so only
    #    mu, b_m, k_e are fitted. The estimates should land within a few SE
    #    of the parameters the recordings were made with, and the designed
    #    experiment's SEs be the smaller.
    refits = {}
    for label, synthetic in runs.items():
        refits[label] = stickslip.identify(
            trace=synthetic.trace.to_pandas(), voltage=synthetic.scenario["voltage"], **SENSORS,
            fit={"parameters": NAMES, "sensor_parameters": False}, threads=args.threads,
            progress=False, **rig)
        show(f"fit to the {label} experiment", refits[label], truth=rig)
    refits["designed"].plot().savefig(out / "refit.png", dpi=80)
    designed, paper = refits["designed"], refits["paper's sine"]
    print("SE gain of the design (paper's sine SE / designed SE): " + ", ".join(
        f"{n} {paper.std_errors[n] / designed.std_errors[n]:.2g}" for n in NAMES))
    print(f"figures in {out}")


if __name__ == "__main__":
    main()

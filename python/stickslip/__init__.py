"""stickslip: a DC motor driving a cart through a scotch yoke against Coulomb
friction -- exact hybrid simulations, sweeps, ensembles, synthesized lab
traces, identification and voltage design, from Python.

Every function runs a job of the ``stickslip`` command (cli/SCHEMA.md) through
the CLI's own parser and runner, so keys, defaults, validation, error messages
and numbers are the CLI's, bit for bit::

    import stickslip
    r = stickslip.simulate(mu=1.0, t_a=30)       # the paper's run
    r.stick_time                                  # 5.048342206814907
    r.trajectory.t, r.trajectory.omega            # numpy arrays
    sw = stickslip.sweep("mu", 0, 3.5, 0.01, threads=2)   # the paper's Fig. 3
    fit = stickslip.identify(trace="data/trace_mu10_noisy.csv", sigma_current=0.05,
                             counts_per_rev=1000, quantizer="round")
    stickslip.run({"job": "simulate", "mu": 1.0})  # any job, as a dict

Functions: simulate, sweep, ensemble, synthesize, identify, optimize, run,
validate, params, read_trace. Bad input raises InputError (a ValueError) with
the CLI's message; a simulation that fails returns a result whose ``ok`` is
False. Runs release the GIL and stop within about a second on Ctrl-C
(KeyboardInterrupt). Keyword arguments left at their shown defaults are not
sent: the CLI's defaults apply.
"""

from __future__ import annotations

import json
import os
import warnings

import numpy as np

from . import _core
from ._jobs import (Default, InputError, RunError, StickslipWarning, Workspace, clean, execute,
                    given, job_source, with_scenario)
from ._results import (DesignResult, EnsembleResult, FitResult, Result, SimulationResult,
                       SweepResult, SynthesisResult)
from ._tables import Table

__version__ = "0.1.0"

__all__ = ["simulate", "sweep", "ensemble", "synthesize", "identify", "optimize", "run",
           "validate", "params", "read_trace", "InputError", "RunError", "StickslipWarning",
           "Table", "Result", "SimulationResult", "SweepResult", "EnsembleResult",
           "SynthesisResult", "FitResult", "DesignResult", "Parameter"]


def _job(kind: str, keys: dict, **objects) -> dict:
    """A job of `kind`: the scenario keywords given (`keys`) and the kind's
    own objects that are not empty, merged with an object of the same name
    in `keys` (whose entries win)."""
    if "job" in keys:
        message = "job: not a keyword argument (the function names the job's kind)"
        raise InputError(f"{kind}: {message}", kind, message)
    job = {"job": kind}
    job.update(keys)
    for name, value in objects.items():
        if isinstance(value, dict) and isinstance(job.get(name), dict):
            job[name] = {**value, **job[name]}
        elif value and name not in job:
            job[name] = value
    return job


def _output(out, **keys) -> dict:
    """The job's "output" object: the keys given, and no PNG plots unless the
    result goes to `out` (results come back as arrays; plot() draws them)."""
    output = given(keys)
    if out is None:
        output.setdefault("plot", False)
    return output


def run(job, *, out=None, threads=None, progress=True, base_dir=None) -> dict:
    """Runs any job, as ``stickslip run`` does, and returns its result.

    Args:
        job: a dict, exactly what a JSON job file holds (``{"job": "sweep",
            "sweep": {...}}``), or the path of a job file (its data paths then
            resolve from its directory, as for the CLI).
        out: the result directory to write (as ``--out``: replaced only if it
            is an earlier result; a killed sweep or ensemble resumes from it).
            None: a private temporary directory, removed after reading.
        threads: as ``--threads`` (0 = all cores); None: the job's own setting.
        progress: True prints the CLI's progress lines on stderr (long sweeps
            and ensembles); False none; a callable is called as
            ``progress(done, total)`` instead.
        base_dir: where a dict job's relative data paths resolve (traces,
            voltage tables); default the working directory.

    Returns:
        result.json as a dict (numbers exactly the CLI's), plus ``"tables"``:
        each CSV file written (file stem -> Table of numpy arrays),
        ``"documents"``: other JSON files (a synthesize job's ``trace``
        recipe), ``"summary"``: the CLI's summary line, ``"directory"``: the
        result directory (None when private).

    Raises:
        InputError: bad input (the CLI's exit code 2), with its message line.
        RunError: the run could not finish (a limit reached, a write failed).
        KeyboardInterrupt: Ctrl-C; the job stops within about a second (with
            ``out``, a sweep's or ensemble's finished work is kept to resume).
    """
    return execute(job, name=_job_name(job), out=out, threads=threads, progress=progress,
                   base_dir=base_dir)


def _job_name(job) -> str:
    """How messages name a job: its file, or "job" for anything else."""
    return os.fspath(job) if isinstance(job, (str, os.PathLike)) else "job"


def validate(job, *, base_dir=None) -> str:
    """Checks a job (a dict or a job file's path) without running it, as
    ``stickslip validate``; returns its one-line description. Raises InputError."""
    name = _job_name(job)
    text, path = job_source(job, name)
    return _core.validate(text, path, name, "" if base_dir is None else os.fspath(base_dir))


@with_scenario()
def simulate(*, sample_interval=Default("0.005"), every_step=Default("False"),
             sensitivity=Default("False"), limits=Default("None"), energy=True,
             trajectory=True, **keys) -> SimulationResult:
    """One hybrid simulation over [0, t_a]: the CLI's simulate job, without files.

    The numbers are those of ``stickslip run`` on ``{"job": "simulate", ...}``
    with the same keys, bit for bit, at the cost of the C++ run (no files or
    plots are written).

    Args:
        sample_interval: trajectory rows every this many seconds (and t_a) [s]
            (the job's output.sample_interval).
        every_step: also a row after every integrator step (output.every_step).
        sensitivity: True or an object of its keys: also estimate how far the
            stick time can be trusted (result.sensitivity).
        limits: {"wall_seconds", "max_steps"}: a budget for the run.
        energy: False leaves out the energy ledger (result.energy None; about
            30-50% faster). The other numbers do not change.
        trajectory: False leaves out the trajectory samples. The other
            numbers do not change.

    Returns:
        SimulationResult: stick_time, episodes, events, energy, trajectory, ...
        ``ok`` False (and ``message``) when the simulation stopped early.
    """
    output = given(dict(sample_interval=sample_interval, every_step=every_step))
    job = _job("simulate", keys, output=output,
               **given(dict(sensitivity=sensitivity, limits=limits)))
    text = json.dumps(clean(job, name="simulate"), allow_nan=False)
    data = _core.simulate(text, "simulate", "", bool(energy), bool(trajectory))
    for message in data.pop("stderr_warnings"):
        warnings.warn(message, StickslipWarning, stacklevel=2)
    data["tables"] = {
        "trajectory": Table(data.pop("trajectory"), "trajectory"),
        "events": Table(data.pop("events"), "events"),
        "stick_episodes": Table(data.pop("stick_episodes"), "stick_episodes"),
    }
    return SimulationResult(data)


@with_scenario()
def sweep(parameter=Default("None"), start=Default("None"), stop=Default("None"),
          step=Default("None"), *, values=Default("None"), grid=Default("None"),
          check_convergence=Default("False"), convergence_threshold=Default("1e-06"),
          tight_factor=Default("100"), poincare=Default("None"), lyapunov=Default("False"),
          threads=None, limits=Default("None"), out=None, progress=True,
          **keys) -> SweepResult:
    """The stick time at every point of a range, a list or a 2-D grid of any
    scalar parameter: the CLI's sweep job.

    ``sweep("mu", 0, 3.5, 0.01, t_a=30)`` is the paper's Fig. 3 (351 points).

    Args:
        parameter, start, stop, step: a range start, start + step, ... up to stop.
        values: or an explicit list of values of `parameter`.
        grid: or a 2-D grid: two axes, each {"parameter", "start", "stop",
            "step"} or {"parameter", "values"}.
        check_convergence: also run every point at rtol / tight_factor and
            mark it not converged when the stick times differ by more than
            convergence_threshold [s].
        poincare: True or {"t_skip", "period"}: stroboscopic samples (result.poincare).
        lyapunov: also estimate the largest Lyapunov exponent per point.
        threads: worker threads (0 = all cores); numbers do not depend on it.
        limits: {"wall_seconds", "max_steps"}: a budget for the run.
        out: a result directory to write as the CLI does (with its plots);
            a killed sweep resumes from it. None: nothing is kept.
        progress: True prints progress lines on stderr, False none, a
            callable is called as progress(done, total).

    Returns:
        SweepResult: points (sweep.csv as arrays), stick_time, values, ...
    """
    spec = given(dict(parameter=parameter, start=start, stop=stop, step=step, values=values,
                      grid=grid, check_convergence=check_convergence,
                      convergence_threshold=convergence_threshold, tight_factor=tight_factor,
                      poincare=poincare, lyapunov=lyapunov))
    job = _job("sweep", keys, sweep=spec, output=_output(out), **given(dict(limits=limits)))
    job.setdefault("sweep", {})
    return SweepResult(execute(job, name="sweep", out=out, threads=threads, progress=progress))


@with_scenario()
def ensemble(samples=Default("None"), parameters=Default("{}"), *, seed=Default("1"),
             method=Default("'mc'"), sequence=Default("'sobol'"), replicates=Default("16"),
             random_friction_field=Default("None"), quantiles=Default("None"),
             episodes=Default("True"), threads=None, limits=Default("None"), out=None,
             progress=True, **keys) -> EnsembleResult:
    """Statistics of the stick time when inputs are random: the CLI's ensemble job.

    ``ensemble(10000, {"mu": {"distribution": "uniform", "lower": 0.5, "upper": 2.5}}, t_a=30)``

    Args:
        samples: N, the number of samples (required).
        parameters: name -> distribution object ({"distribution": "uniform" |
            "normal" | "lognormal" | "gamma" | "truncated_normal", ...}).
        seed: the same seed gives every sample the same inputs.
        method: "mc" or "qmc" (randomised quasi-Monte Carlo).
        sequence, replicates: qmc only: "sobol" or "halton", replicates R.
        random_friction_field: the job's ensemble.friction_field: a random
            friction field per sample ({"rate", "mu", "mu_static", "x_range"}).
        quantiles: the quantiles reported (output.quantiles).
        episodes: keep every stick episode (episode_table; output.episodes).
        threads: worker threads (0 = all cores); numbers do not depend on it.
        limits: {"wall_seconds", "max_steps"}: a budget for the run.
        out: a result directory to write as the CLI does; a killed ensemble
            resumes from it. None: nothing is kept.
        progress: True prints progress lines on stderr, False none, a
            callable is called as progress(done, total).

    Returns:
        EnsembleResult: statistics, sample_table, episode_table, convergence.
    """
    spec = given(dict(samples=samples, parameters=parameters, seed=seed, method=method,
                      sequence=sequence, replicates=replicates,
                      friction_field=random_friction_field))
    output = _output(out, quantiles=quantiles, episodes=episodes)
    job = _job("ensemble", keys, ensemble=spec, output=output, **given(dict(limits=limits)))
    job.setdefault("ensemble", {})
    return EnsembleResult(execute(job, name="ensemble", out=out, threads=threads,
                                  progress=progress))


@with_scenario()
def synthesize(*, sample_rate=Default("1000"), sigma_current=Default("0"),
               sigma_angle=Default("0"), counts_per_rev=Default("0"), seed=Default("1"),
               channels=Default("['current', 'angle']"), record_voltage=Default("False"),
               quantizer=Default("'floor'"), current_gain=Default("1"),
               current_offset=Default("0"), angle_offset=Default("0"), delay=Default("0"),
               record_start=Default("0"), time_origin=Default("0"),
               sigma_voltage=Default("0"), spike_rate=Default("0"), spike_min=Default("0.5"),
               spike_max=Default("2"), out=None, **keys) -> SynthesisResult:
    """A trace as a lab rig would record it: the CLI's synthesize job.

    One simulation sampled at sample_rate with Gaussian noise, encoder
    quantisation and sensor effects; ``result.trace`` is trace.csv as a Table
    (``result.trace.to_pandas()`` for a DataFrame), which identify() takes.

    Args:
        sample_rate: samples per second [Hz].
        sigma_current, sigma_angle: Gaussian noise sd [A], [rad].
        counts_per_rev: encoder counts per revolution; 0 = exact angle.
        seed: seed of the noise (std::mt19937_64).
        channels: the channels recorded.
        record_voltage: also record the voltage column (synthesize.voltage).
        quantizer: the encoder's rounding, "round" or "floor".
        current_gain, current_offset, angle_offset, delay: sensor effects.
        record_start, time_origin: the first sample's rig time [s], the time
            column's start.
        sigma_voltage, spike_rate, spike_min, spike_max: logger effects.
        out: a result directory to write (trace.csv, trace.json), else none.

    Returns:
        SynthesisResult: trace, recipe, samples, stick_time.
    """
    spec = given(dict(sample_rate=sample_rate, sigma_current=sigma_current,
                      sigma_angle=sigma_angle, counts_per_rev=counts_per_rev, seed=seed,
                      channels=channels, voltage=record_voltage, quantizer=quantizer,
                      current_gain=current_gain, current_offset=current_offset,
                      angle_offset=angle_offset, delay=delay, record_start=record_start,
                      time_origin=time_origin, sigma_voltage=sigma_voltage,
                      spike_rate=spike_rate, spike_min=spike_min, spike_max=spike_max))
    job = _job("synthesize", keys, synthesize=spec)
    return SynthesisResult(execute(job, name="synthesize", out=out, progress=False))


# The keys of an experiment besides its trace (cli/SCHEMA.md, identify).
_EXPERIMENT_KEYS = ("channels", "use_recorded_voltage", "sigma_current", "sigma_angle",
                    "voltage_input", "counts_per_rev", "quantizer", "current_gain",
                    "current_offset", "angle_offset", "delay", "time_origin", "start")


def _trace_path(trace, field: str, workspace: Workspace, index: int):
    """A job's "trace" value for `trace`: a path as given; a DataFrame, Table
    or dict of arrays written to a CSV file in the call's workspace, with the
    CLI's number format (the shortest text that reads back as the same double)."""
    if isinstance(trace, (str, os.PathLike)):
        return os.fspath(trace)
    if hasattr(trace, "to_dict") and hasattr(trace, "columns") and not isinstance(trace, dict):
        trace = {str(c): trace[c].to_numpy() for c in trace.columns}  # a pandas DataFrame
    if not isinstance(trace, dict):
        message = (f"{field} = {type(trace).__name__}: must be a CSV path, a pandas DataFrame "
                   "or a dict of arrays with columns t, current, angle (voltage)")
        raise InputError(f"identify: {message}", "identify", message)
    if "t" not in trace:
        message = f"{field}: no column \"t\" (columns: {', '.join(map(str, trace))})"
        raise InputError(f"identify: {message}", "identify", message)
    columns = {}
    for name in ("t", "current", "angle", "voltage"):
        if name not in trace:
            columns[name] = np.zeros(0)
            continue
        try:
            columns[name] = np.asarray(trace[name], dtype=float).reshape(-1)
        except (TypeError, ValueError):
            message = f"{field}: column \"{name}\" must hold numbers"
            raise InputError(f"identify: {message}", "identify", message) from None
        if len(columns[name]) != len(columns["t"]):
            message = (f"{field}: column \"{name}\" has {len(columns[name])} values, "
                       f"column \"t\" {len(columns['t'])}")
            raise InputError(f"identify: {message}", "identify", message)
    path = os.path.join(workspace.dir(), f"trace_{index}.csv")
    _core.write_trace(path, columns["t"], columns["current"], columns["angle"],
                      columns["voltage"])
    return path


@with_scenario(exclude=("t_a",))
def identify(trace=None, *, experiments=None, channels=Default("<the file's>"),
             use_recorded_voltage=Default("False"), sigma_current=Default("'estimate'"),
             sigma_angle=Default("'estimate'"), voltage_input=Default("'auto'"),
             counts_per_rev=Default("0"), quantizer=Default("'floor'"),
             current_gain=Default("1"), current_offset=Default("0"),
             angle_offset=Default("0"), delay=Default("0"),
             time_origin=Default("<the first sample's time>"), start=Default("'auto'"),
             fit=Default("{}"), threads=None, limits=Default("None"), out=None,
             progress=True, **keys) -> FitResult:
    """Fits model parameters to measured traces: the CLI's identify job.

    ``identify(trace="data/trace_mu10_noisy.csv", sigma_current=0.05,
    counts_per_rev=1000, quantizer="round", fit={"parameters": {"mu":
    {"initial": 2.0}}})``

    Args:
        trace: the recording: a CSV path (relative to the working directory),
            a pandas DataFrame, a Table (synthesize(...).trace) or a dict of
            arrays, with columns t [s] and current [A] and/or angle [rad]
            (voltage [V]). Arrays are written to a private CSV file with the
            CLI's number format, so the fit is the one of the same numbers in
            a file. Read a CSV with read_trace(path) (or pandas.read_csv(path,
            float_precision="round_trip")) to get exactly the numbers the
            CLI reads: pandas' default parser is off by an ulp in ~10% of
            values.
        experiments: or several experiments: a list of dicts, each with its
            own "trace" (path or arrays) and experiment keys.
        channels ... start: the experiment's keys (cli/SCHEMA.md): the
            channels fitted, noise levels [A], [rad] or "estimate", encoder
            counts and rounding, sensor guesses, time origin, start state.
        fit: the fit object: parameters (names, or name -> {"initial",
            "lower", "upper", "space"}), method, starts, profile, candidates, ...
        threads: worker threads (0 = all cores); numbers do not depend on it.
        limits: {"wall_seconds", "max_steps"}: a budget for the run.
        out: a result directory to write as the CLI does (fit.csv,
            identify.png); None: nothing is kept.
        progress: True prints the CLI's notes on stderr, False fewer.

    Returns:
        FitResult: estimates, std_errors, parameters, adequate, fit (measured,
        fitted and residuals as arrays), plot().
    """
    experiment = given({k: v for k, v in locals().items() if k in _EXPERIMENT_KEYS})
    with Workspace() as ws:
        job = {"job": "identify"}
        job.update(keys)
        if trace is not None:
            job["trace"] = _trace_path(trace, "trace", ws, 0)
        job.update(experiment)
        if experiments is not None:
            job["experiments"] = []
            for i, e in enumerate(experiments):
                e = dict(e)
                if "trace" in e:
                    e["trace"] = _trace_path(e["trace"], f"experiments[{i}].trace", ws, i + 1)
                job["experiments"].append(e)
        job.update(given(dict(fit=fit, limits=limits)))
        output = _output(out)
        if output:
            job["output"] = output
        try:
            data = execute(job, name="identify", out=out, threads=threads, progress=progress,
                           workspace=ws)
        except InputError as e:
            if ws.path is None or ws.path not in str(e):
                raise
            shown = str(e).replace(os.path.join(ws.path, ""), "<arrays>/")
            raise InputError(shown, e.location.replace(os.path.join(ws.path, ""), "<arrays>/"),
                             e.message) from None
    return FitResult(data)


@with_scenario()
def optimize(family=None, budget=None, *, objective=Default("{'type': 'stick_time'}"),
             search=Default("{}"), sample_interval=Default("0.002"), threads=None,
             limits=Default("None"), out=None, progress=True, **keys) -> DesignResult:
    """Designs a supply voltage: the CLI's optimize job.

    ``optimize({"type": "sine"}, {"v_peak": 8.0}, objective={"type":
    "d_optimal"}, mu=2.0, t_a=5)``

    Args:
        family: {"type": "sine" | "fourier" | "piecewise_linear", "harmonics",
            "knots", "bounds"}.
        budget: {"v_peak", "v_rms", "p_mean"}: at least one.
        objective: {"type": "stick_time" | "d_optimal", ...}.
        search: the search's settings (seed, global_samples, local_starts, ...).
        sample_interval: rows of best_trajectory [s] (output.sample_interval).
        threads: worker threads (0 = all cores); numbers do not depend on it.
        limits: {"wall_seconds", "max_steps"}: a budget for the run.
        out: a result directory to write as the CLI does; None: nothing kept.
        progress: True prints the CLI's progress line on stderr, False none.

    Returns:
        DesignResult: profile (a voltage object for simulate/synthesize),
        objective, best, baseline, history, best_trajectory.
    """
    job = _job("optimize", keys, family=family, budget=budget,
               output=_output(out, sample_interval=sample_interval),
               **given(dict(objective=objective, search=search, limits=limits)))
    return DesignResult(execute(job, name="optimize", out=out, threads=threads,
                                progress=progress))


class Parameter(tuple):
    """One row of params(): a top-level key of a job."""

    __slots__ = ()
    _fields = ("name", "unit", "default", "bounds", "description", "lower",
               "strictly_positive")

    def __new__(cls, row: dict):
        return super().__new__(cls, tuple(row[f] for f in cls._fields))

    name = property(lambda self: self[0], doc="The key (the paper's symbol: 'mu', 'k_e', ...).")
    unit = property(lambda self: self[1], doc="Its unit ('H', 'V/(rad/s)', '1', '-' for none).")
    default = property(lambda self: self[2], doc="The default: a float, or text for a "
                                                 "derived one ('= mu', 'v(0)/r', 'none').")
    bounds = property(lambda self: self[3], doc="The valid range as text ('> 0', '>= 0'), or ''.")
    description = property(lambda self: self[4], doc="What it is.")
    lower = property(lambda self: self[5], doc="The lower bound (float), or None.")
    strictly_positive = property(lambda self: self[6],
                                 doc="True if the value must exceed `lower`, False if it may equal it.")

    def __repr__(self) -> str:
        return (f"Parameter(name={self.name!r}, unit={self.unit!r}, default={self.default!r}, "
                f"bounds={self.bounds!r})")


class _ParameterList(list):
    def __repr__(self) -> str:
        rows = [("name", "unit", "default", "bounds", "description")]
        rows += [(p.name, p.unit, str(p.default), p.bounds, p.description) for p in self]
        widths = [max(len(r[k]) for r in rows) for k in range(4)]
        return "\n".join("  ".join(r[k].ljust(widths[k]) for k in range(4)) + "  " + r[4]
                         for r in rows)

    def _repr_pretty_(self, printer, cycle):
        printer.text(repr(self))


def params() -> list:
    """The model parameters and other top-level scalars of a job, with units,
    defaults and bounds: ``stickslip params``. A list of Parameter (name,
    unit, default, bounds, description, lower, strictly_positive) that prints
    as the CLI's table."""
    return _ParameterList(Parameter(row) for row in _core.params())


def read_trace(path, *, as_frame: bool = False):
    """Reads a trace CSV exactly as the identify job reads it (its reader,
    its errors): a Table with t and the channels the file has (current,
    angle, voltage), the same doubles the CLI fits. ``as_frame=True`` gives a
    pandas DataFrame. Raises InputError naming the file and line."""
    table = Table(_core.read_trace(os.fspath(path)), os.path.basename(os.fspath(path)))
    return table.to_pandas() if as_frame else table

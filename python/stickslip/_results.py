"""Results of the job kinds: result.json's fields as documented attributes,
the CSV files as Tables, ``to_dict()``, a readable ``repr`` and ``plot()``."""

from __future__ import annotations

import copy

import numpy as np

from ._tables import Table

__all__ = ["Result", "SimulationResult", "SweepResult", "EnsembleResult", "SynthesisResult",
           "FitResult", "DesignResult"]


def _key(key: str, doc: str):
    """A read-only attribute for result.json's ``key`` (None when absent)."""
    def get(self):
        return self._data.get(key)
    return property(get, doc=doc)


def _table(stem: str, doc: str):
    """A read-only attribute for the Table of the CSV file ``stem``.csv (None
    when the job did not write it)."""
    def get(self):
        return self._data.get("tables", {}).get(stem)
    return property(get, doc=doc)


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # optional dependency
        raise ImportError("plot() needs matplotlib (Debian: apt-get install python3-matplotlib)") from e
    return plt


def _number(x, digits: int = 10) -> str:
    return "None" if x is None else f"{x:.{digits}g}"


class Result:
    """The result of a job: result.json's fields as attributes, the CSV files
    it wrote as Tables (``tables``), ``to_dict()`` for the whole as plain
    data. ``result["key"]`` reads any field of result.json."""

    def __init__(self, data: dict):
        self._data = data

    ok = _key("ok", "True if every simulation of the job succeeded (the CLI's exit code 0).")
    message = _key("message", "One line: what was done, or why a simulation failed.")
    wall_seconds = _key("wall_seconds", "Wall-clock time of the run [s] (the one field that "
                                        "differs between two runs of the same job).")
    scenario = _key("scenario", "The job as it ran, every default filled in (cli/SCHEMA.md, "
                                "'scenario'): saved as JSON it is a job that reproduces the run.")
    summary = _key("summary", "The line `stickslip run` prints on success (the run's report).")
    directory = _key("directory", "The result directory when `out` was given (absolute path), "
                                  "else None (the files were written to a private temporary "
                                  "directory and removed).")

    @property
    def tables(self) -> dict:
        """The CSV files the job wrote: file stem (``"sweep"``) -> Table."""
        return self._data.get("tables", {})

    def __getitem__(self, key: str):
        return self._data[key]

    def __contains__(self, key: str) -> bool:
        return key in self._data

    def keys(self):
        """The fields of the result (result.json's keys and ``tables``)."""
        return self._data.keys()

    def to_dict(self) -> dict:
        """The result as plain data: result.json's content as the CLI wrote it,
        ``tables`` (file stem -> dict of numpy arrays), ``summary`` and
        ``directory``. A deep copy: changing it leaves the result alone."""
        data = copy.deepcopy(self._data)
        data["tables"] = {k: dict(v) for k, v in data.get("tables", {}).items()}
        return data

    def _headline(self) -> str:
        return f"{'ok' if self.ok else 'FAILED'}: {self.message}"

    def _details(self) -> list[str]:
        return []

    def __repr__(self) -> str:
        lines = [f"<{type(self).__name__} {self._headline()}>"]
        lines += ["  " + line for line in self._details()]
        if self.tables:
            lines.append("  tables: " + ", ".join(f"{k} ({v.rows} rows)" for k, v in self.tables.items()))
        return "\n".join(lines)

    def _repr_pretty_(self, printer, cycle):
        printer.text(repr(self))


class SimulationResult(Result):
    """One simulation (``simulate()``): the numbers of the CLI's simulate job.

    ``trajectory``, ``events`` and ``episodes`` are the job's trajectory.csv,
    events.csv and stick_episodes.csv as Tables of numpy arrays;
    ``to_dict()`` gives result.json's layout (episodes and events as lists
    of objects) with those tables under ``"tables"``."""

    stick_time = _key("stick_time", "Total stick time in [0, t_a] [s]: the sum of end - start "
                                    "over the stick episodes.")
    reversals = _key("reversals", "Number of direction reversals (int).")
    energy = _key("energy", "The energy ledger [J]: input, resistive, damping, friction, "
                            "(viscous_cart,) delta_kinetic, delta_magnetic, residual and "
                            "relative_residual (input = the rest + residual); None with "
                            "energy=False.")
    num_events = _key("num_events", "Number of mode switches after t = 0 (int).")
    stats = _key("stats", "Integrator statistics: steps, rhs_evaluations, failed_steps, "
                          "root_evaluations, reinits.")
    t_end = _key("t_end", "Time reached [s] (t_a when ok).")
    final_state = _key("final_state", "The state at t_end: mode, alpha [rad], omega [rad/s], c [A].")
    sensitivity = _key("sensitivity", "The sensitivity estimate when asked for (sensitivity=True): "
                                      "stick_time_tight, converged, lyapunov_exponent [1/s], ...; "
                                      "else None.")
    warnings = _key("warnings", "result.json's warnings (a ledger that does not balance), or None.")

    @property
    def reversal_times(self) -> np.ndarray:
        """Times of the direction reversals [s] (float64 array)."""
        return self._data["reversal_times"]

    trajectory = _table("trajectory", "The trajectory (trajectory.csv): t [s], alpha [rad], "
                                      "omega [rad/s], c [A], v [V] as float64 arrays and mode "
                                      "('slip+', 'slip-', 'stick'), one row every "
                                      "output.sample_interval and at t_a.")
    events = _table("events", "Every mode decision (events.csv): t [s], kind ('start', "
                              "'stick_onset', 'stick_exit', 'reversal', "
                              "'same_direction_restart'), from and to (modes; events['from']), "
                              "alpha, omega, c at the event.")
    episodes = _table("stick_episodes", "The stick episodes (stick_episodes.csv): start, end [s] "
                                        "and the frozen angle alpha [rad].")
    stick_episodes = episodes

    def to_dict(self) -> dict:
        data = copy.deepcopy(self._data)
        tables = data.pop("tables")
        episodes, events = tables["stick_episodes"], tables["events"]
        data["reversal_times"] = data["reversal_times"].tolist()
        data["stick_episodes"] = [dict(start=s, end=e, alpha=a) for s, e, a in
                                  zip(episodes["start"].tolist(), episodes["end"].tolist(),
                                      episodes["alpha"].tolist())]
        data["events"] = [dict(t=t, kind=k, **{"from": f}, to=o, alpha=a, omega=w, c=c)
                          for t, k, f, o, a, w, c in
                          zip(*(events[n].tolist() for n in events.columns))]
        order = ["job", "ok", "message", "stick_time", "stick_episodes", "reversals",
                 "reversal_times", "energy", "events", "num_events", "stats", "t_end",
                 "final_state", "sensitivity", "wall_seconds", "warnings", "scenario"]
        out = {k: data[k] for k in order if k in data}
        out["tables"] = {k: dict(v) for k, v in tables.items()}
        return out

    def _headline(self) -> str:
        if not self.ok:
            return f"FAILED at t = {self.t_end} s: {self.message}"
        return (f"ok: stick time {_number(self.stick_time, 16)} s in {self.episodes.rows} "
                f"episodes, {self.reversals} reversals over {_number(self.t_end)} s")

    def _details(self) -> list[str]:
        lines = []
        if self.energy is not None:
            e = self.energy
            lines.append(f"energy [J]: input {_number(e['input'], 6)}, friction "
                         f"{_number(e['friction'], 6)}, resistive {_number(e['resistive'], 6)}, "
                         f"relative residual {_number(e['relative_residual'], 2)}")
        lines.append(f"{self.stats['steps']} steps, {self.num_events} events, "
                     f"{_number(self.wall_seconds, 3)} s")
        return lines

    def plot(self, window=None):
        """dα/dt, c and v against t in three panels, stick episodes shaded (the
        CLI's simulate.png). ``window``: (t0, t1) [s]. Returns the Figure."""
        plt = _pyplot()
        tr = self.trajectory
        if tr is None or tr.rows == 0:
            raise ValueError("no trajectory to plot (simulate(trajectory=False))")
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(10, 7))
        for ax, column, label, colour in zip(axes, ("omega", "c", "v"),
                                             ("dα/dt [rad/s]", "c [A]", "v [V]"),
                                             ("#2166ac", "#1b7837", "#762a83")):
            ax.plot(tr.t, tr[column], lw=0.8, color=colour)
            ax.set_ylabel(label)
            for start, end in zip(self.episodes.start, self.episodes.end):
                ax.axvspan(start, end, color="#f4a582", alpha=0.6, lw=0)
            ax.grid(True, color="#dddddd")
        axes[-1].set_xlabel("t [s]")
        if window is not None:
            axes[-1].set_xlim(*window)
        axes[0].set_title(f"stick time {self.stick_time:.6g} s in {self.episodes.rows} episodes "
                          f"(shaded), {self.reversals} reversals")
        fig.tight_layout()
        return fig


class SweepResult(Result):
    """A sweep (``sweep()``): the stick time at every point of a range, list or
    2-D grid. ``points`` is sweep.csv; the scalars are result.json's."""

    parameters = _key("parameters", "The swept names, in axis order.")
    shape = _key("shape", "Number of values per axis.")
    points_total = _key("points_total", "Number of points.")
    points_resumed = _key("points_resumed", "Points taken from an interrupted earlier run "
                                            "(resumed from out's journal).")
    failed_points = _key("failed_points", "Points whose simulation failed.")
    convergence_checked = _key("convergence_checked", "True if every point was also run at "
                                                      "rtol / tight_factor.")
    unconverged_points = _key("unconverged_points", "Points whose stick time is not converged "
                                                    "(0 when not checked).")
    points = _table("sweep", "sweep.csv: index, the swept parameters, stick_time [s], ok, "
                             "stick_episodes, reversals, steps (and stick_time_tight, converged; "
                             "lyapunov_exponent [1/s]), one row per point in index order.")
    poincare = _table("poincare", "poincare.csv with sweep.poincare: index, the parameters, k, "
                                  "t, omega, alpha_mod, c per stroboscopic sample; else None.")

    @property
    def values(self) -> dict:
        """The swept values per point: parameter name -> float64 array (row order)."""
        return {name: self.points[name] for name in self.parameters}

    @property
    def stick_time(self) -> np.ndarray:
        """Stick time [s] per point (float64 array, row order)."""
        return self.points["stick_time"]

    def grid(self, column: str = "stick_time") -> np.ndarray:
        """A column of sweep.csv in the sweep's shape (last axis fastest)."""
        return self.points[column].reshape(self.shape)

    def _details(self) -> list[str]:
        axes = ", ".join(f"{n} ({k} values)" for n, k in zip(self.parameters, self.shape))
        return [f"over {axes}; {_number(self.wall_seconds, 3)} s"]

    def plot(self):
        """1-D: stick time against the parameter (the paper's Fig. 3 for the mu
        sweep), unconverged points circled, failed ones marked; 2-D: a heat
        map. Returns the Figure."""
        plt = _pyplot()
        p = self.points
        fig, ax = plt.subplots(figsize=(10, 6))
        if len(self.parameters) == 1:
            x = p[self.parameters[0]]
            order = np.argsort(x, kind="stable")
            ok = p["ok"][order] == 1
            ax.plot(x[order][ok], p["stick_time"][order][ok], ".-", lw=1, color="#2166ac",
                    label="stick time")
            if "converged" in p:
                bad = (p["converged"] == 0) & (p["ok"] == 1)
                ax.plot(x[bad], p["stick_time"][bad], "o", mfc="none", color="#d6604d",
                        label="not converged")
            if (~ok).any():
                ax.plot(x[order][~ok], np.zeros((~ok).sum()), "x", color="black",
                        label="simulation failed")
            ax.set_xlabel(self.parameters[0])
            ax.set_ylabel("total stick time [s]")
            ax.legend()
        else:
            grid = np.where(self.grid("ok") == 1, self.grid(), np.nan)
            x = self.points[self.parameters[0]].reshape(self.shape)[:, 0]
            y = self.points[self.parameters[1]].reshape(self.shape)[0, :]
            mesh = ax.pcolormesh(x, y, grid.T, shading="nearest")
            fig.colorbar(mesh, ax=ax, label="total stick time [s]")
            ax.set_xlabel(self.parameters[0])
            ax.set_ylabel(self.parameters[1])
        ax.grid(True, color="#dddddd")
        fig.tight_layout()
        return fig


class EnsembleResult(Result):
    """An ensemble (``ensemble()``): statistics of the stick time, episode
    count and reversals when inputs are random."""

    samples = _key("samples", "Number of samples N (int).")
    samples_resumed = _key("samples_resumed", "Samples taken from an interrupted earlier run.")
    failed_samples = _key("failed_samples", "Samples whose simulation failed.")
    failures = _key("failures", "The first 10 failed samples (index, message), or None.")
    method = _key("method", "'mc' or 'qmc', as run.")
    replicates = _key("replicates", "Replicates of a qmc ensemble, else None.")
    parameters = _key("parameters", "The random inputs, in order (samples.csv's columns).")
    statistics = _key("statistics", "stick_time [s], episodes, reversals (each count, mean, std, "
                                    "mean_ci95, quantiles, p_zero, min, max), episode_length [s] "
                                    "and episode_position [m].")
    files = _key("files", "The files the job wrote.")
    sample_table = _table("samples", "samples.csv: index[, replicate], the inputs, stick_time "
                                     "[s], episodes, reversals, ok; one row per sample.")
    episode_table = _table("episodes", "episodes.csv: sample, start, end, length [s], position "
                                       "[m] of every stick episode (None with episodes=False).")
    convergence = _table("convergence", "convergence.csv: n, mean, ci95_low, ci95_high of the "
                                        "running mean stick time.")

    @property
    def stick_time(self) -> dict:
        """The statistics of the stick time [s] (statistics['stick_time'])."""
        return self.statistics["stick_time"]

    def _details(self) -> list[str]:
        s = self.stick_time
        low, high = s["mean_ci95"] or (None, None)
        return [f"stick time mean {_number(s['mean'], 6)} s (95% CI {_number(low, 6)} .. "
                f"{_number(high, 6)}), std {_number(s['std'], 4)}, P(no stick) "
                f"{_number(s['p_zero'], 4)}; {_number(self.wall_seconds, 3)} s"]

    def plot(self):
        """The stick-time density with its mean, and the running mean against
        N with its 95% band. Returns the Figure."""
        plt = _pyplot()
        fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5))
        t = self.sample_table["stick_time"][self.sample_table["ok"] == 1]
        left.hist(t, bins=min(60, max(10, int(np.sqrt(len(t))))), density=True, color="#92c5de")
        left.axvline(self.stick_time["mean"], color="#b2182b", label="mean")
        left.set_xlabel("stick time [s]")
        left.set_ylabel("density")
        left.legend()
        c = self.convergence
        right.semilogx(c.n, c.mean, color="#2166ac", label="running mean")
        right.fill_between(c.n, c.ci95_low, c.ci95_high, color="#2166ac", alpha=0.25,
                           label="95% interval")
        right.set_xlabel("samples N")
        right.set_ylabel("mean stick time [s]")
        right.legend()
        fig.tight_layout()
        return fig


class SynthesisResult(Result):
    """A synthesized trace (``synthesize()``): what a lab rig would record."""

    samples = _key("samples", "Number of samples in the trace.")
    stick_time = _key("stick_time", "Stick time of the underlying simulation [s].")
    stick_episodes = _key("stick_episodes", "Number of stick episodes of the simulation.")
    trace = _table("trace", "The trace (trace.csv): t [s] and the recorded channels current "
                            "[A], angle [rad] (and voltage [V]); identify(trace=...) takes it.")

    @property
    def recipe(self) -> dict:
        """trace.json: the recipe that makes the trace again byte for byte."""
        return self._data.get("documents", {}).get("trace")

    def _details(self) -> list[str]:
        return [f"{self.samples} samples, stick time {_number(self.stick_time, 10)} s"]

    def plot(self):
        """The recorded channels against t. Returns the Figure."""
        plt = _pyplot()
        channels = [c for c in ("current", "angle", "voltage") if c in self.trace]
        fig, axes = plt.subplots(len(channels), 1, sharex=True, figsize=(10, 2.5 * len(channels)),
                                 squeeze=False)
        units = {"current": "A", "angle": "rad", "voltage": "V"}
        for ax, c in zip(axes[:, 0], channels):
            ax.plot(self.trace.t, self.trace[c], ".", ms=1.5, color="#404040")
            ax.set_ylabel(f"{c} [{units[c]}]")
            ax.grid(True, color="#dddddd")
        axes[-1, 0].set_xlabel("t [s]")
        fig.tight_layout()
        return fig


class FitResult(Result):
    """A fit (``identify()``): estimates with uncertainties, identifiability
    and whether the model explains the data."""

    adequate = _key("adequate", "True if the model explains the data: every channel's tests "
                                "(chi2, Ljung-Box, runs, stick exits) pass.")
    parameters = _key("parameters", "Per fitted name: estimate, std_error (None = infinite), "
                                    "ci95, initial, lower, upper, space, at_bound, "
                                    "identifiability ('ok', 'poor', 'not identifiable').")
    identifiable = _key("identifiable", "True if every fitted parameter is identifiable.")
    warnings = _key("warnings", "The fit's warnings (also issued as StickslipWarning).")
    notes = _key("notes", "What the fit decided itself: an estimated start, a smoothed "
                          "voltage, dropped outliers, a time origin.")
    channels = _key("channels", "Per experiment and channel: samples, sigma, rmse, chi2, "
                                "ljung_box_p, runs_z, adequate, ...")
    rmse = _key("rmse", "Root-mean-square residual per channel (unweighted).")
    cost = _key("cost", "1/2 sum of weighted residuals squared.")
    iterations = _key("iterations", "Solver iterations.")
    simulations = _key("simulations", "Simulations run by the fit.")
    method = _key("method", "'single_shooting' or 'multiple_shooting'.")
    comparison = _key("comparison", "With fit.candidates: the model comparison (chosen, "
                                    "candidates, likelihood_ratio_tests), else None.")
    profiles = _key("profiles", "With fit.profile: the profile-likelihood intervals, else None.")

    @property
    def estimates(self) -> dict:
        """Fitted name -> estimate."""
        return {k: v["estimate"] for k, v in self.parameters.items()}

    @property
    def std_errors(self) -> dict:
        """Fitted name -> standard error (None = infinite)."""
        return {k: v["std_error"] for k, v in self.parameters.items()}

    @property
    def correlation(self) -> np.ndarray:
        """The correlation matrix of the estimates (names: ``correlation_names``)."""
        return np.array(self._data["correlation"]["matrix"], dtype=float)

    @property
    def correlation_names(self) -> list:
        """The names of the rows and columns of ``correlation``."""
        return self._data["correlation"]["names"]

    @property
    def fits(self) -> list:
        """Per experiment, the measured and fitted channels and their residuals
        (fit.csv, or fit_<k>.csv with several experiments): t, current,
        current_fit, current_residual, angle, angle_fit, angle_residual."""
        tables = self.tables
        if "fit" in tables:
            return [tables["fit"]]
        return [tables[k] for k in sorted((k for k in tables if k.startswith("fit_")),
                                          key=lambda k: int(k[4:]))]

    @property
    def fit(self):
        """The first experiment's table of ``fits`` (None if the fit failed)."""
        return self.fits[0] if self.fits else None

    def _details(self) -> list[str]:
        if not self.ok or not self.parameters:
            return []
        line = "; ".join(f"{k} = {v['estimate']:.7g} +- {_number(v['std_error'], 2)}"
                         for k, v in self.parameters.items())
        return [line, f"{'adequate' if self.adequate else 'NOT ADEQUATE'}, "
                      f"{self.simulations} simulations, {_number(self.wall_seconds, 3)} s"]

    def plot(self, experiment: int = 0):
        """Each fitted channel, measured and fitted, above its residual (the
        CLI's identify.png). Returns the Figure."""
        plt = _pyplot()
        table = self.fits[experiment]
        channels = [c for c in ("current", "angle") if c in table]
        units = {"current": "A", "angle": "rad"}
        fig, axes = plt.subplots(2 * len(channels), 1, sharex=True,
                                 figsize=(11, 3 * 2 * len(channels)), squeeze=False)
        for k, c in enumerate(channels):
            top, bottom = axes[2 * k, 0], axes[2 * k + 1, 0]
            top.plot(table.t, table[c], ".", ms=2, color="#999999", label="measured")
            top.plot(table.t, table[c + "_fit"], lw=1.2, color="#2166ac", label="fitted")
            top.set_ylabel(f"{c} [{units[c]}]")
            top.legend(loc="upper right")
            bottom.plot(table.t, table[c + "_residual"], ".", ms=2, color="#4d4d4d")
            bottom.set_ylabel(f"residual [{units[c]}]")
            for ax in (top, bottom):
                ax.grid(True, color="#dddddd")
        axes[-1, 0].set_xlabel("t [s]")
        title = ", ".join(f"{k} = {v:.6g}" for k, v in self.estimates.items())
        axes[0, 0].set_title(f"{title}  [{'adequate' if self.adequate else 'NOT ADEQUATE'}]")
        fig.tight_layout()
        return fig


class DesignResult(Result):
    """A voltage design (``optimize()``)."""

    profile = _key("profile", "The designed voltage, exactly a job's 'voltage' object: "
                              "simulate(voltage=result.profile) runs it.")
    best_parameters = _key("best_parameters", "The family's parameters of the design.")
    objective = _key("objective", "type, value, baseline (and reduction for stick time).")
    best = _key("best", "The design's scores: objective, stick_time, ..., constraints.")
    baseline = _key("baseline", "The job's own voltage scored the same way.")
    constraints = _key("constraints", "The design's peak, rms, power and their limits.")
    robustness = _key("robustness", "The re-check of the optimum at tighter tolerance.")
    history = _table("history", "history.csv: evaluation, stage, objective, best.")
    best_trajectory = _table("best_trajectory", "best_trajectory.csv: t, v, omega, c, mode of "
                                                "the design.")

    def _details(self) -> list[str]:
        o = self.objective or {}
        return [f"{o.get('type')}: {_number(o.get('value'), 6)} against the baseline's "
                f"{_number(o.get('baseline'), 6)}; profile {self.profile}"]

    def plot(self):
        """The designed voltage and the speed it gives, and the search's best
        objective against evaluations. Returns the Figure."""
        plt = _pyplot()
        fig, axes = plt.subplots(3, 1, figsize=(10, 8))
        tr = self.best_trajectory
        axes[0].plot(tr.t, tr.v, lw=0.8, color="#762a83")
        axes[0].set_ylabel("v [V]")
        axes[1].plot(tr.t, tr.omega, lw=0.8, color="#2166ac")
        axes[1].set_ylabel("dα/dt [rad/s]")
        axes[1].set_xlabel("t [s]")
        h = self.history
        axes[2].plot(h.evaluation, h.objective, ".", ms=3, color="#999999", label="evaluated")
        axes[2].plot(h.evaluation, h.best, color="#b2182b", label="best so far")
        axes[2].set_xlabel("evaluation")
        axes[2].set_ylabel("objective")
        axes[2].legend()
        for ax in axes:
            ax.grid(True, color="#dddddd")
        fig.tight_layout()
        return fig

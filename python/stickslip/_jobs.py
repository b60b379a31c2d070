"""Jobs: the objects a JSON job file holds, run by the CLI's own parser and runner.

Every function of the package makes a job (a dict with the keys of
cli/SCHEMA.md), serialises it to JSON text and hands it to the C++ core,
which parses it with the CLI's parser (so defaults, validation and messages
are the CLI's) and runs it with the CLI's runner into a result directory (a
private temporary one unless ``out`` is given). The result is read back from
those files: ``result.json`` with Python's ``json`` and the CSV files with
``strtod``, both correctly rounded, so every number is the one the CLI
writes, bit for bit.
"""

from __future__ import annotations

import inspect
import json
import math
import os
import shutil
import sys
import tempfile
import warnings

import numpy as np

from . import _core
from ._tables import Table

__all__ = ["InputError", "RunError", "StickslipWarning"]


class InputError(ValueError):
    """Bad input: the job, a data file or an argument is wrong.

    ``str(error)`` is the line ``stickslip run`` prints for the same input,
    without its ``error: `` prefix: ``"<where>: <message>"``, where is the
    function that took the job (``simulate``, ``job`` for ``run(dict)``, the
    job file for ``run(path)``) or the data file and line at fault.

    Attributes:
        location: the ``<where>`` part.
        message: the message after it (``"mu = -1: must be >= 0"``).
    """

    def __init__(self, line: str, location: str = "", message: str = ""):
        super().__init__(line)
        self.location = location
        self.message = message or line


class RunError(RuntimeError):
    """A run that could not finish: a limit reached (``limits``), a result
    that could not be written. The message is the CLI's line (exit code 1).
    A simulation that fails is not an error: its result has ``ok`` False."""


class StickslipWarning(UserWarning):
    """A warning of a job (the CLI prints it as ``warning: ...`` on stderr):
    an energy ledger that does not balance, a fit whose parameters are
    correlated, a model that does not explain the data."""


def _forward(data: bytes) -> None:
    """The job's stderr text: ``warning:`` lines become StickslipWarnings,
    the rest (progress, notes) goes to ``sys.stderr``."""
    text = data.decode("utf-8", "replace")
    rest = []
    for line in text.splitlines(keepends=True):
        if line.startswith("warning: ") and line.endswith("\n"):
            warnings.warn(line[len("warning: "):].rstrip("\n"), StickslipWarning, stacklevel=4)
        else:
            rest.append(line)
    if rest and sys.stderr is not None:
        sys.stderr.write("".join(rest))
        sys.stderr.flush()


_core.set_hooks(InputError, RunError, _forward)


# ---- Arguments ----------------------------------------------------------------

class Default:
    """The default of a keyword argument: the CLI's own. A keyword left at its
    Default is not sent with the job, so the CLI's parser fills it in (and a
    derived default, such as ``mu_static = mu``, stays derived)."""

    __slots__ = ("text",)

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text


def given(values: dict) -> dict:
    """The entries of ``values`` that are not left at their Default."""
    return {k: v for k, v in values.items() if not isinstance(v, Default)}


def _field(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def clean(value, path: str = "", name: str = "job"):
    """``value`` as plain JSON data: numpy scalars and arrays, tuples and
    paths converted; a NaN, an infinity or an object JSON cannot hold is an
    InputError naming the field (located at `name`, the job's name)."""
    def fail(message):
        raise InputError(f"{name}: {message}", name, message)

    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                fail(f"{_field(path, repr(key))}: keys must be strings")
            out[key] = clean(item, _field(path, key), name)
        return out
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    elif isinstance(value, (list, tuple, np.ndarray)):
        return [clean(item, f"{path}[{i}]", name) for i, item in enumerate(value)]
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            fail(f"{path or 'value'} = {value}: must be a finite number "
                 "(JSON has no NaN or infinity)")
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    fail(f"field \"{path}\" must be a number, string, bool, list or dict, "
         f"got {type(value).__name__}")


def threads_value(threads, name: str):
    """``threads`` as the CLI's ``--threads`` takes it: None (the job's own
    setting) or an integer in [0, 4096], 0 = all cores."""
    if threads is None:
        return None
    if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)) \
            or not 0 <= int(threads) <= 4096:
        message = f"threads = {threads!r}: must be an integer in [0, 4096] (0 = all cores)"
        raise InputError(f"{name}: {message}", name, message)
    return int(threads)


def progress_value(progress, name: str):
    """(print the CLI's progress lines, callback or None) for ``progress``."""
    if progress is True:
        return True, None
    if progress is False or progress is None:
        return False, None
    if callable(progress):
        return False, progress
    message = f"progress = {progress!r}: must be True, False or a callable(done, total)"
    raise InputError(f"{name}: {message}", name, message)


# ---- Running ------------------------------------------------------------------

class Workspace:
    """A private temporary directory for one call (result directory, traces
    given as arrays), removed when the call ends, whatever ends it."""

    def __init__(self):
        self.path = None

    def dir(self) -> str:
        if self.path is None:
            self.path = tempfile.mkdtemp(prefix="stickslip-")
        return self.path

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.path is not None:
            shutil.rmtree(self.path, ignore_errors=True)
        return False


def read_result(directory: str) -> dict:
    """result.json of a result directory, with its CSV files under
    ``"tables"`` (file stem -> Table) and its other JSON files under
    ``"documents"`` (file stem -> dict)."""
    with open(os.path.join(directory, "result.json"), encoding="utf-8") as f:
        result = json.load(f)
    tables, documents = {}, {}
    for entry in sorted(os.listdir(directory)):
        path = os.path.join(directory, entry)
        if entry.endswith(".csv"):
            tables[entry[:-len(".csv")]] = Table(_core.read_table(path), entry[:-len(".csv")])
        elif entry.endswith(".json") and entry != "result.json":
            with open(path, encoding="utf-8") as f:
                documents[entry[:-len(".json")]] = json.load(f)
    result["tables"] = tables
    result["documents"] = documents
    return result


def job_source(job, name: str):
    """(JSON text, job file path) of a job given as a dict or as a path."""
    if isinstance(job, (str, os.PathLike)):
        return "", os.fspath(job)
    if not isinstance(job, dict):
        message = f"job = {type(job).__name__}: must be a dict (a job as a JSON file holds it) or a job file's path"
        raise InputError(f"{name}: {message}", name, message)
    return json.dumps(clean(job, name=name), allow_nan=False), ""


def execute(job, *, name: str, out=None, threads=None, progress=True, base_dir=None,
            workspace: Workspace | None = None) -> dict:
    """Runs ``job`` as ``stickslip run`` does and returns result.json as a
    dict, its CSV files under ``"tables"``, the run's summary line under
    ``"summary"`` and the result directory (None when private) under
    ``"directory"``."""
    text, path = job_source(job, name)
    threads = threads_value(threads, name)
    lines, callback = progress_value(progress, name)
    job_dir = "" if base_dir is None else os.fspath(base_dir)
    with (workspace or Workspace()) as ws:
        out_dir = os.path.join(ws.dir(), "result") if out is None else os.fspath(out)
        report = _core.run(text, path, name, job_dir, out_dir, threads, lines, callback)
        result = read_result(out_dir)
    result["summary"] = report["message"]
    result["directory"] = None if out is None else os.path.abspath(out_dir)
    return result


# ---- Signatures ---------------------------------------------------------------

def _scenario_keywords():
    rows = _core.params()
    shown = {"= mu": "<mu>", "v(0)/r": "<v(0)/r>", "none": "None", "quadratic": "'quadratic'"}
    table = []
    for row in rows:
        text = shown.get(row["default_text"], row["default_text"])
        table.append((row["name"], text, row["unit"], row["bounds"], row["description"]))
    table.append(("voltage", "<the sine v0, v1, omega_v>", "-", "",
                  'the voltage profile: {"type": "sine" | "constant" | "fourier" | '
                  '"piecewise_linear", ...}; not together with v0, v1, omega_v'))
    table.append(("solver", "<libsim's defaults>", "-", "",
                  'integrator settings: {"method", "rtol", "atol", "max_step", "max_steps", '
                  '"max_events", "preset", "current_tol_scale"}'))
    table.append(("description", "''", "-", "", "free text, copied into the result"))
    return table


SCENARIO_KEYWORDS = _scenario_keywords()


def scenario_doc(exclude=()) -> str:
    """The docstring section that lists the scenario keywords."""
    lines = ["", "Scenario keywords (top-level keys of every job; cli/SCHEMA.md, `params()`):"]
    for name, default, unit, bounds, description in SCENARIO_KEYWORDS:
        if name in exclude:
            continue
        unit_text = f" [{unit}]" if unit not in ("", "-", "1") else ""
        bounds_text = f", {bounds}" if bounds else ""
        lines.append(f"    {name}: {description}{unit_text}; default {default}{bounds_text}")
    lines.append("    Any other keyword is passed on as a top-level key of the job "
                 "(an unknown one is an InputError naming the closest valid key).")
    return "\n".join(lines)


def with_scenario(exclude=()):
    """Adds the scenario keywords to the decorated function's signature and
    docstring (the function takes them through its ``**keys``)."""
    def decorate(func):
        signature = inspect.signature(func)
        own = [p for p in signature.parameters.values() if p.kind is not p.VAR_KEYWORD]
        rest = [p for p in signature.parameters.values() if p.kind is p.VAR_KEYWORD]
        names = {p.name for p in own}
        extra = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=Default(default))
                 for name, default, *_ in SCENARIO_KEYWORDS
                 if name not in exclude and name not in names]
        func.__signature__ = signature.replace(parameters=own + extra + rest)
        func.__doc__ = inspect.cleandoc(func.__doc__ or "") + "\n" + scenario_doc(exclude)
        return func
    return decorate

"""`stickslip schema` checked by an independent validator (Debian's
python3-jsonschema, draft 2020-12) against what `stickslip validate` accepts:
the shipped configs are valid for both, hostile jobs invalid for both, and at
every published bound of a table-driven key the two agree on either side."""

import json
import pathlib
import subprocess

import pytest
from jsonschema import Draft202012Validator

from conftest import CLI, ROOT


@pytest.fixture(scope="module")
def validator():
    p = subprocess.run([CLI, "schema"], capture_output=True, text=True, check=True)
    schema = json.loads(p.stdout)
    Draft202012Validator.check_schema(schema)  # the document itself is a valid schema
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    return Draft202012Validator(schema)


def cli_accepts(job, tmp_path, name="job.json"):
    """`stickslip validate` on `job` written to tmp_path: True (exit 0),
    False (exit 2, one error line); anything else fails the test."""
    path = tmp_path / name
    path.write_text(json.dumps(job))
    p = subprocess.run([CLI, "validate", str(path)], capture_output=True, text=True)
    assert p.returncode in (0, 2), p.stderr
    if p.returncode == 2:
        assert p.stderr.count("\n") == 1 and p.stderr.startswith("error: "), p.stderr
    return p.returncode == 0


def load_config(name):
    """A shipped config with its data files made absolute, so that it can be
    validated from another directory."""
    job = json.loads((ROOT / "configs" / name).read_text())
    if "trace" in job:
        job["trace"] = str((ROOT / "configs" / job["trace"]).resolve())
    return job


CONFIGS = sorted(p.name for p in (ROOT / "configs").glob("*.json"))


@pytest.mark.parametrize("name", CONFIGS)
def test_every_config_is_valid_for_both(validator, name, tmp_path):
    job = load_config(name)
    errors = [e.message for e in validator.iter_errors(job)]
    assert errors == []
    assert cli_accepts(job, tmp_path)


def test_a_schema_key_is_accepted(validator, tmp_path):
    job = load_config("paper_simulate.json")
    job["$schema"] = "stickslip.schema.json"
    assert validator.is_valid(job)
    assert cli_accepts(job, tmp_path)


def mutate(name, changes):
    """The config with each key at a dotted path of `changes` set to its
    value (None: removed)."""
    job = load_config(name)
    for path, value in changes.items():
        keys = path.split(".")
        obj = job
        for k in keys[:-1]:
            obj = obj.setdefault(k, {})
        if value is None:
            obj.pop(keys[-1], None)
        else:
            obj[keys[-1]] = value
    return job


# Hostile jobs: each is refused by stickslip validate (cli/SCHEMA.md,
# "Strictness"); the schema must refuse it too.
BAD = [
    ("paper_simulate.json", "muu", 1.0),                    # unknown key
    ("paper_simulate.json", "solver.rtoll", 1e-8),          # unknown nested key
    ("paper_simulate.json", "mu", "abc"),                   # wrong type
    ("paper_simulate.json", "mu", -0.5),                    # below the model's bound
    ("paper_simulate.json", "l", 0),                        # l > 0
    ("paper_simulate.json", "solver.rtol", 2),              # rtol in (0, 1)
    ("paper_simulate.json", "solver.method", "rk4"),        # unknown method
    ("paper_simulate.json", "job", "simulat"),              # unknown kind
    ("paper_simulate.json", "centripetal", "cubic"),
    ("paper_simulate.json", "voltage", {"type": "sine", "a": [1]}),  # key of another type
    ("paper_simulate.json", "voltage", {"v0": 1}),          # a voltage needs its type
    ("paper_simulate.json", "voltage", {"type": "piecewise_linear", "times": [0, 1], "values": [1, 2], "v0": 1}),
    ("paper_simulate.json", "voltage", {"type": "fourier", "a": [0] * 1001}),  # at most 1000 harmonics
    ("paper_simulate.json", "voltage", {"type": "sine", "omega_v": -1}),
    ("paper_simulate.json", "voltage", {"type": "constant", "csv": "v.csv"}),
    ("paper_simulate.json", "friction_field", {"x": [], "mu_static": [1.0]}),  # mu is required
    ("paper_simulate.json", "limits", {"wall_seconds": 0}),
    ("paper_simulate.json", "sensitivity", {"tight_factor": 1}),
    ("paper_fig3.json", "sweep", None),                     # a sweep needs "sweep"
    ("paper_fig3.json", "sweep.threads", -1),
    ("ensemble_mu_uniform.json", "ensemble.samples", 0),
    ("ensemble_mu_uniform.json", "ensemble.parameters", {"mu": {"distribution": "uniform", "lower": 0.5}}),
    ("ensemble_mu_uniform.json", "ensemble.seed", 2**53 + 1),
    ("ensemble_mu_uniform.json", "output.quantiles", [0.5, 1.5]),
    ("ensemble_mu_uniform.json", "output.episode", False),      # unknown output key
    ("ensemble_mu_lognormal_qmc.json", "ensemble.sequence", "sobel"),
    ("ensemble_friction_field.json", "ensemble.friction_field.rate", -2),
    ("ensemble_friction_field.json", "ensemble.friction_field.mu", None),   # required
    ("ensemble_friction_field.json", "ensemble.friction_field.x_range", [-0.005]),
    ("paper_fig3.json", "sweep.parameter", None),           # an axis needs its parameter
    ("paper_fig3.json", "sweep.values", [1.0]),             # values and a range
    ("paper_fig3.json", "sweep.stop", None),                # a range needs start, stop, step
    ("paper_fig3.json", "sweep.grid", [{"parameter": "mu", "values": [1]}, {"parameter": "v1", "values": [1]}]),
    ("paper_fig3.json", "output.plots", False),
    ("identify_example.json", "fit.starts", 0),
    ("identify_example.json", "fit.max_iterations", 100001),
    ("identify_example.json", "fit.loss", "l1"),
    ("identify_example.json", "fit.window", -1),
    ("identify_example.json", "fit.shooting.continuity", []),
    ("identify_example.json", "fit.profile", {"step": 0}),
    ("identify_example.json", "t_a", 10),                   # identify takes each trace's horizon
    ("identify_example.json", "sigma_current", 0),          # > 0 or "estimate"
    ("identify_example.json", "trace", None),               # "trace" or "experiments"
    ("identify_example.json", "trace", 5),
    ("identify_example.json", "channels", ["current", "voltage"]),
    ("identify_example.json", "channels", []),
    ("synthesize_mu10_noisy.json", "synthesize.sample_rate", 0),
    ("synthesize_mu10_noisy.json", "synthesize.channels", ["voltage"]),
    ("design_paper_mu2.json", "search.global_samples", 0),
    ("design_paper_mu2.json", "budget.v_peak", -1),
    ("design_paper_mu2.json", "family", {"type": "sine", "harmonics": 3}),  # key of another type
    ("design_paper_mu2.json", "family", {"type": "fourier", "knots": 4}),
    ("design_paper_mu2.json", "family", {"harmonics": 3}),  # a family needs its type
    ("design_paper_mu2.json", "family", {"type": "piecewise_linear", "knots": 1}),
    ("design_paper_mu2.json", "family.bounds", {"v0": [0]}),
    ("design_paper_mu2.json", "objective", {"type": "d_optimal", "t_skip": 1}),
    ("design_paper_mu2.json", "output.sample_interval", 0),
    ("design_paper_mu2.json", "output.plots", True),
]


@pytest.mark.parametrize("name,path,value", BAD)
def test_hostile_jobs_are_invalid_for_both(validator, name, path, value, tmp_path):
    job = mutate(name, {path: value})
    assert not cli_accepts(job, tmp_path)
    assert not validator.is_valid(job)


def bounded_keys(schema, prefix=""):
    """(dotted key, property schema) of every number or integer key with a
    published bound, in the object schema given."""
    for key, s in schema.get("properties", {}).items():
        if s.get("type") == "object" and "properties" in s:
            yield from bounded_keys(s, prefix + key + ".")
        elif s.get("type") in ("number", "integer") and any(
                b in s for b in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum")):
            yield prefix + key, s


def edge_values(s):
    """(value, inside) pairs at each published bound: the bound itself (inside
    when closed) and a value just beyond it. "Just" is 1e-6 relative (or
    absolute at 0), far above rounding and far below any range's width."""
    step = lambda x: 1e-6 * max(abs(x), 1.0)
    out = []
    if "minimum" in s:
        x = s["minimum"]
        out += [(x, True), (x - (1 if s["type"] == "integer" else step(x)), False)]
    if "exclusiveMinimum" in s:
        x = s["exclusiveMinimum"]
        out += [(x, False), (x + step(x), True)]
    if "maximum" in s:
        x = s["maximum"]
        out += [(x, True), (x + (1 if s["type"] == "integer" else step(x)), False)]
    if "exclusiveMaximum" in s:
        x = s["exclusiveMaximum"]
        out += [(x, False), (x - step(x), True)]
    return out


# The table-driven objects of each kind, and the config whose job they
# change. Bounds of the model parameters come from `stickslip params`'s
# table and are checked by tests of their own (test_contracts.py).
TABLES = [("identify_example.json", "fit"), ("synthesize_mu10_noisy.json", "synthesize"),
          ("paper_simulate.json", "solver"), ("design_paper_mu2.json", "search")]


# Keys whose valid range also depends on another key (stated in their
# description): the other key is set so that only the published bound is
# tested. A growing horizon of ratio 1 + 1e-6 from 0.1 s has more stages
# than the 60 allowed (cli/SCHEMA.md, "Limits"): the horizon starts at the
# whole trace instead.
COMPANIONS = {"fit.horizon_growth": ("fit.horizon_start", 0),
              "fit.shooting.max_window": ("fit.shooting.min_window", 1e-6),
              "synthesize.spike_max": ("synthesize.spike_min", 0)}


@pytest.mark.parametrize("name,top", TABLES)
def test_bounds_agree_with_validation(validator, name, top, tmp_path):
    job = load_config(name)
    kind_schema = next(b["then"] for b in validator.schema["allOf"]
                       if b["if"]["properties"]["job"]["const"] == job["job"])
    disagreements = []
    checked = 0
    for key, s in bounded_keys(kind_schema["properties"][top], top + "."):
        for value, inside in edge_values(s):
            if s["type"] == "integer":
                value = int(value)
            changes = dict([COMPANIONS[key]]) if key in COMPANIONS else {}
            changes[key] = value
            mutated = mutate(name, changes)
            by_schema = validator.is_valid(mutated)
            by_cli = cli_accepts(mutated, tmp_path)
            checked += 1
            if by_schema != inside or by_cli != inside:
                disagreements.append(f"{key} = {value}: published {'inside' if inside else 'outside'},"
                                     f" schema {by_schema}, stickslip validate {by_cli}")
    assert checked >= 8, checked  # each table has several bounded keys
    assert disagreements == [], "\n".join(disagreements)


def test_schema_md_tables_are_the_field_tables():
    """The tables of cli/SCHEMA.md marked `stickslip schema --markdown` are
    what that command prints now (scripts/schema_tables.py rewrites them)."""
    p = subprocess.run(["/usr/bin/env", "python3", str(ROOT / "scripts" / "schema_tables.py"),
                        "--check", "--cli", CLI], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    text = (ROOT / "cli" / "SCHEMA.md").read_text()
    assert text.count("<!-- stickslip schema --markdown ") >= 7


def test_markdown_path_errors_name_the_path():
    p = subprocess.run([CLI, "schema", "--markdown", "identify.fitt"], capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr == 'error: --markdown "identify.fitt": no object "fitt" there (did you mean "fit"?)\n'

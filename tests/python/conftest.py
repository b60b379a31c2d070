"""Shared helpers of the Python package's tests (tests/python/, run by CTest:
tests/python/tests.cmake). The package is the build tree's (PYTHONPATH), the
CLI the built one (STICKSLIP_CLI); tests run from the repository root."""

import csv
import json
import os
import pathlib
import struct
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("STICKSLIP_CLI", str(ROOT / "build" / "cli" / "stickslip"))


def run_cli(job_file, out_dir, *args, check=True):
    """`stickslip run job_file --out out_dir -q args...`; the completed process."""
    p = subprocess.run([CLI, "run", str(job_file), "--out", str(out_dir), "-q", *args],
                       capture_output=True, text=True, cwd=ROOT)
    if check and p.returncode != 0:
        raise AssertionError(f"stickslip run {job_file} exited {p.returncode}: {p.stderr}")
    return p


def read_csv(path):
    """A CSV file the CLI wrote, parsed independently of the package: Python's
    csv module and float() (correctly rounded), column name -> list of
    float, or of str for a column that is not numeric."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns = {}
    for k, name in enumerate(header):
        cells = [r[k] for r in body]
        try:
            columns[name] = [float(c) for c in cells]
        except ValueError:
            columns[name] = cells
    return columns


def same_float(a: float, b: float) -> bool:
    """Bit for bit (so 0.0 and -0.0 differ; NaN equals NaN of the same bits)."""
    return struct.pack("<d", a) == struct.pack("<d", b)


def assert_same_json(expected, actual, path="", skip=("wall_seconds",)):
    """Every value of `expected` (the CLI's result.json) is in `actual`, of
    the same JSON type and, for numbers, the same double bit for bit. Keys
    in `skip` (the run's wall-clock time) are not compared."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict), f"{path}: {type(actual).__name__}, expected an object"
        missing = set(expected) - set(actual)
        assert not missing, f"{path}: keys missing: {sorted(missing)}"
        for key, value in expected.items():
            if key not in skip:
                assert_same_json(value, actual[key], f"{path}.{key}", skip)
    elif isinstance(expected, list):
        assert isinstance(actual, list), f"{path}: {type(actual).__name__}, expected a list"
        assert len(expected) == len(actual), f"{path}: {len(actual)} items, expected {len(expected)}"
        for i, (e, a) in enumerate(zip(expected, actual)):
            assert_same_json(e, a, f"{path}[{i}]", skip)
    elif isinstance(expected, float):
        assert isinstance(actual, float) and same_float(expected, actual), \
            f"{path}: {actual!r}, expected {expected!r}"
    else:
        assert type(expected) is type(actual) and expected == actual, \
            f"{path}: {actual!r}, expected {expected!r}"


def assert_same_table(expected: dict, table, name=""):
    """A table (read_csv's, or a Table) against a Table: the same columns in
    the same order and every cell the same (numbers bit for bit)."""
    assert list(expected) == list(table), f"{name}: columns {list(table)}, expected {list(expected)}"
    for column, values in expected.items():
        got = table[column]
        assert len(got) == len(values), f"{name}.{column}: {len(got)} rows, expected {len(values)}"
        values = list(values)
        if values and isinstance(values[0], str):
            assert list(got) == values, f"{name}.{column} differs"
        else:
            want = np.array(values, dtype=float)
            have = got.astype(float)
            bad = np.flatnonzero(want.view(np.int64) != have.view(np.int64))
            assert bad.size == 0, (f"{name}.{column}: row {bad[0]}: {have[bad[0]]!r}, "
                                   f"expected {want[bad[0]]!r} ({bad.size} rows differ)")


def assert_same_result(cli_dir, result: dict):
    """A result dict of the package against the CLI's result directory:
    result.json's every number and every CSV file, bit for bit."""
    cli_dir = pathlib.Path(cli_dir)
    with open(cli_dir / "result.json") as f:
        assert_same_json(json.load(f), result)
    csvs = sorted(p.stem for p in cli_dir.glob("*.csv"))
    assert sorted(result["tables"]) == csvs
    for stem in csvs:
        assert_same_table(read_csv(cli_dir / f"{stem}.csv"), result["tables"][stem], stem)


@pytest.fixture
def job_file(tmp_path):
    """Writes a job dict to a file in tmp_path; returns its path."""
    def write(job, name="job.json"):
        path = tmp_path / name
        path.write_text(json.dumps(job))
        return path
    return write

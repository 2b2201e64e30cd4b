"""Shared by the Python tests: where the CLI and the source tree are (CTest sets both), and the
CLI's own outputs to compare the module against."""
import csv
import os
import pathlib
import subprocess
import tempfile

SOURCE_DIR = pathlib.Path(os.environ["HYDROSTEER_SOURCE_DIR"])
CLI = os.environ["HYDROSTEER_CLI"]
SCENARIOS = SOURCE_DIR / "scenarios"


def cli(*args, check=True, cwd=None, timeout=60):
    """Runs the hydrosteer CLI; returns the CompletedProcess (text)."""
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, check=check,
                          timeout=timeout, cwd=cwd)


def without_keys(path, keys):
    """The bytes of a pretty-printed JSON file (one key per line) without the lines of `keys`:
    fields that are by nature per run (a measured wall time) or per build."""
    kept = []
    for line in pathlib.Path(path).read_bytes().splitlines(keepends=True):
        key = line.strip().split(b":", 1)[0].strip(b'"').decode(errors="replace")
        if key not in keys:
            kept.append(line)
    return b"".join(kept)


def same_bytes(test, a, b, name):
    """Asserts that files a/name and b/name hold the same bytes."""
    left, right = pathlib.Path(a) / name, pathlib.Path(b) / name
    test.assertTrue(left.is_file(), left)
    test.assertTrue(right.is_file(), right)
    test.assertEqual(left.read_bytes(), right.read_bytes(), f"{name} differs")


def read_csv_trace(path):
    """The columns of a trace.csv as name -> list of floats (comment lines skipped). The CLI
    writes shortest round-trip numbers, so float() gives back the exact doubles."""
    with open(path, newline="") as f:
        rows = csv.reader(line for line in f if not line.startswith("#"))
        names = next(rows)
        columns = {name: [] for name in names}
        for row in rows:
            for name, text in zip(names, row):
                columns[name].append(float(text))
    return columns


def scratch():
    return tempfile.TemporaryDirectory(prefix="hydrosteer_pytest_")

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


def cli(*args, check=True):
    """Runs the hydrosteer CLI; returns the CompletedProcess (text)."""
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, check=check,
                          timeout=60)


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

#!/usr/bin/python3
"""Checks `hydrosteer compare`'s table against the runs' summary.json files.

Usage: check_compare_table.py TABLE_FILE DIR...
The table (stdout of compare) must have one row per DIR, starting with DIR, whose scenario and
controller cells are summary.json's and whose cell under each metric's name equals that metric
of summary.json to the printed precision (4 significant digits). Every metric of every
summary.json (`metrics` and the whole-run window's NRMSE, IAE, saturated fraction, command-
increment RMS, ...) must be a column. Exit 0 when all hold, 1 with one line per mismatch.
"""
import json
import math
import os
import sys

# As python/plot_run.py: window keys that repeat `metrics` or only place the window.
WINDOW_DUPLICATES = {"rmse_m", "peak_abs_error_m", "peak_abs_command_V", "rms_command_V",
                     "samples", "start_s", "end_s"}


def main():
    table_file, dirs = sys.argv[1], sys.argv[2:]
    with open(table_file) as f:
        lines = [line.rstrip("\n") for line in f if line.strip()]
    header = lines[0].split()
    rows = {line.split()[0]: line.split() for line in lines[2:] if line.split()[0] in dirs}
    problems = []
    for d in dirs:
        with open(os.path.join(d, "summary.json")) as f:
            summary = json.load(f)
        row = rows.get(d)
        if row is None:
            problems.append(f"no row for {d}")
            continue
        if len(row) != len(header):
            problems.append(f"{d}: {len(row)} cells, {len(header)} columns")
            continue
        cells = dict(zip(header, row))
        if cells.get("scenario") != summary["scenario"]["name"]:
            problems.append(f"{d}: scenario {cells.get('scenario')}, summary.json "
                            f"{summary['scenario']['name']}")
        if cells.get("controller") != summary["run"]["controller"]:
            problems.append(f"{d}: controller {cells.get('controller')}")
        # The whole-run metrics: `metrics`, then the whole-run window's other numbers.
        expected = dict(summary["metrics"])
        for key, value in summary.get("metrics_windows", {}).get("whole_run", {}).items():
            if key not in expected and key not in WINDOW_DUPLICATES:
                expected[key] = value
        for required in ("nrmse", "iae_m_s", "saturated_fraction", "command_increment_rms_V"):
            if required not in expected:
                problems.append(f"{d}: summary.json has no whole-run {required}")
        for key, value in expected.items():
            if key not in cells:
                problems.append(f"{d}: metric {key} is not a column")
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                continue
            printed = float(cells[key])
            if not math.isclose(printed, value, rel_tol=6e-4, abs_tol=1e-300):
                problems.append(f"{d}: {key} printed {cells[key]}, summary.json {value}")
    for p in problems:
        print(p)
    print(f"{len(dirs)} rows, {len(header) - 4} metric columns checked; {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

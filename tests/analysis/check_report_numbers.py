#!/usr/bin/python3
"""Checks that the per-scenario tables of report.md carry metrics.json's numbers.

Usage: check_report_numbers.py DIR   (the output directory of `hydrosteer reproduce`)

For each scenario section (### 4.2.1 ... ### 4.2.4) the table row of each controller must show
the simulated RMSE and peak after the transient window (tuned gains) and the paper's RMSE and
peak (Table 2) or NRMSE (Table 3) from metrics.json, to the 3 significant digits printed.
Read independently of python/make_report.py: the cells are parsed back into numbers.
Exit 0 when every cell matches, 1 with one line per mismatch.
"""
import json
import math
import os
import re
import sys

SECTIONS = {
    "4.2.1": "paper_4_2_1_no_disturbance",
    "4.2.2": "paper_4_2_2_uncertain_parameters",
    "4.2.3": "paper_4_2_3_external_disturbance",
    "4.2.4": "paper_4_2_4_prototype",
}
CONTROLLERS = ["PID", "ABC", "ABSMC-DO"]


def tables_by_section(lines):
    """{'4.2.1': {controller: [cells]}} from the first table under each '### 4.2.x' heading."""
    tables, section = {}, None
    for line in lines:
        heading = re.match(r"^### (4\.2\.\d)\b", line)
        if heading:
            section = heading.group(1)
            continue
        if line.startswith("#"):
            section = None
        if section and line.startswith("| ") and not line.startswith("| controller"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            tables.setdefault(section, {}).setdefault(cells[0], cells)
    return tables


def close(printed, value_mm):
    try:
        x = float(printed.split()[0])
    except ValueError:
        return False
    return math.isclose(x, value_mm, rel_tol=6e-3)


def main():
    out = sys.argv[1]
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    with open(os.path.join(out, "report.md")) as f:
        tables = tables_by_section(f.read().split("\n"))
    runs = {(r["scenario"], r["controller"]): r for r in m["runs"] if r["gains_source"] == "tuned"}
    problems, checked = [], 0
    for section, scenario in SECTIONS.items():
        table = tables.get(section)
        if table is None:
            problems.append(f"no table under ### {section}")
            continue
        for i, c in enumerate(CONTROLLERS):
            row = table.get(c)
            run = runs.get((scenario, c))
            if row is None or run is None:
                problems.append(f"{section}: no row or run for {c}")
                continue
            w = run["after_transient"]
            if section == "4.2.4":
                p = m["paper"]["table3"][i]
                expected = {2: 1e3 * w["rmse_m"], 3: 1e3 * p["rmse_m"], 4: 100 * w["nrmse"],
                            5: 100 * p["nrmse"]}
            else:
                p = m["paper"]["table2"][i]["scenarios"][int(section[-1]) - 1]
                expected = {0: 1e3 * w["peak_abs_error_m"], 1: 1e3 * p["peak_abs_error_m"],
                            2: 1e3 * w["rmse_m"], 3: 1e3 * p["rmse_m"]}
            offset = 1  # cells[0] is the controller
            for column, value in expected.items():
                cell = row[column + offset]
                checked += 1
                if not close(cell, value):
                    problems.append(f"{section} {c} column {column + offset + 1}: printed "
                                    f"'{cell}', metrics.json {value:.4g}")
    for p in problems:
        print(p)
    print(f"{checked} table cells checked against metrics.json; {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

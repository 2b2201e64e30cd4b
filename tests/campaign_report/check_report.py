#!/usr/bin/python3
"""Checks a `hydrosteer campaign report` markdown file against its database.

  check_report.py REPORT.md DB [--threshold METRIC=VALUE ...] [--worst N]
                  [--expect-wilson CONTROLLER=LOW,HIGH ...] [--expect-first CONTROLLER:METRIC=KEY]
                  [--expect-below-noise CONTROLLER:METRIC=KEY ...] [--replay-dir DIR]

Recomputes from the database, independently of python/campaign_report.py (scipy.stats'
spearmanr for the rank correlations, the Wilson formula written out here), and compares with
what the markdown prints (4 significant digits):
  - the header's stored/total run counts and per-status counts;
  - every figure link: the file exists next to REPORT.md and is a PNG; the figures come before
    the first section;
  - the runs-per-status table and the failure-rate table per controller (runs, not
    completed, over threshold, failures, rate, Wilson bounds);
  - the distribution table (n, not finite, min, median, p95, max);
  - the Spearman table of every controller, metric and parameter, and the rankings (sorted by
    |rho|);
  - the worst-runs table (which runs, in which order) and the replay commands.
--expect-* add known properties of a synthetic campaign: a hand-computed Wilson interval, the
parameter that must rank first, a parameter whose |rho| must stay below the 95 % noise level.
Exit 0 when all hold, 1 with one line per problem.
"""
import argparse
import json
import math
import os
import re
import sqlite3
import sys

import numpy as np
import scipy.stats

STATUSES = ["completed", "diverged", "faulted", "rejected", "oscillating"]
LEADING = ["after_transient_rmse_m", "after_transient_peak_abs_error_m",
           "after_transient_command_increment_rms_V"]
Z = 1.959963984540054

problems = []


def problem(text):
    problems.append(text)


def close(printed, value, what):
    """`printed` (a markdown cell) shows `value` to 4 significant digits."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        if printed != "-":
            problem(f"{what}: printed {printed}, expected '-'")
        return
    try:
        p = float(printed)
    except ValueError:
        problem(f"{what}: printed {printed!r}, expected {value}")
        return
    if not math.isclose(p, value, rel_tol=6e-4, abs_tol=1e-12):
        problem(f"{what}: printed {printed}, database gives {value:.6g}")


def tables(lines):
    """Every markdown table: (index of its header line, header cells, rows of cells)."""
    found = []
    k = 0
    while k < len(lines):
        if lines[k].startswith("| ") and k + 1 < len(lines) and lines[k + 1].startswith("|---"):
            header = [c.strip() for c in lines[k].strip("|").split(" | ")]
            rows = []
            j = k + 2
            while j < len(lines) and lines[j].startswith("| "):
                rows.append([c.strip() for c in re.split(r"(?<!\\)\|", lines[j].strip())[1:-1]])
                j += 1
            found.append((k, header, rows))
            k = j
        else:
            k += 1
    return found


def section_table(lines, all_tables, title):
    """The first table after the line `title`."""
    start = lines.index(title)
    for k, header, rows in all_tables:
        if k > start:
            return header, rows
    raise KeyError(title)


def wilson(k, n):
    p = k / n
    d = 1 + Z * Z / n
    c = (p + Z * Z / (2 * n)) / d
    h = Z / d * math.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n))
    return (0.0 if k == 0 else c - h), (1.0 if k == n else c + h)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("report")
    parser.add_argument("db")
    parser.add_argument("--threshold", action="append", default=[])
    parser.add_argument("--worst", type=int, default=10)
    parser.add_argument("--expect-wilson", action="append", default=[])
    parser.add_argument("--expect-first", action="append", default=[])
    parser.add_argument("--expect-below-noise", action="append", default=[])
    parser.add_argument("--replay-dir")
    args = parser.parse_args()

    db = sqlite3.connect(f"file:{args.db}?mode=ro", uri=True)
    meta_cursor = db.execute("SELECT * FROM campaign")
    meta = dict(zip([d[0] for d in meta_cursor.description], meta_cursor.fetchone()))
    keys = json.loads(meta["parameter_keys"])
    metrics = json.loads(meta["metric_names"])
    controllers = json.loads(meta["controllers"])
    cursor = db.execute("SELECT * FROM runs ORDER BY run_index")
    names = [d[0] for d in cursor.description]
    runs = [dict(zip(names, r)) for r in cursor.fetchall()]
    leading = [m for m in LEADING if m in metrics] or metrics[:3]
    thresholds = {t.split("=")[0]: float(t.split("=")[1]) for t in args.threshold}

    with open(args.report) as f:
        text = f.read()
    lines = text.split("\n")
    all_tables = tables(lines)

    # Header.
    counts = {s: sum(r["status"] == s for r in runs) for s in STATUSES}
    expected = (f"Runs stored: {len(runs)} of {meta['run_count']} (" +
                ", ".join(f"{counts[s]} {s}" for s in STATUSES) + ")")
    if expected not in text:
        problem(f"header lacks '{expected}'")
    if f"commit `{meta['git_commit']}`" not in text or f"hydrosteer {meta['version']}" not in text:
        problem("header lacks the version or the git commit")
    if not lines[0] == f"# Campaign report: {meta['name']}":
        problem(f"first line {lines[0]!r}")

    # Figures: before the first section, existing PNGs.
    first_section = next(k for k, line in enumerate(lines) if line.startswith("## "))
    links = [(k, m.group(1)) for k, line in enumerate(lines)
             for m in [re.match(r"!\[[^\]]*\]\(([^)]+)\)", line)] if m]
    if len(links) < 2 + (1 if keys else 0):
        problem(f"{len(links)} figure links")
    for k, link in links:
        if k > first_section:
            problem(f"figure {link} is not before the first section")
        path = os.path.join(os.path.dirname(args.report), link)
        if not os.path.isfile(path):
            problem(f"figure {link} does not exist")
            continue
        with open(path, "rb") as f:
            if f.read(8) != b"\x89PNG\r\n\x1a\n":
                problem(f"figure {link} is not a PNG")

    # Runs per controller and status.
    _, rows = section_table(lines, all_tables, "## Runs per controller and status")
    by_controller = {row[0]: row for row in rows}
    for c in controllers:
        mine = [r for r in runs if r["controller"] == c]
        row = by_controller.get(c)
        if row is None:
            problem(f"status table: no row for {c}")
            continue
        want = [len(mine)] + [sum(r["status"] == s for r in mine) for s in STATUSES]
        if [int(x) for x in row[1:]] != want:
            problem(f"status table {c}: {row[1:]}, database {want}")

    # Failure rates.
    def over(r):
        return r["status"] == "completed" and any(
            r[m] is None or r[m] > v for m, v in thresholds.items())

    _, rows = section_table(lines, all_tables, "## Failure rates")
    by_controller = {row[0]: row for row in rows}
    wilson_printed = {}
    for c in controllers:
        mine = [r for r in runs if r["controller"] == c]
        n = len(mine)
        not_completed = sum(r["status"] != "completed" for r in mine)
        k_over = sum(over(r) for r in mine)
        failures = not_completed + k_over
        row = by_controller[c]
        if [int(x) for x in row[1:5]] != [n, not_completed, k_over, failures]:
            problem(f"failure table {c}: {row[1:5]}, database {[n, not_completed, k_over, failures]}")
        low, high = wilson(failures, n)
        close(row[5], failures / n, f"{c} failure rate")
        close(row[6], low, f"{c} Wilson low")
        close(row[7], high, f"{c} Wilson high")
        wilson_printed[c] = (float(row[6]), float(row[7]))
    for e in args.expect_wilson:
        c, bounds = e.split("=")
        low, high = (float(x) for x in bounds.split(","))
        got = wilson_printed.get(c)
        if got is None or abs(got[0] - low) > 1e-4 or abs(got[1] - high) > 1e-4:
            problem(f"{c}: Wilson interval {got}, hand-computed ({low}, {high})")

    # Distributions.
    _, rows = section_table(lines, all_tables,
                            "## Distributions of the leading metrics (completed runs)")
    seen = 0
    for row in rows:
        m, c = row[0], row[1]
        values = [r[m] for r in runs if r["controller"] == c and r["status"] == "completed"]
        finite = np.array([v for v in values if v is not None and math.isfinite(v)])
        if int(row[2]) != finite.size or int(row[3]) != len(values) - finite.size:
            problem(f"distribution {m} {c}: n {row[2]}/{row[3]}, database {finite.size}")
        if finite.size:
            for cell, value, what in zip(row[4:], [finite.min(), np.median(finite),
                                                   np.percentile(finite, 95), finite.max()],
                                         ["min", "median", "p95", "max"]):
                close(cell, float(value), f"distribution {m} {c} {what}")
        seen += 1
    if seen != len(leading) * len(controllers):
        problem(f"distribution table has {seen} rows")

    # Sensitivity: every controller's table, and the rankings.
    rho_of = {}
    if keys:
        for c in controllers:
            header, rows = section_table(lines, all_tables, f"### {c}")
            if header[2:] != [f"`{k}`" for k in keys]:
                problem(f"sensitivity {c}: columns {header}")
            if [row[0] for row in rows] != metrics:
                problem(f"sensitivity {c}: rows are not every metric in order")
            for row in rows:
                m = row[0]
                use = [r for r in runs if r["controller"] == c and r["status"] == "completed"
                       and r[m] is not None]
                if int(row[1]) != len(use):
                    problem(f"sensitivity {c} {m}: n {row[1]}, database {len(use)}")
                y = np.array([r[m] for r in use])
                for key, cell in zip(keys, row[2:]):
                    x = np.array([r[key] for r in use])
                    if len(use) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
                        rho = math.nan
                    else:
                        rho = float(scipy.stats.spearmanr(x, y).correlation)
                    rho_of[(c, m, key)] = rho
                    close(cell, rho, f"spearman {c} {m} {key}")
            # The rankings: every leading metric, parameters by |rho| descending.
            start = lines.index(f"### {c}")
            for m in leading:
                prefix = f"- `{m}`, by |rho| (the tornado's order): "
                line = next((x for x in lines[start:] if x.startswith(prefix)), None)
                if line is None:
                    problem(f"{c}: no ranking of {m}")
                    continue
                ranked = re.findall(r"`([^`]+)` (\S+?)(?:,|$)", line[len(prefix):])
                magnitudes = [abs(float(v)) if v != "-" else -1 for _, v in ranked]
                if sorted(k for k, _ in ranked) != sorted(keys):
                    problem(f"{c} {m}: ranking names {ranked}")
                if magnitudes != sorted(magnitudes, reverse=True):
                    problem(f"{c} {m}: ranking not sorted by |rho|: {ranked}")
                for key, value in ranked:
                    close(value, rho_of[(c, m, key)], f"ranking {c} {m} {key}")
                for e in args.expect_first:
                    ec, rest = e.split(":")
                    em, ekey = rest.split("=")
                    if ec == c and em == m and (not ranked or ranked[0][0] != ekey):
                        problem(f"{c} {m}: {ranked[0][0] if ranked else None} ranks first, "
                                f"expected {ekey}")
        for e in args.expect_below_noise:
            ec, rest = e.split(":")
            em, ekey = rest.split("=")
            n = sum(r["controller"] == ec and r["status"] == "completed" and r[em] is not None
                    for r in runs)
            if not abs(rho_of[(ec, em, ekey)]) < Z / math.sqrt(n - 1):
                problem(f"{ec} {em} {ekey}: |rho| {rho_of[(ec, em, ekey)]} not below noise")

    # Worst runs: failures first (not completed, then over threshold), then by RMSE.
    def order(r):
        group = 0 if r["status"] != "completed" else 1 if over(r) else 2
        v = r["after_transient_rmse_m"]
        return (group, -v if v is not None else -math.inf, r["run_index"])

    worst = sorted(runs, key=order)[:args.worst]
    header, rows = next((h, rows) for _, h, rows in all_tables if h[:2] == ["rank", "run"])
    if [int(row[1]) for row in rows] != [r["run_index"] for r in worst]:
        problem(f"worst runs {[row[1] for row in rows]}, database "
                f"{[r['run_index'] for r in worst]}")
    for row, r in zip(rows, worst):
        cells = dict(zip(header, row))
        if cells["controller"] != r["controller"] or not cells["status"].startswith(r["status"]) \
                or cells["seed"] != r["seed"] or int(cells["sample"]) != r["sample_index"]:
            problem(f"worst run {r['run_index']}: {row}")
        for key in keys:
            close(cells[f"`{key}`"], r[key], f"worst run {r['run_index']} {key}")
        for m in leading:
            if f"`{m}`" not in cells:
                problem(f"worst runs: no column {m}")
            else:
                close(cells[f"`{m}`"], r[m], f"worst run {r['run_index']} {m}")
    if args.replay_dir is not None:
        for r in worst:
            command = (f"hydrosteer campaign replay {args.replay_dir} --run {r['run_index']} "
                       f"--out {os.path.join(args.replay_dir, 'replay_' + str(r['run_index']))}")
            if command not in lines:
                problem(f"no line '{command}'")

    for p in problems:
        print(p)
    print(f"{len(runs)} runs, {len(controllers)} controllers, {len(rho_of)} rank correlations, "
          f"{len(worst)} worst runs checked; {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

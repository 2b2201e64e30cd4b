#!/usr/bin/python3
"""Writes a synthetic campaign database with known properties, for the report's tests.

  make_campaign.py DIR KIND [--runs N]

DIR/campaign.sqlite gets the campaign schema of docs/campaigns.md (WAL mode, as the store
writes it). KIND:
  three   three controllers (absmc-do, abc, pid), N runs each (default 100), parameters
          plant.load.mass_kg (uniform), valve.bandwidth_hz (a grid: 40, 80, 120, 160 Hz) and
          sensor.offset_m (uniform, drawn independently):
            after_transient_rmse_m = 1e-4 * mass^1.5          (monotone in the mass only)
            after_transient_peak_abs_error_m = 0.01 / bandwidth (decreasing in the grid axis,
                                                             with ties)
            *_samples: constant (so their rank correlations are undefined)
            every other metric: independent noise; whole_run_nrmse NULL every 7th run
          failures: absmc-do has 3 diverged + 2 faulted (5 of N), abc 1 rejected, pid none;
          the runs that did not complete have NULL metrics.
          run_index = sample_index * 3 + controller index
  one     one controller (pid), N runs (default 60), one parameter plant.load.mass_kg; every
          run completes
  empty   the schema and the campaign row, no runs
  partial as `three` with N runs planned per controller, but only the first half stored
The random draws come from numpy's generator seeded with 12345, so a file is reproducible.
"""
import argparse
import json
import os
import sqlite3
import sys

import numpy as np

# As analysis::metric_columns(): per window the sample count, then the ten reals.
FIELDS = ["samples", "peak_abs_error_m", "rmse_m", "max_abs_reference_m", "nrmse", "iae_m_s",
          "peak_abs_command_V", "rms_command_V", "command_total_variation_V_per_s",
          "command_increment_rms_V", "saturated_fraction"]
METRICS = [f"{w}_{f}" for w in ("whole_run", "after_transient") for f in FIELDS]


def q(name):
    return '"' + name.replace('"', '""') + '"'


def create(path, name, run_count, keys, controllers):
    db = sqlite3.connect(path)
    db.execute("PRAGMA journal_mode = WAL")
    db.execute("CREATE TABLE campaign (name TEXT, resolved_config TEXT, version TEXT, "
               "git_commit TEXT, run_count INTEGER, parameter_keys TEXT, metric_names TEXT, "
               "controllers TEXT, created_utc TEXT, schema_version INTEGER)")
    db.execute("INSERT INTO campaign VALUES (?,?,?,?,?,?,?,?,?,?)",
               (name, "[campaign]\nname = \"" + name + "\"\n", "0.1.0",
                "0123456789abcdef0123456789abcdef01234567", run_count, json.dumps(keys),
                json.dumps(METRICS), json.dumps(controllers), "2026-12-16T08:00:00Z", 1))
    columns = (["run_index INTEGER PRIMARY KEY", "sample_index INTEGER", "controller TEXT",
                "seed TEXT"] + [f"{q(k)} REAL" for k in keys] +
               ["status TEXT CHECK (status IN ('completed','diverged','faulted','rejected'))",
                "message TEXT"] + [f"{q(m)} REAL" for m in METRICS] + ["wall_time_s REAL"])
    db.execute(f"CREATE TABLE runs ({', '.join(columns)})")
    db.commit()
    return db


def insert(db, keys, rows):
    names = (["run_index", "sample_index", "controller", "seed"] + keys +
             ["status", "message"] + METRICS + ["wall_time_s"])
    db.executemany(f"INSERT INTO runs ({', '.join(q(n) for n in names)}) VALUES "
                   f"({', '.join('?' for _ in names)})", rows)
    db.commit()


def metric_values(rng, mass, bandwidth, run_index):
    values = {m: float(rng.uniform(0.1, 1.0)) for m in METRICS}
    values["whole_run_samples"] = 6001.0  # the same for every run: no rank correlation
    values["after_transient_samples"] = 5001.0
    values["after_transient_rmse_m"] = 1e-4 * mass ** 1.5
    values["after_transient_peak_abs_error_m"] = 0.01 / bandwidth
    values["after_transient_command_increment_rms_V"] = float(rng.uniform(0.01, 0.05))
    if run_index % 7 == 0:
        values["whole_run_nrmse"] = None
    return values


FAILURES = {"absmc-do": [(5, "diverged"), (17, "diverged"), (40, "diverged"), (41, "faulted"),
                         (66, "faulted")],
            "abc": [(8, "rejected")], "pid": []}


def rows_three(rng, per_controller, keys, controllers):
    rows = []
    grid = [40.0, 80.0, 120.0, 160.0]
    for sample in range(per_controller):
        mass = float(rng.uniform(5.0, 15.0))
        bandwidth = grid[sample % len(grid)]
        offset = float(rng.uniform(-1e-4, 1e-4))
        for c_index, controller in enumerate(controllers):
            run_index = sample * len(controllers) + c_index
            status, message = "completed", ""
            for s, st in FAILURES[controller]:
                if s == sample:
                    status, message = st, f"synthetic {st} run | sample {s}"
            values = metric_values(rng, mass, bandwidth, run_index)
            if status != "completed":
                values = {m: None for m in METRICS}
            rows.append([run_index, sample, controller, str(2**63 + run_index), mass,
                         bandwidth, offset, status, message] + [values[m] for m in METRICS] +
                        [0.003])
    return rows


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("dir")
    parser.add_argument("kind", choices=["three", "one", "empty", "partial"])
    parser.add_argument("--runs", type=int)
    args = parser.parse_args()
    os.makedirs(args.dir, exist_ok=True)
    path = os.path.join(args.dir, "campaign.sqlite")
    for suffix in ("", "-wal", "-shm"):
        if os.path.exists(path + suffix):
            os.remove(path + suffix)
    rng = np.random.default_rng(12345)
    if args.kind in ("three", "partial"):
        per = args.runs or 100
        keys = ["plant.load.mass_kg", "valve.bandwidth_hz", "sensor.offset_m"]
        controllers = ["absmc-do", "abc", "pid"]
        db = create(path, f"synthetic_{args.kind}", per * 3, keys, controllers)
        rows = rows_three(rng, per, keys, controllers)
        insert(db, keys, rows[: len(rows) // 2] if args.kind == "partial" else rows)
    elif args.kind == "one":
        per = args.runs or 60
        keys = ["plant.load.mass_kg"]
        db = create(path, "synthetic_one", per, keys, ["pid"])
        rows = []
        for k in range(per):
            mass = float(rng.uniform(5.0, 15.0))
            values = metric_values(rng, mass, 100.0, k)
            rows.append([k, k, "pid", str(k + 1), mass, "completed", ""] +
                        [values[m] for m in METRICS] + [0.002])
        insert(db, keys, rows)
    else:
        db = create(path, "synthetic_empty", 10, ["plant.load.mass_kg"], ["pid"])
    db.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

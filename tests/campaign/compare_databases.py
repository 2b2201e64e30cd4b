#!/usr/bin/python3
"""Compares the runs of two campaign databases value for value (bit for bit: SQLite REALs are
IEEE doubles and Python floats hold them exactly), ignoring wall_time_s, which is measured.

Usage: compare_databases.py A.sqlite B.sqlite [--expect-runs N]

Fails (exit 1) when a run is missing from either, a row differs, a run index is stored twice
(impossible with the primary key; checked anyway) or, with --expect-runs, the count is not N.
"""
import argparse
import sqlite3
import struct
import sys


def rows(path):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    columns = [r[1] for r in db.execute("PRAGMA table_info(runs)") if r[1] != "wall_time_s"]
    quoted = ", ".join('"' + c.replace('"', '""') + '"' for c in columns)
    data = db.execute(f"SELECT {quoted} FROM runs ORDER BY run_index").fetchall()
    (distinct,) = db.execute("SELECT COUNT(DISTINCT run_index) FROM runs").fetchone()
    db.close()
    return columns, data, distinct


def bits(value):
    """A float as its 64 bits (so -0.0 != 0.0 and NaN compares), anything else as is."""
    return struct.pack("<d", value) if isinstance(value, float) else value


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--expect-runs", type=int)
    args = parser.parse_args()
    columns_a, a, distinct_a = rows(args.a)
    columns_b, b, distinct_b = rows(args.b)
    problems = []
    if columns_a != columns_b:
        problems.append(f"columns differ: {columns_a} vs {columns_b}")
    for name, data, distinct in ((args.a, a, distinct_a), (args.b, b, distinct_b)):
        if distinct != len(data):
            problems.append(f"{name}: {len(data) - distinct} duplicated run indices")
        if args.expect_runs is not None and len(data) != args.expect_runs:
            problems.append(f"{name}: {len(data)} runs stored, expected {args.expect_runs}")
    by_index_a = {r[0]: r for r in a}
    by_index_b = {r[0]: r for r in b}
    missing_b = sorted(set(by_index_a) - set(by_index_b))
    missing_a = sorted(set(by_index_b) - set(by_index_a))
    if missing_a:
        problems.append(f"{args.a} lacks runs {missing_a[:10]}")
    if missing_b:
        problems.append(f"{args.b} lacks runs {missing_b[:10]}")
    differing = [i for i in sorted(set(by_index_a) & set(by_index_b))
                 if [bits(v) for v in by_index_a[i]] != [bits(v) for v in by_index_b[i]]]
    if differing:
        i = differing[0]
        diff = [(c, x, y) for c, x, y in zip(columns_a, by_index_a[i], by_index_b[i])
                if bits(x) != bits(y)]
        problems.append(f"{len(differing)} runs differ; run {i}: {diff[:5]}")
    if problems:
        print("\n".join(problems))
        return 1
    print(f"identical: {len(a)} runs, {len(columns_a)} columns each (wall_time_s aside)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

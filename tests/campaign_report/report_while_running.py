#!/usr/bin/python3
"""`campaign report` on a campaign that is still being written reads what is committed.

  report_while_running.py HYDROSTEER DIR

Makes DIR/campaign.sqlite as make_campaign.py's `partial` (half of 300 runs stored), then, as
a running campaign would, keeps a writer connection open in WAL mode: it commits 30 more runs
(they stay in the -wal file, not checkpointed) and begins a transaction inserting 30 further
runs that it has not committed when the report runs. The report must count exactly the
committed 180 runs and say the campaign is incomplete; afterwards the writer still commits
(the report took no lock that blocks it). Exit 0 when all hold, 1 otherwise.
"""
import os
import sqlite3
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import make_campaign  # noqa: E402


def main():
    cli, out = sys.argv[1], sys.argv[2]
    subprocess.run([sys.executable, os.path.join(HERE, "make_campaign.py"), out, "partial"],
                   check=True)
    path = os.path.join(out, "campaign.sqlite")
    keys = ["plant.load.mass_kg", "valve.bandwidth_hz", "sensor.offset_m"]
    import numpy as np
    rows = make_campaign.rows_three(np.random.default_rng(12345), 100, keys,
                                    ["absmc-do", "abc", "pid"])
    writer = sqlite3.connect(path, isolation_level=None)
    writer.execute("PRAGMA journal_mode = WAL")
    writer.execute("PRAGMA wal_autocheckpoint = 0")  # the committed runs stay in the WAL
    names = (["run_index", "sample_index", "controller", "seed"] + keys + ["status", "message"]
             + make_campaign.METRICS + ["wall_time_s"])
    sql = (f"INSERT INTO runs ({', '.join(make_campaign.q(n) for n in names)}) VALUES "
           f"({', '.join('?' for _ in names)})")
    writer.execute("BEGIN")
    writer.executemany(sql, rows[150:180])
    writer.execute("COMMIT")
    writer.execute("BEGIN")
    writer.executemany(sql, rows[180:210])  # in flight: not committed while the report runs
    if os.path.getsize(path + "-wal") == 0:
        print("the committed runs are not in the WAL: the test would not test WAL reading")
        return 1
    result = subprocess.run([cli, "campaign", "report", out], capture_output=True, text=True,
                            timeout=60)
    print(result.stdout, result.stderr, sep="")
    writer.execute("COMMIT")  # the report holds no lock that blocks the writer
    writer.close()
    problems = []
    if result.returncode != 0:
        problems.append(f"exit status {result.returncode}")
    else:
        with open(os.path.join(out, "report.md")) as f:
            text = f.read()
        if "Runs stored: 180 of 300 (" not in text:
            problems.append("the report does not count exactly the 180 committed runs")
        if "The campaign is incomplete: 120 runs are not stored" not in text:
            problems.append("the report does not say the campaign is incomplete")
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

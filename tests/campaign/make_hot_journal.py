"""Copies a campaign database as a kill -9 inside a rollback-mode write transaction leaves it
(issue 22 item 10): SRC's runs are deleted in an open transaction, SRC and its hot journal are
copied to DST and DST-journal, and SRC's transaction is rolled back (SRC is unchanged).

    make_hot_journal.py SRC DST
"""
import os
import shutil
import sqlite3
import sys


def main(src, dst):
    db = sqlite3.connect(src, isolation_level=None)
    db.execute("PRAGMA journal_mode = DELETE")
    db.execute("PRAGMA cache_size = 1")  # spill: the file itself changes too
    db.execute("BEGIN IMMEDIATE")
    db.execute("DELETE FROM runs")
    journal = src + "-journal"
    if not os.path.exists(journal) or os.path.getsize(journal) == 0:
        print(f"{journal}: no journal was written", file=sys.stderr)
        return 1
    os.makedirs(os.path.dirname(os.path.abspath(dst)), exist_ok=True)
    shutil.copyfile(src, dst)
    shutil.copyfile(journal, dst + "-journal")
    db.execute("ROLLBACK")
    db.execute("PRAGMA journal_mode = WAL")
    db.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))

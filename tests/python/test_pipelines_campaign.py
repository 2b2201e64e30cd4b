"""campaign, campaign_replay and campaign_report from Python are the CLI's commands: the
databases hold the same values bit for bit, the replays write the same bytes.

Left out, because they are by nature per run: the runs table's wall_time_s (each run's measured
time) and the campaign table's created_utc (when the database was made). SQLite's file bytes
differ for the same reason (and by page layout), so the tables are compared, every other column
of every row, doubles as their 64 bits.
"""
import pathlib
import sqlite3
import struct
import unittest

import hydrosteer
from support import SOURCE_DIR, cli, same_bytes, scratch

INVARIANCE = SOURCE_DIR / "tests" / "campaign" / "data" / "invariance.toml"
PER_RUN = {"runs": {"wall_time_s"}, "campaign": {"created_utc"}}


def table(path, name):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    columns = [r[1] for r in db.execute(f"PRAGMA table_info({name})")
               if r[1] not in PER_RUN[name]]
    quoted = ", ".join('"' + c.replace('"', '""') + '"' for c in columns)
    order = " ORDER BY run_index" if name == "runs" else ""
    rows = [[struct.pack("<d", v) if isinstance(v, float) else v for v in row]
            for row in db.execute(f"SELECT {quoted} FROM {name}{order}")]
    db.close()
    return columns, rows


class CampaignTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = scratch()
        root = pathlib.Path(cls.tmp.name)
        cls.a, cls.b = root / "cli", root / "python"
        cli("campaign", "--config", INVARIANCE, "--out", cls.a, "--quiet", timeout=300)
        cls.progress = []
        cls.result = hydrosteer.campaign(INVARIANCE, out=cls.b,
                                         progress=lambda *p: cls.progress.append(p))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_the_database_is_the_clis(self):
        self.assertEqual(self.result["exit_code"], hydrosteer.EXIT_CODES["ok"])
        self.assertEqual(self.result["stored_total"], 24)
        self.assertEqual(self.result["runs"], 24)
        self.assertEqual(self.progress[-1][:2], (24, 24))
        for name in ("campaign", "runs"):
            columns_a, rows_a = table(self.a / "campaign.sqlite", name)
            columns_b, rows_b = table(self.b / "campaign.sqlite", name)
            self.assertEqual(columns_a, columns_b, name)
            self.assertEqual(len(rows_a), 24 if name == "runs" else 1)
            self.assertEqual(rows_a, rows_b, name)

    def test_an_existing_database_is_refused(self):
        with self.assertRaises(hydrosteer.InputError) as raised:
            hydrosteer.campaign(INVARIANCE, out=self.b)
        self.assertIn("--resume", str(raised.exception))
        resumed = hydrosteer.campaign(out=self.b, resume=True)  # nothing left to run
        self.assertEqual((resumed["stored_before"], resumed["stored_now"]), (24, 0))

    def test_the_replay_is_the_clis(self):
        root = pathlib.Path(self.tmp.name)
        printed = cli("campaign", "replay", self.a, "--run", 13, "--out", root / "replay_cli",
                      "--trace", "csv").stdout
        result = hydrosteer.campaign_replay(self.b, 13, root / "replay_python", trace="csv")
        self.assertTrue(result["identical"])
        self.assertIn("bit-identical to the stored run", printed)
        self.assertIn(f"controller {result['controller']}): {result['status']}", printed)
        same_bytes(self, root / "replay_cli", root / "replay_python", "trace.csv")
        same_bytes(self, root / "replay_cli", root / "replay_python", "summary.json")

    def test_the_report_is_the_clis(self):
        root = pathlib.Path(self.tmp.name)
        (root / "report_cli").mkdir()
        (root / "report_python").mkdir()
        cli("campaign", "report", self.a, "--out", root / "report_cli" / "r.md", "--worst", 3,
            timeout=300)
        result = hydrosteer.campaign_report(self.a, out=root / "report_python" / "r.md", worst=3)
        self.assertEqual(result["exit_code"], hydrosteer.EXIT_CODES["ok"], result)
        # The report names its own figures by the markdown file's stem; same stem, same text.
        same_bytes(self, root / "report_cli", root / "report_python", "r.md")


if __name__ == "__main__":
    unittest.main()

"""tune and reproduce from Python are the CLI's commands: the gains file, metrics.json,
gains_tuned.json, the cutting-load record and every trace CSV are the same bytes.

Left out: the .mat traces reproduce writes (the MATLAB header carries the creation time). Both
sides run in directories of their own with the same relative --out, because metrics.json
records where the cutting load was written (inputs/...).
"""
import os
import pathlib
import unittest

import hydrosteer
from support import SOURCE_DIR, cli, same_bytes, scratch

TUNE_CAMPAIGN = SOURCE_DIR / "tests" / "campaign" / "data" / "tune.toml"


def tuned_lines(result, statistic=None):
    """The lines `tune` prints for its result."""
    cost = "cost " if statistic is None else f"{statistic} cost "
    lines = []
    for c in result["controllers"]:
        lines.append(f"{c['label']:<9} start {cost}{c['start_cost']:.4e} m -> tuned "
                     f"{c['best_cost']:.4e} m ({c['evaluations']} evaluations)")
        if c["clamped"]:
            lines.append(" " * 10 + "start = the starting gains clamped into the search box:" +
                         "".join(f" {g['key']} {g['value']:g} -> {g['clamped']:g}"
                                 for g in c["clamped"]))
    return lines


class TuneTest(unittest.TestCase):
    def test_the_gains_file_and_costs_are_the_clis(self):
        with scratch() as tmp:
            a, b = pathlib.Path(tmp) / "cli.json", pathlib.Path(tmp) / "python.json"
            printed = cli("tune", "--evaluations", 4, "--duration", 0.5, "--threads", 2,
                          "--quiet", "--out", a).stdout.splitlines()
            stages = []
            result = hydrosteer.tune(out=b, evaluations=4, duration_s=0.5, threads=2,
                                     progress=lambda stage, done, total: stages.append(stage))
            self.assertEqual(a.read_bytes(), b.read_bytes())
            self.assertEqual(printed[:-1], tuned_lines(result))
            self.assertEqual([c["type"] for c in result["controllers"]], ["pid", "abc", "absmc-do"])
            self.assertEqual(set(stages), {"tuning PID", "tuning ABC", "tuning ABSMC-DO"})

    def test_robust_tuning_over_a_campaign_is_the_clis(self):
        with scratch() as tmp:
            a, b = pathlib.Path(tmp) / "cli.json", pathlib.Path(tmp) / "python.json"
            printed = cli("tune", "--campaign", TUNE_CAMPAIGN, "--evaluations", 4, "--statistic",
                          "p95", "--quiet", "--out", a).stdout.splitlines()
            result = hydrosteer.tune(out=b, campaign=TUNE_CAMPAIGN, evaluations=4,
                                     statistic="p95")
            self.assertEqual(a.read_bytes(), b.read_bytes())
            self.assertEqual(printed[:-1], tuned_lines(result, "p95"))


class ReproduceTest(unittest.TestCase):
    def test_the_data_are_the_clis(self):
        with scratch() as tmp:
            a, b = pathlib.Path(tmp) / "cli", pathlib.Path(tmp) / "python"
            a.mkdir()
            b.mkdir()
            last = cli("reproduce", "--quick", "--no-report", "--quiet", "--threads", 2, "--out",
                       "out", cwd=a, timeout=300).stdout.splitlines()[-1]
            here = os.getcwd()
            os.chdir(b)
            try:
                result = hydrosteer.reproduce(out="out", quick=True, threads=2)
            finally:
                os.chdir(here)
            self.assertEqual(result["exit_code"], hydrosteer.EXIT_CODES["ok"])
            self.assertEqual(result["metrics"], last)  # "out/metrics.json", as printed
            self.assertEqual(result["failed_runs"], 0)
            files = sorted(str(p.relative_to(a / "out")) for p in (a / "out").rglob("*")
                           if p.is_file())
            self.assertEqual(files, sorted(str(p.relative_to(b / "out"))
                                           for p in (b / "out").rglob("*") if p.is_file()))
            compared = [f for f in files if not f.endswith(".mat")]
            self.assertIn("metrics.json", compared)
            self.assertIn("gains_tuned.json", compared)
            self.assertGreater(len(compared), 20)
            for name in compared:
                same_bytes(self, a / "out", b / "out", name)

    def test_export_scenarios_writes_the_clis_files(self):
        with scratch() as tmp:
            a, b = pathlib.Path(tmp) / "cli", pathlib.Path(tmp) / "python"
            cli("reproduce", "--export-scenarios", a)
            hydrosteer.export_scenarios(b)
            names = sorted(os.listdir(a))
            self.assertEqual(names, sorted(os.listdir(b)))
            # 4 paper, 4 realistic scenarios, the base of U, the cutting load
            self.assertEqual(len(names), 10)
            for name in names:
                same_bytes(self, a, b, name)


if __name__ == "__main__":
    unittest.main()

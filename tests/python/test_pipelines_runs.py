"""simulate, check_gains and run_realtime from Python are the CLI's commands: the files both
write are the same bytes, and what they print is the same text.

Left out of the comparison, because they are by nature per run: summary.json's
"estimated_run_time_s" (simulate measures the plant's cost per period on this machine before
the run), and of `run`'s outputs trace.mat (its MATLAB header carries the creation time),
rt_stats.json and rt_trace.csv (the loop's measured wake-up latencies, jitter and execution
times) and rt_log.bin (the same timings, raw). trace.csv and summary.json of `run` are compared
whole.
"""
import os
import pathlib
import unittest

import hydrosteer
from support import SCENARIOS, SOURCE_DIR, cli, same_bytes, scratch, without_keys

PAPER_4_2_1 = SCENARIOS / "paper_4_2_1_no_disturbance.toml"
RUN_1S = SOURCE_DIR / "tests" / "rt" / "data" / "run_absmc_1s.toml"


class SimulateTest(unittest.TestCase):
    def test_the_files_and_the_text_are_the_clis(self):
        with scratch() as tmp:
            a, b = pathlib.Path(tmp) / "cli", pathlib.Path(tmp) / "python"
            printed = cli("simulate", "--config", PAPER_4_2_1, "--trace", "csv", "--set",
                          "plant.load.mass_kg=110", "--out", a).stdout
            result = hydrosteer.simulate(PAPER_4_2_1, out=b, trace="csv",
                                         overrides={"plant.load.mass_kg": 110})
            self.assertEqual(result["exit_code"], hydrosteer.EXIT_CODES["ok"])
            same_bytes(self, a, b, "trace.csv")
            keys = ("estimated_run_time_s",)
            self.assertEqual(without_keys(a / "summary.json", keys),
                             without_keys(b / "summary.json", keys))
            self.assertEqual(printed, result["text"].replace(str(b), str(a)))
            self.assertEqual(sorted(os.listdir(a)), sorted(os.listdir(b)))

    def test_invalid_input_raises_and_writes_nothing(self):
        with scratch() as tmp:
            out = pathlib.Path(tmp) / "bad"
            with self.assertRaises(hydrosteer.InputError) as raised:
                hydrosteer.simulate(PAPER_4_2_1, out=out, overrides={"plant.load.mas_kg": 1})
            self.assertIn("did you mean 'mass_kg'", str(raised.exception))
            self.assertFalse(out.exists())


class CheckGainsTest(unittest.TestCase):
    def test_the_certificate_is_the_clis(self):
        printed = cli("check", "gains", check=False)
        result = hydrosteer.check_gains()
        self.assertEqual(result["exit_code"], printed.returncode)
        self.assertEqual(result["exit_code"], hydrosteer.EXIT_CODES["run_failed"])  # FAIL
        self.assertEqual(result["text"], printed.stdout)
        self.assertEqual(result["result"], "FAIL")
        self.assertTrue(any(line["verdict"] == "PASS" for line in result["lines"]))

    def test_gain_overrides_and_margins_are_the_clis(self):
        printed = cli("check", "gains", "--k1", "250", "--eps", "0.8", "--min-gain-margin-dB",
                      "3", "--operating-points", "10", check=False)
        result = hydrosteer.check_gains(k1=250, eps=0.8, min_gain_margin_dB=3,
                                        operating_points=10)
        self.assertEqual(result["text"], printed.stdout)
        self.assertEqual(result["exit_code"], printed.returncode)
        self.assertIn("with command-line overrides", result["source"])
        with self.assertRaises(TypeError):
            hydrosteer.check_gains(k9=1.0)
        with self.assertRaises(hydrosteer.InputError) as raised:
            hydrosteer.check_gains(controller="pid", k1=250)
        self.assertIn("the controller is not absmc-do", str(raised.exception))


class RunRealtimeTest(unittest.TestCase):
    def test_the_sim_backend_writes_the_clis_trace_and_summary(self):
        with scratch() as tmp:
            a, b = pathlib.Path(tmp) / "cli", pathlib.Path(tmp) / "python"
            cli("run", "--config", RUN_1S, "--out", a)
            result = hydrosteer.run_realtime(RUN_1S, out=b)
            self.assertEqual(result["exit_code"], hydrosteer.EXIT_CODES["ok"], result)
            self.assertEqual(result["ticks_run"], 1001)
            self.assertEqual(result["records_lost"], 0)
            self.assertEqual(result["stop_reason"], "duration_reached")
            same_bytes(self, a, b, "trace.csv")
            same_bytes(self, a, b, "summary.json")
            self.assertEqual(sorted(os.listdir(a)), sorted(os.listdir(b)))
            # ... and both are simulate's trace (the runtime's claim, docs/realtime.md).
            sim = pathlib.Path(tmp) / "simulate"
            cli("simulate", "--config", RUN_1S, "--trace", "csv", "--out", sim)
            same_bytes(self, sim, b, "trace.csv")

    def test_a_bad_fault_raises_and_creates_nothing(self):
        with scratch() as tmp:
            out = pathlib.Path(tmp) / "bad"
            with self.assertRaises(hydrosteer.InputError) as raised:
                hydrosteer.run_realtime(RUN_1S, out=out, faults=["sensor_nan:chanel=position"])
            self.assertIn("chanel", str(raised.exception))
            self.assertFalse(out.exists())

    def test_the_panel_option_serves_the_run_and_its_token_dies_with_it(self):
        with scratch() as tmp:
            out = pathlib.Path(tmp) / "panel"
            result = hydrosteer.run_realtime(RUN_1S, out=out, panel="127.0.0.1:0")
            self.assertEqual(result["exit_code"], hydrosteer.EXIT_CODES["ok"], result)
            self.assertRegex(result["panel"], r"^panel +http://127\.0\.0\.1:\d+/\?token=[0-9a-f]{64} ")
            self.assertFalse((out / "panel.token").exists())  # removed when the run ended
            with self.assertRaises(hydrosteer.InputError) as raised:
                hydrosteer.run_realtime(RUN_1S, out=pathlib.Path(tmp) / "remote",
                                        panel="0.0.0.0:0")
            self.assertIn("--panel-allow-remote", str(raised.exception))
            self.assertFalse((pathlib.Path(tmp) / "remote").exists())


if __name__ == "__main__":
    unittest.main()

"""Runs: the numpy trace is the CLI's trace bit for bit, metrics and summary are the CLI's,
controllers and gains are applied, the feasibility check is `check`'s."""
import json
import pathlib
import unittest

import numpy

import hydrosteer
from support import SCENARIOS, cli, read_csv_trace, scratch

PAPER_4_2_1 = SCENARIOS / "paper_4_2_1_no_disturbance.toml"
INFEASIBLE = {"reference.peak_amplitude_m": 0.075, "reference.max_frequency_Hz": 4.0}
PAPER_PID = {"type": "pid", "proportional_V_per_m": 0.0005, "integral_V_per_m_s": 0.04,
             "derivative_V_s_per_m": 1.5}


class RunTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = scratch()
        out = pathlib.Path(cls.tmp.name) / "simulate"
        cli("simulate", "--config", PAPER_4_2_1, "--trace", "csv", "--out", out)
        cls.cli_trace = read_csv_trace(out / "trace.csv")
        cls.cli_summary = json.loads((out / "summary.json").read_text())
        cls.result = hydrosteer.run(PAPER_4_2_1)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_trace_is_the_cli_trace_bit_for_bit(self):
        trace = self.result.trace
        self.assertEqual(list(trace), list(self.cli_trace))  # same columns, same order
        for name, values in self.cli_trace.items():
            self.assertIsInstance(trace[name], numpy.ndarray)
            self.assertEqual(trace[name].dtype, numpy.float64)
            self.assertTrue(numpy.array_equal(trace[name], numpy.array(values)), name)
        self.assertEqual(len(trace["time_s"]), 6001)  # 6 s at 1 ms, both ends

    def test_units_follow_the_names(self):
        units = self.result.units
        self.assertEqual(units["time_s"], "s")
        self.assertEqual(units["position_m"], "m")
        self.assertEqual(units["pressure1_Pa"], "Pa")
        self.assertEqual(units["reference_jerk_m_per_s3"], "m/s^3")
        self.assertEqual(units["command_V"], "V")
        self.assertEqual(units["external_force_rate_N_per_s"], "N/s")
        self.assertEqual(units["saturated"], "1")
        self.assertEqual(units["controller_input_gain_m_per_s3_V"], "m/s^3/V")
        self.assertEqual(set(units), set(self.result.trace))

    def test_status_metrics_and_summary_are_the_clis(self):
        r = self.result
        self.assertTrue(r.ok)
        self.assertEqual(r.status, "completed")
        self.assertEqual(r.controller, "absmc-do")
        summary = r.summary
        self.assertEqual(summary["metrics"], self.cli_summary["metrics"])
        self.assertEqual(summary["run"], self.cli_summary["run"])
        self.assertEqual(summary["settings"], self.cli_summary["settings"])
        # The metrics from the trace itself: e = position - reference over the whole run.
        error = r.trace["position_m"] - r.trace["reference_position_m"]
        self.assertAlmostEqual(r.metrics["peak_abs_error_m"], numpy.abs(error).max(), delta=1e-15)
        self.assertAlmostEqual(r.metrics["rmse_m"], numpy.sqrt(numpy.mean(error ** 2)),
                               delta=1e-12)
        for key in ("nrmse", "iae_m_s", "saturated_fraction", "command_increment_rms_V"):
            self.assertIn(key, r.metrics)
            self.assertIn(key, r.metrics_after_transient)
        self.assertEqual(r.metrics["samples"], 6001)

    def test_controller_and_gains(self):
        with scratch() as tmp:
            gains_file = pathlib.Path(tmp) / "gains.json"
            gains_file.write_text(json.dumps({"controllers": [PAPER_PID, {"type": "abc"}]}))
            from_file = hydrosteer.run(PAPER_4_2_1, controller="pid", gains=gains_file,
                                       overrides={"simulation.duration_s": 1.0})
            bad = pathlib.Path(tmp) / "bad.json"
            bad.write_text('{"type": "pid", "proportional_V_per_m": -1}')
            with self.assertRaises(hydrosteer.InputError) as raised:
                hydrosteer.run(PAPER_4_2_1, gains=bad)
            self.assertIn(f"{bad}:1:", str(raised.exception))
            self.assertIn("proportional_V_per_m", str(raised.exception))
        from_dict = hydrosteer.run(PAPER_4_2_1, gains=PAPER_PID,
                                   overrides={"simulation.duration_s": 1.0})
        # controller= alone gives the paper's published gains (as `simulate --controller`);
        # a gains dict with only the type gives the library defaults.
        paper = hydrosteer.run(PAPER_4_2_1, controller="pid",
                               overrides={"simulation.duration_s": 1.0})
        defaults = hydrosteer.run(PAPER_4_2_1, gains={"type": "pid"},
                                  overrides={"simulation.duration_s": 1.0})
        untyped = {k: v for k, v in PAPER_PID.items() if k != "type"}
        typed_by_argument = hydrosteer.run(PAPER_4_2_1, controller="pid", gains=untyped,
                                           overrides={"simulation.duration_s": 1.0})
        self.assertTrue(numpy.array_equal(typed_by_argument.trace["command_V"],
                                          from_dict.trace["command_V"]))
        self.assertEqual(from_dict.controller, "pid")
        self.assertEqual(from_dict.summary["settings"]["controller"]["proportional_V_per_m"],
                         0.0005)
        self.assertTrue(numpy.array_equal(from_dict.trace["command_V"],
                                          from_file.trace["command_V"]))
        self.assertTrue(numpy.array_equal(from_dict.trace["command_V"],
                                          paper.trace["command_V"]))
        self.assertFalse(numpy.array_equal(from_dict.trace["command_V"],
                                           defaults.trace["command_V"]))
        with self.assertRaises(hydrosteer.InputError) as raised:
            hydrosteer.run(PAPER_4_2_1, controller="pidd")
        self.assertIn("did you mean 'pid'", str(raised.exception))

    def test_overrides_change_the_result(self):
        heavy = hydrosteer.run(PAPER_4_2_1, overrides={"plant.load.mass_kg": 120})
        self.assertEqual(heavy.summary["settings"]["plant"]["load"]["mass_kg"], 120)
        self.assertNotEqual(heavy.metrics["rmse_m"], self.result.metrics["rmse_m"])

    def test_check_is_the_clis(self):
        feasible = hydrosteer.check(PAPER_4_2_1)
        self.assertTrue(feasible["assessed"])
        self.assertEqual(feasible["feasible"], cli("check", "--config", PAPER_4_2_1,
                                                   check=False).returncode == 0)
        self.assertGreater(len(feasible["findings"]), 0)
        # Near the stroke ends at 4 Hz: more flow than the valve has.
        big = hydrosteer.check(PAPER_4_2_1, overrides=INFEASIBLE)
        self.assertFalse(big["feasible"])
        self.assertGreater(big["valve_utilisation"], 1.0)
        warned = hydrosteer.run(PAPER_4_2_1, overrides={**INFEASIBLE,
                                                        "simulation.duration_s": 0.5})
        # A list, the one summary.json holds (issue 22 item 18: it was a joined string).
        self.assertIsInstance(warned.warnings, list)
        self.assertTrue(any("INFEASIBLE" in w for w in warned.warnings), warned.warnings)
        self.assertEqual(warned.warnings, warned.summary["warnings"])
        self.assertEqual(self.result.warnings, self.result.summary["warnings"])

    def test_errors_name_what_the_caller_wrote(self):
        # Issue 22 item 18: these named a CLI flag, a private function, or failed with an
        # AttributeError.
        with self.assertRaises(hydrosteer.InputError) as unknown:
            hydrosteer.run(PAPER_4_2_1, controller="lqr")
        self.assertTrue(str(unknown.exception).startswith("controller: unknown controller 'lqr'"),
                        str(unknown.exception))
        self.assertNotIn("--controller", str(unknown.exception))
        with self.assertRaises(TypeError) as misspelt:
            hydrosteer.run_batch([dict(scenario=PAPER_4_2_1, controler="pid")])
        text = str(misspelt.exception)
        self.assertIn("runs[0] has unknown argument(s) 'controler' (did you mean 'controller'?)",
                      text)
        self.assertIn("run() takes scenario, controller, gains, overrides", text)
        self.assertNotIn("_request", text)
        for call in (lambda o: hydrosteer.run(PAPER_4_2_1, overrides=o),
                     lambda o: hydrosteer.load(PAPER_4_2_1, overrides=o),
                     lambda o: hydrosteer.check(PAPER_4_2_1, overrides=o)):
            with self.assertRaises(TypeError) as listed:
                call(["plant.load.mass_kg=120"])
            self.assertIn("overrides must be a dict of dotted keys to values", str(listed.exception))
            self.assertIn("got list", str(listed.exception))

    def test_version(self):
        printed = cli("--version").stdout
        self.assertIn(hydrosteer.__version__, printed)
        self.assertIn(hydrosteer.git_commit, printed)


if __name__ == "__main__":
    unittest.main()

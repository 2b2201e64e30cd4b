"""hydrosteer.freqresp: numpy arrays of the same response `hydrosteer freqresp` writes (its
freqresp.json, point for point), and the analytic second-order spool through the module."""
import json
import math
import pathlib
import unittest

import numpy

import hydrosteer
from support import cli, scratch


class FreqrespTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = scratch()
        out = pathlib.Path(cls.tmp.name) / "valve"
        cli("freqresp", "--config", "nominal", "--what", "valve", "--set",
            "plant.valve.dynamics=second_order", "--amplitude", "0.05", "0.9", "--points", "20",
            "--no-plot", "--out", out)
        cls.cli_json = json.loads((out / "freqresp.json").read_text())
        cls.result = hydrosteer.freqresp("nominal", "valve", (0.05, 0.9), points=20,
                                         overrides={"plant.valve.dynamics": "second_order"})

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_curves_are_numpy_arrays_equal_to_the_cli_output(self):
        self.assertEqual(len(self.result["curves"]), 2)
        for mine, theirs in zip(self.result["curves"], self.cli_json["curves"]):
            self.assertIsInstance(mine["gain_dB"], numpy.ndarray)
            self.assertEqual(mine["label"], theirs["label"])
            numpy.testing.assert_array_equal(mine["frequency_Hz"],
                                             [p["frequency_Hz"] for p in theirs["points"]])
            numpy.testing.assert_array_equal(mine["gain_dB"], [p["gain_dB"] for p in theirs["points"]])
            numpy.testing.assert_array_equal(mine["phase_deg"],
                                             [p["phase_deg"] for p in theirs["points"]])
            self.assertEqual(mine["features"]["minus_3dB_Hz"], theirs["features"]["minus_3dB_Hz"])

    def test_the_spool_is_the_analytic_second_order(self):
        c = self.result["curves"][0]
        # Up to 100 Hz (a tenth of the 1 kHz sampling; above, the D/A's images alias back:
        # 0.1 dB at 200 Hz, the default range's top).
        low = c["frequency_Hz"] <= 100.0
        w = 2 * numpy.pi * c["frequency_Hz"][low]
        h = 150.0 ** 2 / (150.0 ** 2 - w ** 2 + 2j * 0.7 * 150.0 * w)
        self.assertLess(numpy.max(numpy.abs(c["gain_dB"][low] - 20 * numpy.log10(numpy.abs(h)))),
                        0.01)
        self.assertAlmostEqual(c["features"]["minus_90deg_Hz"], 150.0 / (2 * math.pi),
                               delta=0.001 * 150.0 / (2 * math.pi))
        self.assertIsNotNone(self.result["linearised"])
        self.assertEqual(len(self.result["amplitude_effects"]), 1)

    def test_a_bad_request_raises_input_error(self):
        with self.assertRaises(hydrosteer.InputError):
            hydrosteer.freqresp("nominal", "closed-loop", (0.05,), to_Hz=450.0)
        with self.assertRaises(hydrosteer.InputError):
            hydrosteer.freqresp("nominal", "closed_loop")


class StepResponseTest(unittest.TestCase):
    def test_a_step_reference_has_its_step_metrics_and_a_sine_none(self):
        step = hydrosteer.run("nominal", overrides={
            "simulation.duration_s": 2.0,
            "reference": {"kind": "smooth_step", "height_m": 0.005, "start_s": 0.2,
                          "time_constant_s": 0.005}})
        metrics = step.step_response
        self.assertIsNotNone(metrics)
        self.assertGreater(metrics["rise_time_s"], 0.0)
        self.assertEqual(metrics["reference"]["final_m"], 0.005)
        self.assertTrue(metrics["settled"])
        self.assertIsNone(hydrosteer.run("nominal").step_response)


if __name__ == "__main__":
    unittest.main()

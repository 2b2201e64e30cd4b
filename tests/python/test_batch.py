"""Batches: the same results as single runs, in order, on the library's thread pool, with the
GIL released while they run."""
import threading
import time
import unittest

import numpy

import hydrosteer
from support import SCENARIOS

PAPER_4_2_1 = SCENARIOS / "paper_4_2_1_no_disturbance.toml"
SHORT = {"simulation.duration_s": 1.0}


class BatchTest(unittest.TestCase):
    def test_batch_equals_single_runs(self):
        runs = [dict(scenario=PAPER_4_2_1, controller=c, overrides=SHORT)
                for c in ("pid", "abc", "absmc-do")]
        batch = hydrosteer.run_batch(runs, threads=2)
        self.assertEqual([r.controller for r in batch], ["pid", "abc", "absmc-do"])
        for spec, result in zip(runs, batch):
            single = hydrosteer.run(**spec)
            self.assertEqual(result.metrics, single.metrics)
            self.assertEqual(result.status, single.status)
            self.assertTrue(numpy.array_equal(result.trace["command_V"], single.trace["command_V"]))
        self.assertEqual(len(hydrosteer.run_batch([], threads=2)), 0)

    def test_a_bad_run_in_a_batch_raises_its_input_error(self):
        with self.assertRaises(hydrosteer.InputError):
            hydrosteer.run_batch([PAPER_4_2_1, dict(scenario=PAPER_4_2_1, controller="nope")])

    def test_the_gil_is_released_during_a_batch(self):
        # A Python thread stamps the time as fast as it can while the batch runs. With the GIL
        # held by the batch it could not run any bytecode during it (not one stamp in the
        # middle); released, it stamps throughout (thousands, unless the OS starves it).
        runs = [dict(scenario=PAPER_4_2_1, controller="absmc-do")] * 8
        stamps, stop = [], threading.Event()

        def stamp():
            while not stop.is_set():
                stamps.append(time.monotonic())

        worker = threading.Thread(target=stamp)
        worker.start()
        try:
            start = time.monotonic()
            hydrosteer.run_batch(runs, threads=1)
            end = time.monotonic()
        finally:
            stop.set()
            worker.join()
        third = (end - start) / 3
        self.assertGreater(end - start, 0.02)  # long enough to tell
        middle = [t for t in stamps if start + third < t < end - third]
        self.assertGreater(len(middle), 0, f"{len(middle)} stamps in the middle third of "
                                           f"a {end - start:.3f} s batch")


if __name__ == "__main__":
    unittest.main()

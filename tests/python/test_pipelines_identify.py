"""identify, validate_model and excite from Python are the CLI's commands: the files both write
are the same bytes (identification.json but its measured "seconds", the build's stamps and
the paths it names),
and what they print is the same text.

The identification is bounded for a test: rig A's training log fitted on 1 s of it
(identify.max_fitted_s = 1: ten 0.1 s segments spread over the log), one thread (Ceres'
threaded sums would differ in their last bits between runs), no figures.
"""
import json
import os
import pathlib
import unittest

import hydrosteer
from support import SOURCE_DIR, cli, same_bytes, scratch

RIG_A = SOURCE_DIR / "rigs" / "hopsan_rigA.toml"
TRAIN = SOURCE_DIR / "tests" / "identify" / "data" / "rigA_train.csv"
VALID = SOURCE_DIR / "tests" / "identify" / "data" / "rigA_valid.csv"
BOUNDED = {"identify.max_fitted_s": 1.0}


def comparable(path, out_dir):
    """identification.json without what is per run or per directory."""
    doc = json.loads(pathlib.Path(path).read_text())
    doc["solver"].pop("seconds")
    for stamp in ("version", "git_commit"):  # the build's, checked by the other tests
        doc.pop(stamp)
    return json.loads(json.dumps(doc).replace(str(out_dir), "OUT"))


class IdentifyTest(unittest.TestCase):
    def test_identify_and_validate_are_the_clis(self):
        with scratch() as tmp:
            a, b = pathlib.Path(tmp) / "cli", pathlib.Path(tmp) / "python"
            printed = cli("identify", "--log", TRAIN, "--rig", RIG_A, "--out", a, "--threads", "1",
                          "--no-figures", "--set", "identify.max_fitted_s=1.0", timeout=300)
            result = hydrosteer.identify(TRAIN, RIG_A, out=b, overrides=BOUNDED, threads=1,
                                         figures=False)
            self.assertEqual(result["exit_code"], printed.returncode)
            self.assertEqual(result["exit_code"], hydrosteer.EXIT_CODES["ok"])
            self.assertEqual(comparable(a / "identification.json", a),
                             comparable(b / "identification.json", b))
            self.assertEqual(result["document"]["parameters"],
                             comparable(b / "identification.json", b)["parameters"])
            same_bytes(self, a, b, "identified.toml")
            same_bytes(self, a, b, "fit.csv")
            self.assertEqual(sorted(os.listdir(a)), sorted(os.listdir(b)))
            self.assertEqual(len(result["document"]["parameters"]), 8)

            va, vb = pathlib.Path(tmp) / "cli_valid", pathlib.Path(tmp) / "python_valid"
            printed = cli("identify", "validate", "--model", a / "identified.toml", "--log",
                          VALID, "--out", va, "--no-figures")
            validated = hydrosteer.validate_model(a / "identified.toml", VALID, out=vb,
                                                  figures=False)
            self.assertEqual(validated["exit_code"], printed.returncode)
            same_bytes(self, va, vb, "validation.csv")
            self.assertEqual(validated["document"]["signals"],
                             json.loads((va / "validation.json").read_text())["signals"])
            self.assertEqual(printed.stdout, validated["text"].replace(str(vb), str(va)))
            self.assertIn("tracking_error", validated["document"]["signals"])

    def test_a_bad_free_key_raises_and_writes_nothing(self):
        with scratch() as tmp:
            out = pathlib.Path(tmp) / "bad"
            with self.assertRaises(hydrosteer.InputError):
                hydrosteer.identify(TRAIN, RIG_A, out=out, free={"plant.load.mas_kg": (1, 2)},
                                    figures=False)
            self.assertFalse(out.exists())


class ExciteTest(unittest.TestCase):
    def test_the_experiment_is_the_clis(self):
        with scratch() as tmp:
            a, b = pathlib.Path(tmp) / "cli" / "x.toml", pathlib.Path(tmp) / "python" / "x.toml"
            printed = cli("excite", "--rig", RIG_A, "--duration", "4", "--out", a)
            result = hydrosteer.excite(RIG_A, out=b, duration_s=4.0)
            self.assertEqual(result["exit_code"], printed.returncode)
            same_bytes(self, a.parent, b.parent, "x.reference.csv")
            same_bytes(self, a.parent, b.parent, "x.toml")
            self.assertEqual(printed.stdout,
                             result["text"].replace(str(b.parent), str(a.parent)))


if __name__ == "__main__":
    unittest.main()
